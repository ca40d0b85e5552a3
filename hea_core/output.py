"""Output of CLI jobs: one JSON document on stdout, progress on stderr."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np


def to_jsonable(obj):
    """Convert numpy scalars/arrays, paths and NaN-free floats to plain JSON types.

    A NaN or inf is never written silently: it becomes ``null`` only where the caller put it deliberately
    as ``None``; a float NaN raises :class:`hea_core.errors.ModelError`, since the project promises no silent NaN.
    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        if not math.isfinite(f):
            from hea_core.errors import ModelError

            raise ModelError(f"non-finite number {f} in JSON output (a model produced no value)")
        return f
    if isinstance(obj, Path):
        return str(obj)
    return obj


def nan_to_none(obj):
    """NaN and inf -> ``None``, recursively through dicts, lists and tuples: for tables whose NaN means a
    deliberate "not applicable" (a caller's choice; :func:`to_jsonable` refuses a NaN it meets)."""
    if isinstance(obj, dict):
        return {k: nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [nan_to_none(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj, indent: int | None = 2) -> str:
    """JSON text of ``obj`` after :func:`to_jsonable`."""
    return json.dumps(to_jsonable(obj), indent=indent)


def print_json(obj) -> None:
    """Write ``obj`` as the single JSON document on stdout."""
    sys.stdout.write(dumps(obj) + "\n")
    sys.stdout.flush()


def info(msg: str) -> None:
    """A human-readable status line on stderr (never pollutes ``--json`` stdout)."""
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()
