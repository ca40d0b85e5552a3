"""Blocked tip force: the force a stop (load cell) at the tip takes when it holds the tube at an angle.

Model: constant curvature kappa = theta / L, moments about the clamped base (Polygerinos et al. 2015,
IEEE T-RO 31(3), section V, blocked force from the moment balance). The load cell pushes on the tip along
-y (perpendicular to the straight tube: "installed above the tube" in the paper's Appendix), so its arm
about the base is the tip's x::

    F(theta, p) = (M_p(p) + M_q(p) - M_w(k, lambda_2(p))) / x_tip(theta),   k = theta / (L c_kappa),
    x_tip = L sin(theta) / theta

with M_p, M_q and M_w of :mod:`actuator_design.bending` (wall compression and ballooning included) and the
curvature factor c_kappa = (1 - delta) c_FEM of :func:`actuator_design.bending.curvature_factor` (the
corrected section law is ``kappa = c_kappa kappa_wall``, so the wall resists a held curvature theta/L as the
closed form's wall resists theta / (L c_kappa)). F = 0 once theta reaches the free angle (the stop no longer
touches; a load cell cannot pull).

Held straight (theta = 0, perfect turns) this is ``F = p pi r_o^3 / L`` at small strain (M_p + M_q, the
pressure acting on the whole outer section), independent of the material: for the paper's tube 9.46e-6
N/Pa, i.e. 0.047 N at 5 kPa and 4.7 N at 500 kPa. (Blocking only the tip deflection of a clamped
linear-elastic tube and leaving its curvature free gives 3/2 of this, since the moment F (L - s) varies
along the length: the FEM's point stop, :mod:`actuator_design.fem`, measures that case; the
constant-curvature balance is the model here.)

What the bench measures: the paper found material-dependent forces (TPE highest, PUR poorest, PDMS
saturating above "2 KPa"), which a straight-held tube cannot give: the tube must bend toward the load cell
before it touches, and then ``F(theta_contact)`` falls with the wall moment, most for stiff walls at low
pressure. Give the contact angle as ``angle_rad``.
"""

from __future__ import annotations

import numpy as np

from actuator_design import turns as _turns_model
from actuator_design.bending import curvature_factor, pressure_moment, wall_moment, wall_pressure_moment
from actuator_design.kinematics import tip_from_angle
from hea_core.errors import InputError


def blocked_force(design, pressure_Pa, angle_rad=0.0, model=None, fem_correction=True):
    """Tip force (N) on a stop holding ``design`` at ``angle_rad`` (rad) under ``pressure_Pa`` (Pa).

    Vectorised (pressure and angle broadcast). Returns 0 where the free angle at that pressure is at or
    below ``angle_rad``.
    """
    model = design.model() if model is None else model
    p = np.asarray(pressure_Pa, dtype=float)
    th = np.asarray(angle_rad, dtype=float)
    if np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa", column="pressure_Pa")
    if np.any(~np.isfinite(th)) or np.any(th < 0) or np.any(th >= np.pi):
        raise InputError("angle must be finite, 0 <= angle < pi rad", column="angle_rad")
    p, th = np.broadcast_arrays(p, th)
    g_mean, _ = _turns_model.hoop_compliance(
        design.length_m, design.r_out_m, design.r_in_m, design.fiber_turns, design.fiber_diameter_m, model.mu0
    )
    lam2 = 1.0 + float(g_mean) * p
    ck, _ = curvature_factor(design, design.fiber_turns, p, model, fem_correction)
    k = th / (design.length_m * ck)
    Mp = pressure_moment(design, p, lam2) + wall_pressure_moment(design, p, lam2)
    Mw = wall_moment(design, k, lam2, model)
    x, _ = tip_from_angle(th.ravel(), design.length_m)
    F = np.maximum(Mp - Mw, 0.0) / np.reshape(x, th.shape)
    return float(F) if F.ndim == 0 else F
