"""Atomic file writes: nothing half-written is ever left at the destination.

``with atomic_path(path) as tmp: write(tmp)`` writes to a temporary file in the destination's folder (so
the final rename is atomic on POSIX), renames it over ``path`` when the block succeeds, and removes it
when the block raises. The result gets mode 0644 (``mkstemp`` would leave 0600 on a shared result).
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path, mode: int = 0o644):
    """Yield a temporary :class:`~pathlib.Path` beside ``path``; on success it replaces ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)


def write_table(df, path, index: bool = False, fmt: str | None = None) -> Path:
    """Write a DataFrame as CSV or Parquet atomically; ``fmt`` ("csv"/"parquet") or else the suffix decides."""
    from hea_core.errors import InputError

    path = Path(path)
    kind = fmt or path.suffix.lower().lstrip(".")
    if kind not in ("csv", "parquet"):
        raise InputError("table output must end in .csv or .parquet", file=path)
    with atomic_path(path) as tmp:
        if kind == "csv":
            df.to_csv(tmp, index=index)
        else:
            df.to_parquet(tmp, index=index)
    return path


def write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)
