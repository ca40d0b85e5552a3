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

**Segments in series** (:func:`segmented_blocked_force`): the held-arc balance above does not carry over. An
extending segment has no strain-limiting layer and bends about its centroid (stiffness ``B_e = 4 mu0 I_c``,
:mod:`actuator_design.elastica`), so a stop at the tip does not hold the tube's shape: it presses the tube
down where it is softest. Against the FEM's load cell (NR, the paper's tube of an extending and a bending
85 mm half, contact at 0.5 rad, ``perf/bench_inverse.py --parts loads``) the held-shape balance taken about
the first bending segment's base read 25 times the FEM's force (extend-then-bend) and 1.5 times
(bend-then-extend). The model for segments is therefore the elastica's point stop (:func:`actuator_design.
elastica.stop_force`): the tube bends freely (:func:`~actuator_design.evaluate.evaluate`) up to the contact
pressure p_c where its tip angle is theta (interpolated on a ramp of :data:`N_CONTACT_GRID` pressures),
then a frictionless stop normal to y, free to rotate, holds the tip at its height there, ``y_tip = y_c``,
with the force F along -y, followed along the pressure ramp; F = 0 for p <= p_c. Held straight (theta 0) the
stop holds y = 0 from p = 0 (:func:`actuator_design.evaluate.evaluate`'s segmented blocked force). On a
uniform tube in the linear range this point stop reads 3/2 of the balance above (the tip force's moment
grows along the tube; test) and about 1.17 times the FEM's, where the balance reads 0.70-0.77 times; the
uniform tube keeps the balance (the bench fits and design files read it), so the two are different models
and a uniform tube written as two equal bending segments takes the stop's. Past the contact the held tube
can snap to another equilibrium at high pressure (the elastica's branch ends): beyond that the force is not
modelled (a clear error).
"""

from __future__ import annotations

import numpy as np

from actuator_design import turns as _turns_model
from actuator_design.bending import curvature_factor, pressure_moment, wall_moment, wall_pressure_moment
from actuator_design.elastica import stop_force
from actuator_design.evaluate import evaluate
from actuator_design.kinematics import tip_from_angle
from hea_core.errors import InputError, ModelError


def net_moment(design, pressure_Pa, kappa_1_per_m, model=None, fem_correction=True, fiber_turns=None):
    """``M_p + M_q - M_w(kappa / c_kappa, lambda_2)`` (N m): what is left of the pressure moment once the wall
    holds the curvature ``kappa_1_per_m`` (1/m; the corrected law's, as the tube's shape shows it) at
    ``pressure_Pa`` (Pa); ``fiber_turns`` overrides the design's turns (a segment's pitch on the whole tube)."""
    model = design.model() if model is None else model
    p, k = np.broadcast_arrays(np.asarray(pressure_Pa, float), np.asarray(kappa_1_per_m, float))
    n = design.fiber_turns if fiber_turns is None else fiber_turns
    g_mean, _ = _turns_model.hoop_compliance(
        design.length_m, design.r_out_m, design.r_in_m, n, design.fiber_diameter_m, model.mu0
    )
    lam2 = 1.0 + float(g_mean) * p
    ck, _ = curvature_factor(design, n, p, model, fem_correction)
    Mp = pressure_moment(design, p, lam2) + wall_pressure_moment(design, p, lam2)
    return Mp - wall_moment(design, k / ck, lam2, model)


def blocked_force(design, pressure_Pa, angle_rad=0.0, model=None, fem_correction=True):
    """Tip force (N) on a stop holding ``design`` at ``angle_rad`` (rad) under ``pressure_Pa`` (Pa).

    Vectorised (pressure and angle broadcast). Returns 0 where the free angle at that pressure is at or
    below ``angle_rad``. A segmented design takes :func:`segmented_blocked_force`.
    """
    model = design.model() if model is None else model
    p = np.asarray(pressure_Pa, dtype=float)
    th = np.asarray(angle_rad, dtype=float)
    if np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa", column="pressure_Pa")
    if np.any(~np.isfinite(th)) or np.any(th < 0) or np.any(th >= np.pi):
        raise InputError("angle must be finite, 0 <= angle < pi rad", column="angle_rad")
    p, th = np.broadcast_arrays(p, th)
    if not design.uniform:
        F = segmented_blocked_force(design, p, th, model, fem_correction)
        return float(F) if F.ndim == 0 else F
    x, _ = tip_from_angle(th.ravel(), design.length_m)
    M = net_moment(design, p, th / design.length_m, model, fem_correction)
    F = np.maximum(M, 0.0) / np.reshape(x, th.shape)
    return float(F) if F.ndim == 0 else F


#: pressures of the free ramp on which a segmented tube's contact pressure is found
N_CONTACT_GRID = 201


def segmented_blocked_force(design, pressure_Pa, angle_rad, model=None, fem_correction=True):
    """Tip force (N) on a stop holding a tube of segments in series, met at tip angle ``angle_rad`` (module
    docstring, segments): arrays of one shape, checked by :func:`blocked_force`."""
    model = design.model() if model is None else model
    p, th = (np.asarray(a, float) for a in (pressure_Pa, angle_rad))
    if not any(s.bending for s in design.segments):
        return np.zeros(p.shape)
    pf, thf = p.ravel(), th.ravel()
    pg = np.unique(np.concatenate([np.linspace(0.0, float(np.max(p, initial=0.0)), N_CONTACT_GRID), pf]))
    r = evaluate(design, pg, model=model, fem_correction=fem_correction, force=False)
    # the contact pressure of each angle (the free ramp's first crossing; 0 held straight) and the height
    # of the free tip there, which the stop then holds
    A = r.tip_theta_rad
    reached = A[None, :] >= thf[:, None]
    k = np.where(reached.any(axis=1), np.argmax(reached, axis=1), -1)
    k0, k1 = np.maximum(k - 1, 0), np.maximum(k, 0)
    dA = A[k1] - A[k0]
    w = np.where(dA > 0, (thf - A[k0]) / np.where(dA > 0, dA, 1.0), 0.0)
    p_c = np.where(thf > 0, pg[k0] + w * (pg[k1] - pg[k0]), 0.0)
    y_c = np.where(thf > 0, r.tip_y_m[k0] + w * (r.tip_y_m[k1] - r.tip_y_m[k0]), 0.0)
    F = np.zeros(pf.shape)
    # one held ramp per distinct contact (the stop switched on at p_c, holding y_c)
    for a in np.unique(thf[k >= 0]):
        rows = (k >= 0) & (thf == a)
        i = int(np.flatnonzero(rows)[0])
        got, ok = stop_force(design, pf[rows], float(y_c[i]), float(p_c[i]), model, fem_correction)
        if not ok.all():
            raise ModelError(
                f"the held tube (stop met at {np.degrees(a):.3g} deg) has no equilibrium on its branch at "
                f"{pf[rows][~ok][0]:g} Pa: it leaves the model's range or snaps to another shape"
            )
        F[rows] = got
    return F.reshape(p.shape)
