"""The foundation every package stands on; it imports no domain package.

- :mod:`hea_core.errors` the project's exceptions (``InputError`` -> exit 2, ``ModelError``, ...)
- :mod:`hea_core.units` unit conversion at the edges (``pressure_kPa`` -> Pa)
- :mod:`hea_core.paths` the bundled data (``hea_core.data``) and ``../shared``
- :mod:`hea_core.atomic` atomic writes (temp file, fsync, rename)
- :mod:`hea_core.jsonfile` the one reader of user JSON files
- :mod:`hea_core.output` JSON output of results
- :mod:`hea_core.plotting` figures (Agg backend)
- :mod:`hea_core.html` self-contained report pages
- :mod:`hea_core.designschema` the ``design.json`` schema (``hea-design/2``; version 1 read), checked once
- :mod:`hea_core.paper` the paper's numbers (geometry, drive, controllers, Shore A table)
"""
