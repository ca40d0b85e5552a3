"""Output places: checked before any work, and every operating-system failure as one line naming them.

Two rules make "a traceback from a read-only or full disk" and "an error naming a hidden temporary file"
impossible rather than patched one command at a time:

1. :func:`check_output` is called for every output a command will write, before the work starts (the CLI's
   output options run it as they are parsed: :func:`hea_core.cliargs.output_file` and
   :func:`hea_core.cliargs.output_folder`). It refuses a folder where a file is wanted and a file where a
   folder is wanted (at the place or at any existing parent), a place nobody can create files in (missing
   permission, a read-only file system: found by creating and removing a probe file in the nearest existing
   folder, which is what the write itself would need), and a file system with less free space than the
   output needs (:data:`MIN_FREE_BYTES` unless the caller knows better).
2. :func:`os_errors` turns any :class:`OSError` inside its block into :class:`hea_core.errors.OutputError`
   naming the user's path (never a temporary file's name), and :func:`hea_core.atomic.atomic_path` runs
   every write inside it; the CLI dispatcher (``hea.cli``) maps the remaining ``OSError`` of reads to the
   same one line. Both exit 2.
"""

from __future__ import annotations

import errno
import os
import shutil
from contextlib import contextmanager
from pathlib import Path

from hea_core.errors import OutputError

#: free space (bytes) an output place must have when the caller states no size: a page, a table, a figure
MIN_FREE_BYTES = 1 << 20


def _existing_parent(path: Path) -> Path:
    """The nearest folder-or-file on ``path``'s way up that exists (``path`` itself included)."""
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _probe(folder: Path) -> None:
    """Create and remove a file in ``folder``: the write's own test (permissions, read-only mounts, quota)."""
    name = folder / f".hea-probe-{os.getpid()}"
    fd = os.open(name, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    os.close(fd)
    os.unlink(name)


def check_output(path, *, folder: bool = False, need_bytes: int = MIN_FREE_BYTES, what: str | None = None) -> Path:
    """Check that ``path`` can be written as a file (or, ``folder=True``, as a folder) before any work.

    Nothing is created: a missing folder on the way is checked at the nearest existing one.

    Parameters
    ----------
    path : str or Path
        As the user gave it.
    folder : bool
        Whether ``path`` is an output folder (else an output file).
    need_bytes : int
        Free space the output needs (bytes).
    what : str, optional
        The option or role named in messages, e.g. ``"--out"``.

    Raises
    ------
    OutputError
        One line naming ``path`` and what is wrong with it.
    """
    path = Path(path)
    role = f"{what}: " if what else ""
    if str(path) == "":
        raise OutputError(f"{role}an empty path; expected a {'folder' if folder else 'file'} to write")
    if path.exists():
        if folder and not path.is_dir():
            raise OutputError(f"{role}exists and is not a folder; expected an output folder", file=path)
        if not folder and path.is_dir():
            raise OutputError(f"{role}is a folder; expected an output file name", file=path)
    base = _existing_parent(path if folder else path.parent)
    if not base.is_dir():
        raise OutputError(f"{role}{base} is a file, so no folder can be made there", file=path)
    try:
        _probe(base)
    except OSError as exc:
        raise OutputError(f"{role}cannot write in {base}: {_reason(exc)}", file=path) from None
    free = shutil.disk_usage(base).free
    if free < need_bytes:
        raise OutputError(
            f"{role}needs about {_size(need_bytes)} free there; {_size(free)} free on that file system", file=path
        )
    return path


def _size(n: float) -> str:
    for unit in ("bytes", "kB", "MB", "GB"):
        if n < 1024 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} GB"  # pragma: no cover


def _reason(exc: OSError) -> str:
    """The operating system's words, with the usual fix for the common ones."""
    hint = {
        errno.EROFS: " (a read-only file system)",
        errno.ENOSPC: " (the disk is full)",
        errno.EDQUOT: " (over the disk quota)",
    }.get(exc.errno, "")
    return f"{exc.strerror or exc}{hint}"


@contextmanager
def os_errors(path, *, hidden=()):
    """Turn any :class:`OSError` in the block into :class:`OutputError` naming ``path``.

    ``hidden``: paths the user never typed (a temporary file beside ``path``); an error naming one is
    reported under ``path``. An error naming another file keeps that file's name.
    """
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        named = exc.filename
        hide = {str(h) for h in hidden}
        if named is None or str(named) in hide or str(named) == str(path):
            raise OutputError(f"cannot write: {_reason(exc)}", file=path) from exc
        raise OutputError(_reason(exc), file=named) from exc


__all__ = ["MIN_FREE_BYTES", "check_output", "os_errors"]
