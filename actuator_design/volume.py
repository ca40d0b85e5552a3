"""Bore volume against pressure, p(V), and the actuator compliance C_A of the paper's linear model.

Volume (closed form): the turns hold the outer wall on a circular section of radius lambda_2 r_o whose
centroid, lambda_2 r_o from the layer, runs along an arc that lengthens by the factor 1 + kappa lambda_2 r_o;
the incompressible wall keeps its volume A_w L; the bore is what is left::

    V(p)  = pi (lambda_2 r_o)^2 L (1 + kappa lambda_2 r_o) - A_w L
    dV(p) = V(p) - V0 = pi r_o^2 L [lambda_2^2 (1 + kappa lambda_2 r_o) - 1],    V0 = pi r_i^2 L

With perfect turns (lambda_2 = 1) this is ``dV = pi r_o^3 theta``, so ``p dV = p pi r_o^3 dtheta`` is the
work of the small-strain pressure moment M_p + M_q = p pi r_o^3 of :mod:`actuator_design.bending` through
the bending angle (virtual work; the consistency test): the bore grows from the inside as the wall, held
at its outer radius, stretches and thins. Ballooning adds the lambda_2 terms. The FEM factor
``c_V(N, p/mu0)`` (:mod:`actuator_design.calibration`) multiplies dV where it applies. A segmented tube's
dV is the sum of its segments' (:mod:`actuator_design.evaluate`).

Compliance: the paper's drive model is ``p_A = C_A V_A`` with ``C_A = 3.3e11 Pa/m^3`` (Section III-C),
V_A the fluid volume added. Here ``compliance(..., kind="secant")`` is ``p / dV(p)`` (the paper's linear
model through the origin, matched at the operating point) and ``kind="tangent"`` is ``dp/dV`` there.
The tube model contains no hose, fitting or trapped-air volume; those make a measured C_A smaller
(softer), so a model value above the paper's would point to line compliance, and one below it to a
stiffer wall than the Shore-A modulus gives (the design report finds the modulus that matches).
"""

from __future__ import annotations

import numpy as np

from actuator_design.bending import STATUS_NAMES, _raise_bad, solve
from actuator_design.evaluate import evaluate
from hea_core import paper
from hea_core.errors import InputError, ModelError

#: the paper's actuator constant (Pa/m^3), Section III-C
PAPER_C_A = paper.C_A_PA_PER_M3


def _number(v) -> float:
    """``float(v)``, NaN for what is not a number (the caller's range check then names it)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def volume_added(design, pressure_Pa, model=None, fem_correction=True):
    """Fluid volume added over V0 (m^3) at ``pressure_Pa`` (Pa), vectorised; raises ModelError out of range."""
    if design.uniform:
        sol = solve(design, pressure_Pa, model=model, fem_correction=fem_correction)
        _raise_bad(design, sol)
        dV = sol.volume_m3
    else:
        res = evaluate(design, pressure_Pa, model=model, fem_correction=fem_correction, force=False)
        if not np.all(res.ok):
            i = int(np.flatnonzero(~np.ravel(res.ok))[0])
            raise ModelError(
                f"segmented {design.material} tube at pressure {float(np.ravel(res.pressure_Pa)[i]):g} Pa: "
                f"{STATUS_NAMES[int(np.ravel(res.status)[i])]}, outside the model"
            )
        dV = res.volume_m3
    return float(dV) if np.ndim(dV) == 0 else dV


def pv_table(design, p_max_Pa, n=51, model=None):
    """``(pressure_Pa, dV_m3)`` on ``n`` pressures 0..p_max (0 first, both increasing): p(V) for control."""
    if not np.isfinite(_number(p_max_Pa)) or _number(p_max_Pa) <= 0:
        raise InputError(f"p_max must be > 0 Pa, got {p_max_Pa!r}", column="pressure_Pa")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise InputError(f"n must be an integer >= 2 (0 and p_max), got {n!r}", column="n")
    p = np.linspace(0.0, float(p_max_Pa), int(n))
    return p, volume_added(design, p, model)


def compliance(design, pressure_Pa, kind="secant", model=None, fem_correction=True):
    """C_A (Pa/m^3) at the operating ``pressure_Pa`` (> 0): ``p/dV`` (secant) or ``dp/dV`` (tangent)."""
    p = _number(pressure_Pa)
    if not np.isfinite(p) or p <= 0:
        raise InputError(f"operating pressure must be > 0 Pa, got {pressure_Pa!r}", column="pressure_Pa")
    if kind == "secant":
        return p / volume_added(design, p, model, fem_correction)
    if kind == "tangent":
        h = 1e-3 * p
        v = volume_added(design, np.array([p - h, p + h]), model, fem_correction)
        return 2.0 * h / (v[1] - v[0])
    raise InputError(f"unknown compliance kind {kind!r}; expected secant or tangent", column="kind")
