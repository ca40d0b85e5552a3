"""Bundled reference data (installed as the package ``hea_core.data``); see data/README.md."""
