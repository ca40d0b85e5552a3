"""Page actions mapped to library calls: what each page of ``hea app`` asks for, and nothing else.

One module a page, as :mod:`hea.app.pages` (``services/<page>.py`` serves ``pages/<page>.py``), and
:mod:`~hea.app.services.store` (the store every page reads) and :mod:`~hea.app.services.common` (records,
prefixes) that they share. Every function calls the library the way the matching CLI command does, and
returns what that command's ``--json`` prints for the same inputs (``tests/app/test_services.py`` checks
each against the CLI):

=========================================  ===========================================================
function                                   CLI
=========================================  ===========================================================
:func:`bench.ingest`                       ``hea bench ingest FILES --json`` (and its one-line error)
:func:`bench.list_tests`                   ``hea bench list --json``
:func:`bench.show_test`                    ``hea bench show TEST --json``
:func:`bench.bench_fits`                   ``hea bench fit --json``
:func:`materials.material_comparison`      ``hea report materials`` (``conclusions.json``, ``fits.csv``)
:func:`materials.fit_tensile`              ``hea materials fit FILE --model M --terms N --json``
:func:`design.run_sweep`                   ``hea design sweep`` (the table it writes)
:func:`design.choose`                      ``hea design choose SWEEP --json`` (``choice``)
:func:`design.design_json`                 the ``design.json`` that ``hea design choose`` writes
:func:`design.mesh_file`                   ``hea design mesh --pressure-kPa P --out F`` (``--mould``)
:func:`drive.simulate`                     ``hea control simulate --scenario S --json``
:func:`vision.render_frame`                ``hea vision render --angle-deg A --json``
:func:`vision.calibrate`                   ``hea vision calibrate IMAGES --json``
:func:`vision.measure_image`               ``hea vision measure IMAGE --json``
:func:`vision.track_video`                 ``hea vision measure VIDEO --json``
=========================================  ===========================================================

No physics lives here: numbers come from the library; these modules only convert units at the edge,
select rows and pack results. Functions that take long accept ``progress(fraction, text)``
(``fraction`` None when the library gives no way to know it).
"""
