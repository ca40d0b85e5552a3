"""Bench: readers for load-cell force and bending tests (tidy CSV, LabVIEW LVM and TDMS), validation, the
SQLite store, analysis (repeats, hysteresis, saturation), actuator-model fits and the comparison report.

Modules (one concept each):

- :mod:`bench.columns` canonical columns, a lab's column map, units at the edge;
- :mod:`bench.metadata` sidecar YAML/JSON and header metadata, SI conversion, stated defaults;
- :mod:`bench.readers` CSV / LVM (lvm-read) / TDMS (npTDMS) as written, with 1-based row locations
  (text: UTF-8, else Windows-1252 as LabVIEW writes it);
- :mod:`bench.fileinfo` what any CSV / LVM / TDMS file holds: channels, units, sample counts, header;
- :mod:`bench.validate` every problem with file:row at once -> :class:`bench.validate.TestData` in SI;
- :mod:`bench.store` the SQLite store (WAL, busy timeout, one transaction per file, sha256 de-dup of
  the data and its sidecar);
- :mod:`bench.material_tests` the real SRMD tensile files as material tests (elastomers' reader);
- :mod:`bench.protocol` the paper's stepped load/unload protocol, and its inference from a log's plateaus;
- :mod:`bench.analysis` repeat statistics, hysteresis loop, noise floor, saturation;
- :mod:`bench.fit` effective shear modulus from the actuator_design models, with a 95 % interval;
- :mod:`bench.report` the material comparison page (paper Fig. 2-4, Table II);
- :mod:`bench.writers` CSV / LVM / TDMS writers (exports, round trips, the synthetic reference set);
- :mod:`bench.cli` ``hea bench ingest|inspect|list|show|export|fit``.

Stable API (CONTRIBUTING.md): ``bench.store.Store(path)`` with ``.ingest(paths) -> IngestReport``,
``.tests()``, ``.points(test_id=None, material=None)``; ``bench.fit.fit_all(store)``;
``bench.report.write_materials_report(db_path, out_dir) -> Path``.
"""
