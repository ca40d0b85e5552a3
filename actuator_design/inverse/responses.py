"""A design scored against the targets: its responses, the targets' normalised errors, the limits' margins.

The responses are the reduced model's (:func:`actuator_design.evaluate.evaluate`: angle, tip pose,
straight blocked force, added volume and largest wall stretch of uniform and segmented tubes; a contact
angle for the force takes :func:`actuator_design.force.blocked_force`, a payload the elastica of
:func:`actuator_design.elastica.shapes`, both for uniform and segmented tubes). One call evaluates every pressure a
target names plus the working range, so scoring a design costs one model evaluation.

:class:`Score` holds, for one design and material model:

- ``errors``: one normalised error per target (:mod:`.targets`; met when <= 1);
- ``limits``: a margin per limit, ``<= 0`` when it holds (force ``1 - F/F_min``, volume ``V/V_max - 1``,
  payload ``(h - y_tip) / h_scale``, strength (:mod:`.strength`), the model's range (count of working
  pressures outside it), fabrication (:meth:`.space.Space.fabrication_violation`)); None where it was not
  computed: a segmented tube's force and any payload (the elastica's, the costly ones) are left out for a
  design that misses a target by more than :data:`LAZY_ERRORS` tolerances (it cannot be met; the search
  ranks it by its mismatch);
- ``mismatch``: the objective the search minimises, ``sum(errors^2)`` (smooth, 0 at an exact match);
- ``force_N``, ``volume_m3``: for the extra objectives and the report.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actuator_design.elastica import shapes
from actuator_design.evaluate import evaluate
from actuator_design.force import blocked_force
from actuator_design.inverse.strength import strength_margin

#: pressures over the working range checked to be inside the model (besides the targets' own)
N_RANGE = 7
#: height scale (m) of the payload margin
PAYLOAD_SCALE_M = 0.01
#: a design missing a target by more than this many tolerances is not given the elastica's limits
LAZY_ERRORS = 5.0


@dataclass
class Score:
    """One design scored (module docstring)."""

    errors: np.ndarray
    limits: dict
    mismatch: float
    force_N: float | None
    volume_m3: float
    max_stretch: float
    responses: dict = field(default_factory=dict)

    @property
    def targets_met(self) -> bool:
        return bool(np.all(self.errors <= 1.0))

    @property
    def limits_met(self) -> bool:
        return all(v <= 0 for v in self.limits.values() if v is not None)

    @property
    def met(self) -> bool:
        return self.targets_met and self.limits_met

    def constraint(self) -> float:
        """Largest limit margin (> 0: violated); what the search treats as its inequality constraint."""
        vals = [v for v in self.limits.values() if v is not None]
        return max(vals) if vals else -1.0


def working_range_Pa(targets) -> float:
    """Top of the working range: the stated working pressure, else the largest target pressure."""
    return float(targets.max_pressure_Pa if targets.max_pressure_Pa is not None else max(targets.pressures_Pa()))


def pressures_of(targets) -> np.ndarray:
    """Every pressure the score needs, sorted and unique (Pa)."""
    top = working_range_Pa(targets)
    p = np.concatenate([np.asarray(targets.pressures_Pa(), float), np.linspace(0.0, top, N_RANGE)[1:]])
    return np.unique(p)


def score(design, targets, space=None, option=None, model=None, pressures=None, costly=True) -> Score:
    """Score ``design`` (its material model, or ``model``) against ``targets`` (module docstring).
    ``costly=False`` leaves the elastica's limits out (None) whatever the errors (the polish's inner loop)."""
    model = design.model() if model is None else model
    p = pressures_of(targets) if pressures is None else pressures
    # a uniform tube's force comes with the responses; a segmented one's is an elastica solve, asked below
    # only at the pressure a force target or the max-force objective names
    r = evaluate(design, p, model=model, force=design.uniform)

    def at(arr, pk):
        return float(np.interp(pk, p, arr))

    errors, resp = [], {}
    for t in targets.angles:
        a = at(r.angle_rad, t.pressure_Pa)
        errors.append(float(t.error(a)))
        resp.setdefault("angle_rad", []).append(a)
    for t in targets.tips:
        x, y, th = at(r.tip_x_m, t.pressure_Pa), at(r.tip_y_m, t.pressure_Pa), at(r.tip_theta_rad, t.pressure_Pa)
        errors.append(float(t.error(x, y, th)))
        resp.setdefault("tip_m", []).append([x, y, th])
    if targets.path is not None:
        pp = targets.path.pressure_Pa
        xs, ys = np.interp(pp, p, r.tip_x_m), np.interp(pp, p, r.tip_y_m)
        errors.append(float(targets.path.error(xs, ys)))
        resp["path_m"] = [xs.tolist(), ys.tolist()]
    limits = {}
    force = None
    # the elastica's limits (a segmented tube's force, any payload) cost 10-100 times the rest: a design
    # missing a target by more than LAZY_ERRORS tolerances cannot be met, so they are left out for it
    lazy = not costly or (bool(errors) and not (np.all(np.isfinite(errors)) and max(errors) <= LAZY_ERRORS))
    if targets.force is not None and lazy and not design.uniform:
        limits["force"] = None
    elif targets.force is not None:
        f = targets.force
        if f.angle_rad == 0 and design.uniform:
            force = at(r.blocked_force_N, f.pressure_Pa)
        else:
            force = float(blocked_force(design, f.pressure_Pa, f.angle_rad, model=model))
        limits["force"] = 1.0 - force / f.force_N
    elif targets.objective == "max-force":
        p_op = targets.operating_pressure_Pa
        force = at(r.blocked_force_N, p_op) if design.uniform else float(blocked_force(design, p_op, model=model))
    vol = at(r.volume_m3, targets.operating_pressure_Pa)
    if targets.max_volume_m3 is not None:
        limits["volume"] = vol / targets.max_volume_m3 - 1.0
    if targets.payload is not None and lazy:
        limits["payload"] = None
    elif targets.payload is not None:
        pl = targets.payload
        got, ok = shapes(design, [pl.pressure_Pa], pl.mass_kg, model=model)
        y = got[0].tip_y_m if ok[0] else -math.inf
        limits["payload"] = (pl.height_m - y) / PAYLOAD_SCALE_M if math.isfinite(y) else 1e3
        resp["payload_tip_y_m"] = None if not math.isfinite(y) else y
    top = working_range_Pa(targets)
    inside = p <= top + 1e-9
    limits["model_range"] = float(np.count_nonzero(~r.ok[inside])) - 0.5
    stretch = float(np.max(np.where(inside, r.max_stretch, 1.0)))
    if option is not None:
        limits["strength"] = strength_margin(stretch, option, targets.strength_fraction)
    if space is not None:
        limits["fabrication"] = space.fabrication_violation(design)
    errors = np.asarray(errors, float)
    # a point outside the model has no meaningful angle: push the search away rather than trust it
    mismatch = float(np.sum(errors**2)) if np.all(np.isfinite(errors)) else 1e12
    resp["force_N"] = force
    resp["volume_m3"] = vol
    resp["max_stretch"] = stretch
    return Score(errors, limits, mismatch, force, vol, stretch, resp)
