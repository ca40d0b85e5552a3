"""``design.json`` (schema ``hea-design/2``): a design and its model tables, read by the drive and the camera.

The schema (layout, checks) is :mod:`hea_core.designschema`; this module computes the document of a
``Design`` (:func:`design_document`) and reads one back (:func:`load_design`; version-1 files too, as
uniform tubes).

Tables come from :func:`actuator_design.evaluate.evaluate` (for a uniform tube exactly the moment balance of
:func:`actuator_design.bending.solve`); a segmented tube's ``angle_rad`` is its tip angle and
``curvature_1_per_m`` the mean (angle over length), with ``max_stretch`` and ``tip_theta_rad`` beside them.
The payload tables of a segmented tube come from the elastica of its segments in series
(:mod:`actuator_design.elastica`); its buckling limit is the uniform tube's of the same section and length, an
estimate (``payload_note`` says so). The drive reads a segmented tube's payload tables; a mass without a
table has no model there.

Tip tables are the strain-limiting layer's arc of length L (kinematics frame: origin at the layer's base,
x along the straight tube, y toward the bending side); the payload tables come from the elastica with
self-weight, gravity -y. The pressure table runs from 0 to the 600 kPa supply, or to the last pressure
inside the model (``pressure_limit`` says why it stops).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from actuator_design import __name__ as pkg
from actuator_design.bending import STATUS_NAMES
from actuator_design.elastica import payload_limit, payload_shapes
from actuator_design.evaluate import evaluate
from actuator_design.geometry import design_from_dict
from actuator_design.volume import compliance
from elastomers.hyperelastic import model_from_dict
from hea_core import paper
from hea_core.designschema import SCHEMA, check_design_document
from hea_core.errors import InputError, ModelError
from hea_core.jsonfile import read_json_object

#: values a table pressure adds to design.json: the main table's 9 columns (pressure, angle, curvature, tip
#: x and y, force, volume, hoop and largest stretch), and 4 for each payload table (pressure, angle, tip x, y)
MAIN_VALUES, PAYLOAD_VALUES = 9, 4
#: characters a value takes in the file: a float64's repr (up to 22), its comma, line end and indentation
CHARS_PER_VALUE = 25


def table_bytes(n_pressures: float, n_payloads: int = 2) -> float:
    """Bytes the pressure tables of a design.json of ``n_pressures`` take (``n_payloads`` payload tables, the
    default two): ``n_pressures x (MAIN_VALUES + n_payloads x PAYLOAD_VALUES) x CHARS_PER_VALUE`` (tested
    against written documents within a factor 2)."""
    return float(n_pressures) * (MAIN_VALUES + n_payloads * PAYLOAD_VALUES) * CHARS_PER_VALUE


def design_document(
    design,
    *,
    p_max_Pa=paper.SUPPLY_MAX_PA,
    n_pressures=61,
    payloads_kg=(0.0, 0.01),
    operating_pressure_Pa=2e5,
    choice=None,
    gravity=(0.0, -1.0),
    model=None,
) -> dict:
    """Compute the ``design.json`` document of ``design`` (see the module docstring).

    Payload tables are aligned with ``tables.pressure_Pa`` (same pressures; they repeat them as their own
    ``pressure_Pa``); if the elastica finds no equilibrium at some pressure every table stops below it.
    """

    model = design.model() if model is None else model
    p = np.linspace(0.0, float(p_max_Pa), int(n_pressures))
    sol = evaluate(design, p, model=model)
    good = (sol.status == 0) | (p == 0)
    limit = "supply limit"
    if not good.all():
        first_bad = int(np.argmin(good))
        limit = f"{STATUS_NAMES[int(sol.status[first_bad])]} above {p[first_bad - 1]:g} Pa"
        p = p[:first_bad]
        sol = evaluate(design, p, model=model)
    if p.size < 3:
        raise ModelError(
            f"{design.material} with {design.fiber_turns} turns leaves the model below "
            f"{p[-1] if p.size else 0:g} Pa: no usable table"
        )
    p_op = float(operating_pressure_Pa)
    if not (0 < p_op <= p[-1]):
        raise InputError(
            f"operating pressure {p_op:g} Pa outside the design's range 0..{p[-1]:g} Pa", column="operating_pressure"
        )
    tables = {
        "pressure_Pa": p,
        "angle_rad": sol.angle_rad,
        "curvature_1_per_m": sol.angle_rad / design.length_m,
        "blocked_force_N": sol.blocked_force_N,
        "volume_m3": sol.volume_m3,
        "tip_x_m": sol.tip_x_m,
        "tip_y_m": sol.tip_y_m,
        "max_stretch": sol.max_stretch,
    }
    if design.uniform:
        tables["hoop_stretch"] = _hoop_stretch(design, p, model)
    else:
        tables["tip_theta_rad"] = sol.tip_theta_rad
    payload_tables = {}
    masses = list(payloads_kg)
    for m, (got, ok) in zip(masses, payload_shapes(design, p, masses, gravity, True, model)):
        got, ok = got[: p.size], ok[: p.size]  # an earlier payload may have cut the tables
        if not ok.all():
            # control needs payload tables aligned with the main table: cut everything at the first failure
            k = int(np.argmin(ok))
            if k < 3:
                raise ModelError(f"no planar equilibrium with {m * 1e3:g} g above {p[k - 1] if k else 0:g} Pa")
            limit = f"no planar equilibrium with the {m * 1e3:g} g payload above {p[k - 1]:g} Pa"
            p = p[:k]
            tables = {key: v[:k] for key, v in tables.items()}
            payload_tables = {key: {kk: vv[:k] for kk, vv in v.items()} for key, v in payload_tables.items()}
            got = got[:k]
        payload_tables[f"{m:g}"] = {
            "pressure_Pa": p,
            "tip_x_m": np.array([sh.tip_x_m for sh in got]),
            "tip_y_m": np.array([sh.tip_y_m for sh in got]),
            "angle_rad": np.array([sh.angle_rad for sh in got]),
        }
    if p_op > p[-1]:
        raise ModelError(f"operating pressure {p_op:g} Pa is beyond the tables ({limit})")
    mdict = (
        model.to_dict() if hasattr(model, "to_dict") else {"model": getattr(model, "name", "?"), "params": model.params}
    )
    mdict.setdefault("source", getattr(model, "source", None) or design.model_source())
    doc = {
        "schema": SCHEMA,
        "design": design.to_dict(),
        "material_model": mdict,
        "mass_kg": design.mass_kg,
        "water_mass_kg": design.water_mass_kg,
        "bore_volume_m3": design.bore_volume_m3,
        "tables": tables,
        "pressure_limit": limit,
        "payload_tables": payload_tables,
        "operating_pressure_Pa": p_op,
        "compliance_Pa_per_m3": compliance(design, p_op, "secant", model),
        "compliance_tangent_Pa_per_m3": compliance(design, p_op, "tangent", model),
        "payload_limit": payload_limit(design, p_op, gravity, model),
        "gravity": list(gravity),
        "choice": choice or {"rule": "given", "rule_text": "design given directly, not chosen from a sweep"},
        "tip_frame": "layer arc of length L: origin at the strain-limiting layer's base, x along the straight "
        "tube, y toward the bending side; the tube axis runs r_out_m beside it (-y at the base)",
        "generator": f"{pkg} (hea-toolkit) model output, not a measurement",
        "notes": "quasi-static model: free bending by moment balance (Polygerinos et al. 2015 adapted) with the "
        "wall-compression moment and the held-tube wall law, ballooning between turns (ring-stiffened shell), "
        "Halpin-Tsai skin stiffening when winding_stiffening is true; curvature and volume corrected by the FEM "
        "factors of data/design/fem_calibration.csv where fem_calibrated is true; payload tables from the planar "
        "elastica with self-weight",
        "fem_calibrated": bool(sol.calibrated),
    }
    if not design.uniform:
        doc["payload_note"] = (
            "segmented tube: payload tables and the lift limit from the elastica of the segments in series; the "
            "buckling limit is the uniform tube's of the same section and length (an estimate)"
        )
        doc["notes"] += "; segments in series: piecewise constant curvature plus extension (actuator_design.evaluate)"
    return doc


def _hoop_stretch(design, p, model):
    from actuator_design.bending import solve

    return solve(design, p, model=model).lam2


def write_design(path, design, **kw) -> dict:
    """Compute and write ``design.json`` atomically (temp file + rename, flushed to disk before the rename:
    the chosen design is what control and the loop build on); returns the document."""
    from hea_core.output import dumps

    doc = design_document(design, **kw)
    from hea_core.atomic import write_text

    write_text(Path(path), dumps(doc) + "\n", durable=True)
    return doc


@dataclass
class DesignFile:
    """A loaded ``design.json``: the :class:`~actuator_design.geometry.Design`, its tables as arrays."""

    path: Path
    doc: dict
    design: object
    tables: dict
    payload_tables: dict = field(default_factory=dict)

    @property
    def operating_pressure_Pa(self) -> float:
        return float(self.doc["operating_pressure_Pa"])

    @property
    def compliance_Pa_per_m3(self) -> float:
        return float(self.doc["compliance_Pa_per_m3"])

    @property
    def bore_volume_m3(self) -> float:
        return float(self.doc["bore_volume_m3"])

    def pressure_from_volume(self, dV_m3):
        """p(V) (Pa) by linear interpolation of the tables; dV beyond the table is an InputError."""
        v = np.asarray(dV_m3, dtype=float)
        V, P = self.tables["volume_m3"], self.tables["pressure_Pa"]
        if np.any(v < 0) or np.any(v > V[-1]):
            raise InputError(f"volume outside the table 0..{V[-1]:g} m^3", file=self.path, column="volume_m3")
        return np.interp(v, V, P)

    def volume_from_pressure(self, p_Pa):
        return self._interp(p_Pa, "volume_m3")

    def angle_from_pressure(self, p_Pa):
        return self._interp(p_Pa, "angle_rad")

    def _interp(self, p_Pa, key):
        p = np.asarray(p_Pa, dtype=float)
        P = self.tables["pressure_Pa"]
        if np.any(p < 0) or np.any(p > P[-1]):
            raise InputError(f"pressure outside the table 0..{P[-1]:g} Pa", file=self.path, column="pressure_Pa")
        return np.interp(p, P, self.tables[key])


def load_design(path) -> DesignFile:
    """Read and validate ``design.json`` (:func:`hea_core.designschema.check_design_document`, complete);
    every problem is reported at once (ValidationError)."""
    path = Path(path)
    doc = read_json_object(path, "design file")
    checked = check_design_document(doc, file=path, complete=True)
    tables = checked.tables
    model = None
    try:
        model = model_from_dict(
            {k: v for k, v in doc["material_model"].items() if k in ("model", "params", "convention")}
        )
        if doc["material_model"].get("source"):
            model.source = doc["material_model"]["source"]
    except InputError as exc:
        raise InputError(f"material_model: {exc}", file=path, column="material_model") from None
    try:
        design = design_from_dict(doc["design"], material_model=model)
    except InputError as exc:
        raise InputError(f"design: {exc}", file=path, column="design") from None
    payload = {f"{m:g}": tab for m, tab in checked.payload_tables.items()}
    return DesignFile(path, doc, design, tables, payload)
