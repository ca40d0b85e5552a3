"""Atomic file writes: nothing half-written is ever left at the destination, nor left over beside it.

``with atomic_path(path) as tmp: write(tmp)`` writes to a temporary file in the destination's folder (so
the final rename is atomic on POSIX), renames it over ``path`` when the block succeeds, and removes it
when the block raises. The result gets mode 0644 (``mkstemp`` would leave 0600 on a shared result).

Durability. ``durable=True`` flushes the temporary file to disk (``fsync``) before the rename and the folder
after it, so that after a power cut the destination holds either the old or the new content, never an
empty file (ext4 and XFS may commit a rename before the data it points to). It costs a disk flush, so it
is asked for where a lost file loses work: the bench store export and ``design.json``.

Left-over temporary files. A process killed between creating its temporary file and the rename (kill -9,
power cut) cannot remove it. Temporary files are named ``.<name>.<host>-<pid>.<random>.tmp`` (host: a short
hash of the host name), so the first atomic write into a folder in a later process removes the stale ones
of that folder (:func:`clean_stale`): those whose writer is gone (same host, pid no longer running), and
any older than :data:`STALE_AFTER_S` (a writer on another host sharing the folder, a reused pid, or a
file from before pids were in the name, ``.<name>.<random>.tmp``, which counts as ours only beside its
``<name>``). A live writer's file is never touched: its pid runs, and it is
younger than the bound (its modification time moves while it writes).
"""

from __future__ import annotations

import hashlib
import os
import re
import socket
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from hea_core.outpath import os_errors

#: a temporary file older than this (s, by modification time) is stale whoever owns it
STALE_AFTER_S = 3600.0

_HOST = hashlib.sha256(socket.gethostname().encode()).hexdigest()[:6]
#: ``.<name>.<host>-<pid>.<random>.tmp`` (this module's naming), or mkstemp's ``.<name>.<8 chars>.tmp`` (older)
_OURS = re.compile(r"^\.(?P<name>.+?)\.(?:(?P<host>[0-9a-f]{6})-(?P<pid>\d+)\.)?[a-z0-9_]{8}\.tmp$")
_cleaned: set[str] = set()


def _pid_running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def clean_stale(folder, now: float | None = None) -> list[Path]:
    """Remove left-over temporary files of this module's naming in ``folder``; returns those removed.

    A file is stale when it was written on this host by a process that no longer runs, or when it is
    older than :data:`STALE_AFTER_S`. Files of other naming are never touched.
    """
    folder = Path(folder)
    now = time.time() if now is None else now
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _OURS.match(e.name)
        if m is None:
            continue
        try:
            if not e.is_file(follow_symlinks=False):
                continue
            age = now - e.stat(follow_symlinks=False).st_mtime
        except OSError:
            continue
        if m["pid"] is None and not (folder / m["name"]).exists():
            continue  # mkstemp-like name without a pid: ours only beside the file it was meant to become
        gone = m["pid"] is not None and m["host"] == _HOST and not _pid_running(int(m["pid"]))
        if gone or age > STALE_AFTER_S:
            try:
                os.unlink(e.path)
                removed.append(Path(e.path))
            except OSError:  # removed by a concurrent cleaner, or not ours to remove
                pass
    return removed


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # a platform without directory descriptors
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path, mode: int = 0o644, durable: bool = False):
    """Yield a temporary :class:`~pathlib.Path` beside ``path``; on success it replaces ``path``.

    ``durable``: fsync the file before the rename and the folder after it (see the module docstring).
    """
    path = Path(path)
    with os_errors(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        key = os.path.abspath(path.parent)
        if key not in _cleaned:
            # once per folder and process: a folder of many outputs is scanned once, not once per file
            _cleaned.add(key)
            clean_stale(path.parent)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{_HOST}-{os.getpid()}.", suffix=".tmp")
        os.close(fd)
    tmp = Path(tmp)
    # the user typed `path`: a failure while writing (full disk, read-only) names it, not the hidden file
    try:
        with os_errors(path, hidden=(tmp,)):
            yield tmp
            os.chmod(tmp, mode)
            if durable:
                with open(tmp, "rb+") as f:
                    os.fsync(f.fileno())
            os.replace(tmp, path)
            if durable:
                _fsync_dir(path.parent)
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:  # the folder became unwritable meanwhile: the next write's clean_stale removes it
            pass


def write_text(path, text: str, encoding: str = "utf-8", durable: bool = False) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_path(path, durable=durable) as tmp:
        tmp.write_text(text, encoding=encoding)
    return Path(path)


def write_table(df, path, index: bool = False, fmt: str | None = None, durable: bool = False) -> Path:
    """Write a DataFrame as CSV or Parquet atomically; ``fmt`` ("csv"/"parquet") or else the suffix decides."""
    from hea_core.errors import InputError

    path = Path(path)
    kind = fmt or path.suffix.lower().lstrip(".")
    if kind not in ("csv", "parquet"):
        raise InputError("table output must end in .csv or .parquet", file=path)
    with atomic_path(path, durable=durable) as tmp:
        if kind == "csv":
            df.to_csv(tmp, index=index)
        else:
            df.to_parquet(tmp, index=index)
    return path


def write_bytes(path, data: bytes, durable: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path, durable=durable) as tmp:
        tmp.write_bytes(data)
    return Path(path)
