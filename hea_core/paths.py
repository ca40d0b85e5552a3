"""Where the bundled reference data lives.

The repository's ``data/`` folder is installed as the package ``hea_core.data`` (see pyproject.toml), so the
same call finds it from an editable install, a wheel, or a plain checkout on ``sys.path``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def data_dir() -> Path:
    """Path of the bundled data folder (``data/`` in the repository)."""
    try:
        p = Path(str(resources.files("hea_core.data")))
        if p.is_dir():
            return p
    except (ModuleNotFoundError, TypeError):
        pass
    # plain checkout without install: data/ sits beside the hea package
    return Path(__file__).resolve().parent.parent / "data"


def data_path(*parts: str) -> Path:
    """Path of one bundled file, e.g. ``data_path("elastomers.csv")``."""
    return data_dir().joinpath(*parts)


def shared_dir() -> Path | None:
    """The ``../shared`` folder beside the project (real measurements used by tests), if present."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here.parent / "shared", Path.cwd().parent / "shared"):
        if cand.is_dir():
            return cand
    return None
