"""The ``design.json`` schema (``hea-design/1``), checked in one place.

``actuator_design`` writes the file and reads it back as a ``Design``; ``control`` and the application read
the tables the drive and the camera need. Both call :func:`check_design_document`, so a file one accepts the
other accepts too. Layout (all SI)::

    {"schema": "hea-design/1",
     "design": {"material", "length_m", "r_out_m", "r_in_m", "fiber_turns", "fiber_diameter_m",
                "winding_angle_deg", "cap", ...},
     "material_model": {"model", "params", "source"}, "mass_kg", "bore_volume_m3",
     "tables": {"pressure_Pa" (0 first, increasing), "angle_rad", "curvature_1_per_m", "blocked_force_N",
                "volume_m3" (added over V0; 0 first, increasing: the drive's p(V)), "tip_x_m", "tip_y_m", ...},
     "payload_tables": {"<tip mass in kg>": {"pressure_Pa" (optional: else tables.pressure_Pa),
                                            "angle_rad", "tip_x_m", "tip_y_m"}},
     "operating_pressure_Pa", "compliance_Pa_per_m3", "choice", "tip_frame", "generator", ...}

Tips are the strain-limiting layer's (CONTRIBUTING.md, "Tip frame").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import Problem, ValidationError

SCHEMA = "hea-design/1"
#: tables every design file carries, all on ``tables.pressure_Pa``
TABLE_KEYS = ("pressure_Pa", "angle_rad", "curvature_1_per_m", "blocked_force_N", "volume_m3", "tip_x_m", "tip_y_m")
#: the subset the drive and the camera read
DRIVE_TABLE_KEYS = ("pressure_Pa", "volume_m3", "angle_rad", "tip_x_m", "tip_y_m")
DESIGN_KEYS = (
    "material",
    "length_m",
    "r_out_m",
    "r_in_m",
    "fiber_turns",
    "fiber_diameter_m",
    "winding_angle_deg",
    "cap",
)
TOP_KEYS = (
    "design",
    "material_model",
    "mass_kg",
    "bore_volume_m3",
    "tables",
    "operating_pressure_Pa",
    "compliance_Pa_per_m3",
)
PAYLOAD_KEYS = ("angle_rad", "tip_x_m", "tip_y_m")


@dataclass
class DesignTables:
    """The checked numbers of a design document: tables as float arrays, payload tables keyed by kg."""

    length_m: float
    tables: dict[str, np.ndarray]
    payload_tables: dict[float, dict[str, np.ndarray]] = field(default_factory=dict)


def check_design_document(doc, file=None, *, complete: bool = True) -> DesignTables:
    """Check ``doc`` against the schema; every problem is reported at once.

    Parameters
    ----------
    doc : dict
        The parsed JSON document.
    file : path, optional
        Named in every problem.
    complete : bool
        True: everything ``actuator_design`` writes must be there (``TOP_KEYS``, ``DESIGN_KEYS``,
        ``TABLE_KEYS``). False: only what the drive reads (``design.length_m`` and ``DRIVE_TABLE_KEYS``).

    Raises
    ------
    ValidationError
        With one :class:`~hea_core.errors.Problem` per bad field (column = the field's dotted path).
    """
    f = None if file is None else str(file)
    probs: list[Problem] = []

    def bad(msg, col):
        probs.append(Problem(msg, file=f, column=col))

    if not isinstance(doc, dict):
        raise ValidationError([Problem("top level must be a JSON object", file=f)], file=file)
    if doc.get("schema") != SCHEMA:
        bad(f"schema is {doc.get('schema')!r}, expected {SCHEMA!r}", "schema")
    for k in TOP_KEYS if complete else ("design", "tables"):
        if k not in doc:
            bad(f"missing {k}", k)
    for k in ("design", "material_model", "tables"):
        if k in doc and not isinstance(doc[k], dict):
            bad(f"{k} must be a JSON object, got a {type(doc[k]).__name__}", k)
    design = doc.get("design") if isinstance(doc.get("design"), dict) else {}
    if complete and isinstance(doc.get("design"), dict):
        for k in DESIGN_KEYS:
            if k not in design and k != "length_m":
                bad(f"missing design.{k}", f"design.{k}")
    length = design.get("length_m")
    if not (isinstance(length, (int, float)) and not isinstance(length, bool) and math.isfinite(length) and length > 0):
        bad(f"design.length_m is {length!r}, expected a number > 0 (m)", "design.length_m")
    tables_in = doc.get("tables") if isinstance(doc.get("tables"), dict) else {}
    arrs: dict[str, np.ndarray] = {}
    for k in TABLE_KEYS if complete else DRIVE_TABLE_KEYS:
        if k not in tables_in:
            if isinstance(doc.get("tables"), dict):
                bad(f"missing tables.{k}", f"tables.{k}")
            continue
        a = _floats(tables_in[k])
        if a is None or a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)):
            bad(f"tables.{k} must be a list of at least 2 finite numbers", f"tables.{k}")
        else:
            arrs[k] = a
    if "pressure_Pa" in arrs:
        n = arrs["pressure_Pa"].size
        for k, a in arrs.items():
            if a.size != n:
                bad(f"tables.{k} has {a.size} values, tables.pressure_Pa has {n}", f"tables.{k}")
    for k in ("pressure_Pa", "volume_m3"):
        a = arrs.get(k)
        if a is not None and (a[0] != 0 or np.any(np.diff(a) <= 0)):
            bad(
                f"tables.{k} must start at 0 and increase strictly"
                + (" (p(V) is used by the drive)" if k == "volume_m3" else ""),
                f"tables.{k}",
            )
    payload = _payload_tables(doc.get("payload_tables"), arrs.get("pressure_Pa"), bad)
    if probs:
        raise ValidationError(probs, file=file)
    # tables beyond the schema's (e.g. hoop_stretch) pass through as arrays when numeric
    for k, v in tables_in.items():
        if k not in arrs:
            a = _floats(v)
            if a is not None:
                arrs[k] = a
    return DesignTables(float(length), arrs, payload)


def _floats(v):
    try:
        return np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        return None


def _payload_tables(pt, shared_grid, bad) -> dict[float, dict[str, np.ndarray]]:
    out: dict[float, dict[str, np.ndarray]] = {}
    if pt is None:
        return out
    if not isinstance(pt, dict):
        bad("payload_tables must be an object keyed by mass in kg", "payload_tables")
        return out
    for key, tab in pt.items():
        try:
            m = float(key)
        except ValueError:
            bad(f"payload_tables key {key!r} is not a mass in kg", "payload_tables")
            continue
        if not isinstance(tab, dict) or any(k not in tab for k in PAYLOAD_KEYS):
            bad(f"payload_tables[{key!r}] needs angle_rad, tip_x_m, tip_y_m lists", f"payload_tables.{key}")
            continue
        cols = {k: _floats(tab[k]) for k in PAYLOAD_KEYS}
        # a table may carry its own pressure grid; otherwise it shares tables.pressure_Pa
        grid = _floats(tab["pressure_Pa"]) if "pressure_Pa" in tab else shared_grid
        if grid is None:
            if "pressure_Pa" in tab:
                bad(f"payload_tables[{key!r}].pressure_Pa is not a list of numbers", f"payload_tables.{key}")
            continue
        if (
            grid.ndim != 1
            or grid.size < 2
            or np.any(np.diff(grid) <= 0)
            or any(a is None or a.shape != grid.shape or not np.all(np.isfinite(a)) for a in cols.values())
        ):
            bad(
                f"payload_tables[{key!r}]: its lists must be finite, as long as its pressure grid "
                f"({grid.size} entries), and the grid increasing",
                f"payload_tables.{key}",
            )
            continue
        out[m] = {"pressure_Pa": grid, **cols}
    return out
