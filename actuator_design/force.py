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

**Segments in series** (:func:`segmented_blocked_force`): the same constant-curvature balance, taken about
the base of the first bending segment j (as :mod:`actuator_design.evaluate` takes the straight-held force).
The tube bends freely (:func:`~actuator_design.evaluate.evaluate`) up to the contact pressure p_c where its
tip angle is theta; from there the stop holds that shape: each bending segment keeps its curvature at p_c,
each extending segment its stretch at p (the cell is frictionless along x). Then::

    F(theta, p) = (M_p,j + M_q,j - M_w(kappa_j(p_c) / c_kappa,j, lambda_2,j)) / a,   F = 0 for p < p_c

with the section laws at segment j's pitch on the whole tube (turns ``N_j L / L_j``, as evaluate) and the arm
``a`` the tip's x minus the segment's base x in the held pose (:func:`~actuator_design.kinematics.
pose_from_segments`). p_c is interpolated on a ramp of :data:`N_CONTACT_GRID` pressures. For a uniform tube,
or bending segments of one pitch, this is the uniform balance above exactly (test); held straight it is
evaluate's blocked force. The held-shape assumption is the model's, as the uniform arc is; the FEM's load cell
(:mod:`actuator_design.fem.simulate`, ``blocked_force=theta``) is the reference for segmented tubes too.
"""

from __future__ import annotations

import numpy as np

from actuator_design import turns as _turns_model
from actuator_design.bending import curvature_factor, pressure_moment, wall_moment, wall_pressure_moment
from actuator_design.evaluate import evaluate
from actuator_design.kinematics import pose_from_segments, tip_from_angle
from hea_core.errors import InputError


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
    """Tip force (N) on a stop holding a tube of segments in series at tip angle ``angle_rad`` (module
    docstring, segments): arrays of one shape, checked by :func:`blocked_force`."""
    model = design.model() if model is None else model
    p, th = (np.asarray(a, float) for a in (pressure_Pa, angle_rad))
    segs = design.segments
    bend = [i for i, s in enumerate(segs) if s.bending]
    if not bend:
        return np.zeros(p.shape)
    j = bend[0]
    L = design.length_m
    pg = np.unique(np.concatenate([np.linspace(0.0, float(np.max(p, initial=0.0)), N_CONTACT_GRID), p.ravel()]))
    r = evaluate(design, pg, model=model, fem_correction=fem_correction)
    A = r.tip_theta_rad
    # the contact pressure of each angle: the free ramp's first crossing (0 held straight)
    pf, thf = p.ravel(), th.ravel()
    reached = A[None, :] >= thf[:, None]
    k = np.where(reached.any(axis=1), np.argmax(reached, axis=1), -1)
    k0, k1 = np.maximum(k - 1, 0), np.maximum(k, 0)
    dA = A[k1] - A[k0]
    w = np.where(dA > 0, (thf - A[k0]) / np.where(dA > 0, dA, 1.0), 0.0)

    def at_contact(a):  # (n_seg, n_grid) -> (n_seg, n) held values
        return a[:, k0] + w * (a[:, k1] - a[:, k0])

    held = np.where(thf > 0, at_contact(r.segment_angle_rad), 0.0)
    kappa_j = np.where(thf > 0, at_contact(r.segment_curvature_1_per_m)[j], 0.0)
    lengths = np.array([np.interp(pf, pg, r.segment_length_m[i]) for i in range(len(segs))])
    # the arm: tip minus the first bending segment's base along x (the extending segments before it are
    # straight, so its base frame is the clamp's)
    arm, _, _ = pose_from_segments(lengths[j:], held[j:])
    uniform = design.replace(segments=(), length_m=L, fiber_turns=design.fiber_turns)
    n_eq = segs[j].fiber_turns * L / segs[j].length_m
    M = net_moment(uniform, pf, kappa_j, model, fem_correction, n_eq)
    p_c = pg[k0] + w * (pg[k1] - pg[k0])
    F = np.where((k >= 0) & (pf >= p_c) & (arm > 0), np.maximum(M, 0.0) / np.where(arm > 0, arm, 1.0), 0.0)
    return F.reshape(p.shape)
