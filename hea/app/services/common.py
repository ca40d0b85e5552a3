"""What the page modules share: JSON-ready records, a progress callback that does nothing, prefix stripping."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd


def noop(fraction=None, text=""):
    """A ``progress(fraction, text)`` callback that shows nothing."""
    return None


def records(df: pd.DataFrame) -> list[dict]:
    """Rows as JSON-ready dicts, NaN and missing values as None (as the CLI's ``--json``)."""
    out = []
    for rec in df.to_dict(orient="records"):
        out.append(
            {
                k: (None if v is pd.NA or v is None or (isinstance(v, float) and not math.isfinite(v)) else _plain(v))
                for k, v in rec.items()
            }
        )
    return out


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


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
