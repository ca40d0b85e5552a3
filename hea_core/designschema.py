"""The ``design.json`` schema (``hea-design/2``; ``hea-design/1`` still read), checked in one place.

``actuator_design`` writes the file and reads it back as a ``Design``; ``control`` and the application read
the tables the drive and the camera need. Both call :func:`check_design_document`, so a file one accepts the
other accepts too. The schema is declared as pydantic models (:class:`DesignDocument`, and
:class:`DriveDocument` for the drive's subset): pydantic checks types, ranges and presence and reports every
problem with its path; this module only turns them into :class:`hea_core.errors.Problem` s. Layout (all SI)::

    {"schema": "hea-design/2",
     "design": {"material", "length_m", "r_out_m", "r_in_m", "fiber_turns", "fiber_diameter_m",
                "winding_angle_deg", "cap",
                "segments": [{"length_m", "fiber_turns", "kind": "bending" | "extending"}, ...], ...},
     "material_model": {"model", "params", "source"}, "mass_kg", "bore_volume_m3",
     "tables": {"pressure_Pa" (0 first, increasing), "angle_rad", "curvature_1_per_m", "blocked_force_N",
                "volume_m3" (added over V0; 0 first, increasing: the drive's p(V)), "tip_x_m", "tip_y_m", ...},
     "payload_tables": {"<tip mass in kg>": {"pressure_Pa" (optional: else tables.pressure_Pa),
                                            "angle_rad", "tip_x_m", "tip_y_m"}},
     "operating_pressure_Pa", "compliance_Pa_per_m3", "choice", "tip_frame", "generator", ...}

Version 2 adds ``design.segments`` (1-4 segments base to tip, lengths summing to ``length_m`` and turns to
``fiber_turns``; :class:`actuator_design.geometry.Segment`); for a segmented tube ``angle_rad`` is the tip's
angle (the sum of the segments') and ``curvature_1_per_m`` the mean, angle over length. A version-1 file has
no segments: one bending segment, the uniform tube. Tips are the strain-limiting layer's (CONTRIBUTING.md,
"Tip frame").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator
from pydantic import ValidationError as PydanticValidationError

from hea_core.errors import Problem, ValidationError

SCHEMA = "hea-design/2"
#: every version this reader accepts (a version-1 file is a uniform tube)
SCHEMAS_READ = ("hea-design/1", "hea-design/2")
PAYLOAD_KEYS = ("angle_rad", "tip_x_m", "tip_y_m")
MAX_SEGMENTS = 4

Finite = Annotated[float, Field(allow_inf_nan=False)]
Length = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Table = Annotated[list[Finite], Field(min_length=2)]
_OPEN = ConfigDict(extra="allow")


def _rising_from_zero(values, why=""):
    if values[0] != 0 or np.any(np.diff(values) <= 0):
        raise ValueError(f"must start at 0 and increase strictly{why}")
    return values


class Segment(BaseModel):
    """One segment of ``design.segments``."""

    model_config = _OPEN
    length_m: Length
    fiber_turns: Annotated[int, Field(ge=0)]
    kind: Literal["bending", "extending"] = "bending"


class DriveDesign(BaseModel):
    """What the drive reads of ``design``: the length (and the segments, when given)."""

    model_config = _OPEN
    length_m: Length
    segments: Annotated[list[Segment], Field(min_length=1, max_length=MAX_SEGMENTS)] | None = None

    @model_validator(mode="after")
    def _segments_fill_the_length(self):
        if self.segments:
            total = sum(s.length_m for s in self.segments)
            if not math.isclose(total, self.length_m, rel_tol=1e-9):
                raise ValueError(f"the segments' lengths sum to {total:g} m, design.length_m is {self.length_m:g} m")
        return self


class Design(DriveDesign):
    """``design`` of a complete file."""

    material: str
    r_out_m: Length
    r_in_m: Length
    fiber_turns: Annotated[int, Field(ge=0)]
    fiber_diameter_m: Length
    winding_angle_deg: Finite
    cap: str

    @model_validator(mode="after")
    def _segments_hold_the_turns(self):
        if self.segments and sum(s.fiber_turns for s in self.segments) != self.fiber_turns:
            raise ValueError(f"the segments' turns do not sum to design.fiber_turns = {self.fiber_turns}")
        return self


class DriveTables(BaseModel):
    """The drive's tables, on one pressure grid."""

    model_config = _OPEN
    pressure_Pa: Table
    volume_m3: Table
    angle_rad: Table
    tip_x_m: Table
    tip_y_m: Table

    @field_validator("pressure_Pa")
    @classmethod
    def _pressure_rises(cls, v):
        return _rising_from_zero(v)

    @field_validator("volume_m3")
    @classmethod
    def _volume_rises(cls, v):
        return _rising_from_zero(v, " (p(V) is used by the drive)")


class Tables(DriveTables):
    """The tables of a complete file."""

    curvature_1_per_m: Table
    blocked_force_N: Table


def _mass(key: str) -> str:
    try:
        float(key)
    except ValueError:
        raise ValueError(f"key {key!r} is not a mass in kg") from None
    return key


class PayloadTable(BaseModel):
    """One tip mass's table; its own pressure grid, or ``tables.pressure_Pa`` (the validation context)."""

    model_config = _OPEN
    pressure_Pa: Table | None = None
    angle_rad: list[Finite]
    tip_x_m: list[Finite]
    tip_y_m: list[Finite]

    @field_validator("pressure_Pa")
    @classmethod
    def _grid_rises(cls, v):
        if v is not None and np.any(np.diff(v) <= 0):
            raise ValueError("must increase strictly")
        return v

    @model_validator(mode="after")
    def _on_its_grid(self, info: ValidationInfo):
        grid = self.pressure_Pa if self.pressure_Pa is not None else (info.context or {}).get("grid")
        for k in PAYLOAD_KEYS if isinstance(grid, list) else ():
            if len(getattr(self, k)) != len(grid):
                raise ValueError(f"{k} has {len(getattr(self, k))} values, its pressure grid {len(grid)}")
        return self


class DriveDocument(BaseModel):
    """The drive's subset of a design file (``complete=False``)."""

    model_config = _OPEN
    schema_: Literal[SCHEMAS_READ] = Field(alias="schema")
    design: DriveDesign
    tables: DriveTables
    payload_tables: dict[Annotated[str, AfterValidator(_mass)], PayloadTable] | None = None


class DesignDocument(DriveDocument):
    """A complete design file, as ``actuator_design`` writes it."""

    design: Design
    tables: Tables
    material_model: dict
    mass_kg: Finite
    bore_volume_m3: Length
    operating_pressure_Pa: Finite
    compliance_Pa_per_m3: Finite


#: tables every design file carries, all on ``tables.pressure_Pa``, and the subset the drive and the camera read
TABLE_KEYS, DRIVE_TABLE_KEYS = tuple(Tables.model_fields), tuple(DriveTables.model_fields)


@dataclass
class DesignTables:
    """The checked numbers of a design document: tables as float arrays, payload tables keyed by kg."""

    length_m: float
    tables: dict[str, np.ndarray]
    payload_tables: dict[float, dict[str, np.ndarray]] = field(default_factory=dict)
    #: ``design.segments`` as dicts (None: a uniform tube, as every version-1 file)
    segments: list | None = None


def _where(loc) -> str:
    """pydantic's location as the field's dotted path (list positions as ``[i]``)."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + ("schema" if part == "schema_" else str(part))
    return out


def _problems(exc: PydanticValidationError, f) -> list[Problem]:
    probs = []
    for e in exc.errors(include_url=False):
        col = _where(e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "missing":
            msg = f"missing {col}"
        elif e["type"] == "literal_error" and col == "schema":
            msg = f"schema is {e.get('input')!r}, expected one of {', '.join(SCHEMAS_READ)}"
        elif col:
            msg = f"{col}: {msg}"
        # a number's position belongs to its list: tables.angle_rad[3] -> tables.angle_rad
        probs.append(Problem(msg, file=f, column=re.sub(r"\[\d+\]$", "", col) or None))
    return probs


def check_design_document(doc, file=None, *, complete: bool = True) -> DesignTables:
    """Check ``doc`` against the schema; every problem is reported at once.

    Parameters
    ----------
    doc : dict
        The parsed JSON document.
    file : path, optional
        Named in every problem.
    complete : bool
        True: everything ``actuator_design`` writes must be there (:class:`DesignDocument`). False: only what
        the drive reads (:class:`DriveDocument`: ``design.length_m`` and ``DRIVE_TABLE_KEYS``).

    Raises
    ------
    ValidationError
        With one :class:`~hea_core.errors.Problem` per bad field (column = the field's dotted path).
    """
    f = None if file is None else str(file)
    if not isinstance(doc, dict):
        raise ValidationError([Problem("top level must be a JSON object", file=f)], file=file)
    probs: list[Problem] = []
    tables = doc.get("tables")
    grid = tables.get("pressure_Pa") if isinstance(tables, dict) else None
    checked = None
    try:
        checked = (DesignDocument if complete else DriveDocument).model_validate(doc, context={"grid": grid})
    except PydanticValidationError as exc:
        probs = _problems(exc, f)
    _one_grid(tables, TABLE_KEYS if complete else DRIVE_TABLE_KEYS, probs, f)
    if probs:
        raise ValidationError(probs, file=file)
    arrs = {}
    # tables beyond the schema's (e.g. hoop_stretch) pass through as arrays when numeric
    for k, v in tables.items():
        try:
            arrs[k] = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            continue
    payload = {
        float(m): {"pressure_Pa": np.asarray(tab.pressure_Pa if tab.pressure_Pa is not None else grid, float)}
        | {k: np.asarray(getattr(tab, k), float) for k in PAYLOAD_KEYS}
        for m, tab in (checked.payload_tables or {}).items()
    }
    segs = doc["design"].get("segments")
    return DesignTables(float(doc["design"]["length_m"]), arrs, payload, segs or None)


def _one_grid(tables, keys, probs, f) -> None:
    """Every table as long as ``tables.pressure_Pa`` (beside pydantic, so it is reported with the rest)."""
    if not isinstance(tables, dict) or not isinstance(tables.get("pressure_Pa"), list):
        return
    n = len(tables["pressure_Pa"])
    for k in keys:
        v = tables.get(k)
        if isinstance(v, list) and len(v) != n:
            probs.append(
                Problem(f"tables.{k} has {len(v)} values, tables.pressure_Pa has {n}", file=f, column=f"tables.{k}")
            )
