"""The store the app works on: created from the bundled inputs, its counts and its content's fingerprint."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from bench.store import Store
from hea_core.errors import InputError, StoreError
from hea_core.paths import data_path, shared_dir

SRMD_FOLDER = "soft-robotics-materials-database"


def srmd_dir() -> Path | None:
    """The real SRMD tensile files (``../shared/data/soft-robotics-materials-database``), if present."""
    s = shared_dir()
    cand = None if s is None else s / "data" / SRMD_FOLDER
    return cand if cand is not None and cand.is_dir() else None


def bundled_inputs() -> list[Path]:
    """What a new store is filled with: the bundled (synthetic) bench set and the real SRMD files."""
    inputs = [data_path("bench")]
    srmd = srmd_dir()
    if srmd is not None:
        inputs.append(srmd)
    return inputs


def create_store(db) -> dict:
    """Create ``db`` filled with :func:`bundled_inputs`; returns the ingest report (``hea bench ingest --json``).

    Built in a temporary file beside ``db`` and renamed when complete, so an interrupted first start
    leaves no half-filled store behind.
    """
    db = Path(db)
    if db.exists():
        raise InputError("the store exists already; not overwriting it", file=db)
    db.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=db.parent, prefix=f".{db.name}.", suffix=".new")
    os.close(fd)
    tmp = Path(tmp)
    tmp.unlink()  # Store creates its own file
    try:
        with Store(tmp) as st:
            rep = st.ingest(bundled_inputs())
        if rep.rejected:
            first = rep.rejected[0]
            raise StoreError(f"bundled file rejected: {first.problems[0]}")
        os.replace(tmp, db)
    finally:
        for p in (tmp, Path(f"{tmp}-wal"), Path(f"{tmp}-shm")):
            if p.exists():
                p.unlink()
    return rep.to_dict()


def missing_bundled(db) -> list[Path]:
    """The files of :func:`bundled_inputs` the store ``db`` does not hold (by source key; no parsing)."""
    with Store(db, create=False) as st:
        return st.missing(bundled_inputs())


def store_counts(db) -> dict:
    """Number of tests per kind in the store (for page headers)."""
    with Store(db, create=False) as st:
        t = st.tests()
    return {k: int((t["kind"] == k).sum()) for k in ("force", "bending", "tensile")}


def store_fingerprint(db) -> tuple:
    """What identifies the store's content: the sha256 of every ingested source file, in order."""
    with Store(db, create=False) as st:
        return tuple(st.sources()["sha256"])
