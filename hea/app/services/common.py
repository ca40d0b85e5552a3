"""What the page modules share: JSON-ready records (:func:`bench.stored.records`), a progress callback that
does nothing, prefix stripping."""

from __future__ import annotations

from bench.stored import records as records  # the rows as the CLI's --json prints them


def noop(fraction=None, text=""):
    """A ``progress(fraction, text)`` callback that shows nothing."""
    return None


def strip_prefix(obj, prefix: str):
    """``obj`` (str, or dicts and lists of them) with every occurrence of ``prefix`` removed."""
    if not prefix:
        return obj
    if isinstance(obj, str):
        return obj.replace(prefix, "")
    if isinstance(obj, dict):
        return {k: strip_prefix(v, prefix) for k, v in obj.items()}
    if isinstance(obj, list):
        return [strip_prefix(v, prefix) for v in obj]
    return obj
