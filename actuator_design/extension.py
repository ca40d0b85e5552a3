"""Free extension of a segment without the axial fibre: axial force balance of the tube held by its turns.

An extending segment (reference length L, no strain-limiting layer) stays straight and lengthens uniformly
by the axial stretch lambda while the turns hold its outer radius at ``lambda_2 r_o``. With the held-tube
kinematics of :mod:`actuator_design.wall` (incompressible wall) the bore volume is

    V(lambda) = pi (lambda_2 r_o)^2 lambda L - A_w L,     A_w = pi (r_o^2 - r_i^2)

and the wall's energy is ``L E(lambda)`` with ``dE/dlambda = A_w P_t(lambda, lambda_2)`` (P_t the held
tube's nominal axial stress, :func:`actuator_design.wall.axial_stress`, any ``elastomers.hyperelastic``
model). The stationary point of ``L E - p V`` (virtual work, the energy method Connolly, Walsh & Bertoldi
2017, PNAS 114(1) 51-56, use for fibre-reinforced extending segments; here with the hoop-wound limit of the
winding angle, alpha -> 90 deg) is the axial balance::

    A_w P_t(lambda, lambda_2) = p pi (lambda_2 r_o)^2

the pressure acting on the tube's whole outer section, as in the bending balance of
:mod:`actuator_design.bending` (``M_p + M_q = p pi r_o^3``). Small strain (hand-worked, tested):
``lambda - 1 = p r_o^2 / (mu (3 + rho^2)(r_o^2 - r_i^2))``, rho = r_o / r_i: the paper's tube in PDMS
(mu = 0.502 MPa) stretches 2.9 % at 50 kPa. Added volume: ``dV = pi r_o^2 L (lambda_2^2 lambda - 1)``.
lambda_2 = 1 + g p is the ballooning between turns of :mod:`actuator_design.turns` (span mean), the same as
for bending.

**Bonded ends** (the clamp at the base, the cap's plug at the tip): there the wall's section is held, so it
neither thins nor stretches (incompressible: ``lambda_r = lambda_theta = 1`` gives ``lambda = 1``), and the
free stretch builds up over an end zone. Its length follows from the principle of minimum potential energy
(Rayleigh-Ritz in the radius, exact in x): with the held tube's far field ``u_r = u_inf(r) g(x)``,
``u_inf = eps (r_o^2 - r^2) / (2 r)`` (outer radius held, the bore growing as the wall thins), and
``u_x = eps G(x)``, ``G' = g`` (which keeps the wall exactly incompressible, plane sections plane), the
linear energy density ``mu eps:eps`` per unit length is ``a g^2 + b g'^2`` with::

    a = (mu/2) (3 + rho^2) A_w eps^2                      (the held tube's axial law above)
    b = (mu/2) int u_inf^2 2 pi r dr = (pi mu eps^2 / 4) I,
    I = r_o^4 ln(r_o/r_i) - r_o^2 (r_o^2 - r_i^2) + (r_o^4 - r_i^4) / 4

(the shear ``eps_rx = u_inf g' / 2``). The pressure's work is linear in g, so the potential is
``int a (g - 1)^2 + b g'^2 dx`` up to a constant; its Euler-Lagrange equation with ``g(0) = 0`` gives
``g = 1 - exp(-x / l_e)`` and a lost extension of ``eps l_e`` per bonded end::

    l_e = sqrt(b / a) = sqrt(I / (2 (3 + rho^2) (r_o^2 - r_i^2)))        (:func:`end_zone_length`)

0.827 mm for the paper's section (r_o 8 mm, r_i 5 mm); the thin-wall limit is ``t / sqrt(12)`` (t the wall).
A segment with ``n`` bonded ends stretches by lambda over ``L - n l_e`` and not over ``n l_e`` (the same
length at large strain, an assumption): length ``lambda L - (lambda - 1) n l_e``, added volume
``pi r_o^2 [(L - n l_e)(lambda_2^2 lambda - 1) + n l_e (lambda_2^2 - 1)]``. A junction with a bending
segment is not bonded (its wall is free to thin): no end zone there.

Solved by vectorised bisection on lambda in [1, :data:`actuator_design.bending.LAMBDA_MAX`] (60 halvings:
1e-17 of the interval); where the wall already carries the load at lambda = 1 (ballooning with few turns) the
segment does not shorten: lambda = 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design import turns as _turns_model
from actuator_design.bending import BALLOONING, LAM2_NODES, LAMBDA_MAX, OK, OVERSTRETCH
from actuator_design.wall import axial_stress
from hea_core.errors import InputError

N_BISECT = 60


@dataclass
class Extension:
    """Free extension at each pressure (arrays of the pressure's shape)."""

    pressure_Pa: np.ndarray
    stretch: np.ndarray  # axial stretch lambda (-) away from the bonded ends
    mean_stretch: np.ndarray  # stretched length over L (-): lambda less the bonded ends' zones
    lam2: np.ndarray  # mean hoop stretch of the outer wall
    hoop_strain_mid: np.ndarray  # mid-span hoop strain between turns
    volume_m3: np.ndarray  # added bore volume over the segment's V0 (m^3)
    status: np.ndarray  # bending's status codes: OK, OVERSTRETCH, BALLOONING


def axial_force_balance(design, stretch, lam2, pressure_Pa, model=None):
    """Residual ``A_w P_t(lambda, lambda_2) - p pi (lambda_2 r_o)^2`` (N) of the balance (module docstring)."""
    model = design.model() if model is None else model
    lam, l2, p = np.broadcast_arrays(*(np.asarray(a, float) for a in (stretch, lam2, pressure_Pa)))
    P = axial_stress(model, lam, l2, design.r_out_m, design.r_in_m)
    return design.wall_area_m2 * P - p * np.pi * (l2 * design.r_out_m) ** 2


def end_zone_length(r_out_m, r_in_m) -> float:
    """End zone ``l_e`` (m) of a bonded end (module docstring): ``sqrt(I / (2 (3 + rho^2)(r_o^2 - r_i^2)))``,
    ``I = r_o^4 ln(r_o/r_i) - r_o^2 (r_o^2 - r_i^2) + (r_o^4 - r_i^4)/4``, rho = r_o/r_i (radii in m)."""
    ro, ri = float(r_out_m), float(r_in_m)
    if not (0 < ri < ro):
        raise InputError(f"end zone needs 0 < r_in < r_out, got r_in {ri!r} m, r_out {ro!r} m", column="r_in_m")
    integral = ro**4 * np.log(ro / ri) - ro**2 * (ro**2 - ri**2) + (ro**4 - ri**4) / 4.0
    return float(np.sqrt(integral / (2.0 * (3.0 + (ro / ri) ** 2) * (ro**2 - ri**2))))


def extend(design, length_m, fiber_turns, pressure_Pa, model=None, bonded_ends=0) -> Extension:
    """Free extension of a segment of ``length_m`` (m) with ``fiber_turns`` of ``design``'s section and
    material at ``pressure_Pa`` (Pa, >= 0), vectorised; a status per point instead of raising.
    ``bonded_ends`` (0, 1 or 2): how many of its ends are held by the clamp or the cap (module docstring)."""
    if bonded_ends not in (0, 1, 2):
        raise InputError(f"bonded_ends must be 0, 1 or 2, got {bonded_ends!r}", column="bonded_ends")
    model = design.model() if model is None else model
    p = np.asarray(pressure_Pa, float)
    if np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa", column="pressure_Pa")
    g_mean, g_mid = _turns_model.hoop_compliance(
        length_m, design.r_out_m, design.r_in_m, fiber_turns, design.fiber_diameter_m, model.mu0
    )
    lam2 = 1.0 + np.asarray(g_mean, float) * p
    mid = np.asarray(g_mid, float) * p
    lo = np.ones(p.shape)
    hi = np.full(p.shape, LAMBDA_MAX)
    f_hi = axial_force_balance(design, hi, lam2, p, model)
    # NaN beyond the law's range counts as "stiff enough": the root, if any, is below it
    over = np.isfinite(f_hi) & (f_hi < 0)
    for _ in range(N_BISECT):
        mid_l = 0.5 * (lo + hi)
        f = axial_force_balance(design, mid_l, lam2, p, model)
        up = np.isfinite(f) & (f < 0)
        lo = np.where(up, mid_l, lo)
        hi = np.where(up, hi, mid_l)
    lam = np.where(p > 0, 0.5 * (lo + hi), 1.0)
    lam = np.where(axial_force_balance(design, np.ones(p.shape), lam2, p, model) >= 0, 1.0, lam)
    status = np.where(over, OVERSTRETCH, OK)
    status = np.where((lam2 > LAM2_NODES[-1]) | (mid > _turns_model.BALLOON_LIMIT), BALLOONING, status)
    L = float(length_m)
    held = min(bonded_ends * end_zone_length(design.r_out_m, design.r_in_m), L)
    dV = np.pi * design.r_out_m**2 * ((L - held) * (lam2 * lam2 * lam - 1.0) + held * (lam2 * lam2 - 1.0))
    mean = 1.0 + (lam - 1.0) * (L - held) / L
    return Extension(p, lam, mean, lam2, mid, dV, status.astype(int))
