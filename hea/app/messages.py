"""The one-line messages the app shows for errors: the CLI's words, never a traceback."""

from __future__ import annotations

from hea_core.errors import InputError


def one_line(exc: BaseException) -> str:
    """The message as the CLI prints it: one line, whitespace collapsed."""
    return " ".join(str(exc).split())


def error_line(exc: BaseException) -> str:
    """``error: ...`` for bad input, ``failed: ...`` for a model or store failure (the CLI's two words)."""
    return ("error: " if isinstance(exc, InputError) else "failed: ") + one_line(exc)
