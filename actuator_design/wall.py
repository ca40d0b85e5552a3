"""The wall's axial law: an incompressible tube stretched axially with its outer radius held by the turns.

Kinematics (exact, large strain): axial stretch lambda, outer radius held at ``lambda_2 r_o`` (the rings),
incompressibility maps a reference radius R to the current r with

    r^2 = lambda_2^2 r_o^2 - (r_o^2 - R^2) / lambda,     lambda_theta = r / R,   lambda_r = 1 / (lambda lambda_theta)

so the bore opens as the wall stretches and thins from the inside. The energy per reference length is
``E(lambda) = int_{r_i}^{r_o} W(lambda, lambda_theta, lambda_r) 2 pi R dR`` for any incompressible model W of
``elastomers.hyperelastic`` (principal-stretch energy), and the axial force is ``F = dE/dlambda`` (the
rings' radial reaction does no work). The wall's nominal axial stress is ``P(lambda) = F / A_w``.

Small strain (hand-worked): ``P = mu (3 + rho^2)(lambda - 1)``, rho = r_o / r_i: the thick-wall factor
(3 + rho^2)/4 = 1.39 over planar tension (4 mu) for the paper's tube. At large strain the held tube is
softer than that factor times planar tension: for neo-Hookean at lambda = 1.2, 0.874 of it (tested).

:mod:`actuator_design.bending` applies this law fibre by fibre at the local stretch ``1 + kappa lambda_2 d``
(an approximation: a bent section is not uniformly stretched); below lambda = 1 (compressed fibres,
payload shapes only) it uses the planar-tension law times the thick-wall factor, which has the same slope at
lambda = 1.

Quadrature: Gauss-Legendre with :data:`N_R` nodes over the wall; the force by a central difference of the
energy in ln(lambda) with step :data:`H`; both converged to 1e-7 relative (tests).

Neo-Hookean in closed form (:func:`neo_hookean_stress`, worked by hand): with ``c = lambda_2^2 r_o^2 -
r_o^2 / lambda`` (so ``r^2 = c + R^2 / lambda``) and ``b = lambda c``, W = mu/2 (lambda^2 + lambda_theta^2 +
lambda_r^2 - 3) integrates to

    E / (pi mu) = (lambda^2 - 3 + 2 / lambda) A + c ln(r_o / r_i) - (c / 2) ln((b + r_o^2) / (b + r_i^2)),

A = (r_o^2 - r_i^2) / 2, and dE/dlambda follows term by term; P = mu (3 + rho^2)(lambda - 1) at small
strain, as above. The other models use the quadrature.
"""

from __future__ import annotations

import numpy as np

from elastomers.hyperelastic import NeoHookean

N_R = 16
H = 1e-5
_GAUSS = np.polynomial.legendre.leggauss(N_R)  # nodes and weights on [-1, 1]


def thick_wall_factor(r_out_m, r_in_m) -> float:
    """``(3 + rho^2) / 4`` with rho = r_o / r_i: the held tube's small-strain modulus over planar tension's."""
    rho = float(r_out_m) / float(r_in_m)
    return (3.0 + rho * rho) / 4.0


def neo_hookean_stress(mu, lam, lam2, r_out_m, r_in_m):
    """Nominal axial stress (Pa) of the held neo-Hookean tube, ``P = (dE/dlambda) / A_w`` in closed form.

    ``dE/dlambda / (pi mu) = 2 A (lambda - lambda^-2) - r_o^2 / (2 lambda^2) [ln(1 + b/r_o^2) - ln(1 + b/r_i^2)]
    - (c/2) lambda_2^2 r_o^2 (r_i^2 - r_o^2) / ((b + r_o^2)(b + r_i^2))`` (module docstring; the first log pair
    is ``ln(r_o/r_i) - 1/2 ln((b + r_o^2)/(b + r_i^2))`` written without its cancellation at small strain).
    Valid for lambda, lambda_2 >= 1 (the bore stays open: ``b + r_i^2 = lambda r_bore^2 > 0``).
    """
    lam = np.asarray(lam, float)
    lam2 = np.asarray(lam2, float)
    ro2, ri2 = float(r_out_m) ** 2, float(r_in_m) ** 2
    A = 0.5 * (ro2 - ri2)
    c = lam2 * lam2 * ro2 - ro2 / lam
    b = lam * c
    dE = (
        2.0 * A * (lam - 1.0 / (lam * lam))
        - ro2 / (2.0 * lam * lam) * (np.log1p(b / ro2) - np.log1p(b / ri2))
        - 0.5 * c * lam2 * lam2 * ro2 * (ri2 - ro2) / ((b + ro2) * (b + ri2))
    )
    return float(mu) * dE / (ro2 - ri2)


def _energy(model, lam, lam2, r_out, r_in, R, w):
    """Energy per reference length (J/m) at axial stretch ``lam`` (...,) and held outer stretch ``lam2``."""
    lam = lam[..., None]
    lam2 = lam2[..., None]
    r2 = lam2 * lam2 * r_out * r_out - (r_out * r_out - R * R) / lam
    lt = np.sqrt(np.maximum(r2, 1e-300)) / R
    lr = 1.0 / (lam * lt)
    W = model.energy_stretches(np.broadcast_to(lam, lt.shape), lt, lr)
    return np.sum(W * (2.0 * np.pi * R * w), axis=-1)


#: stretch grid of the tabulated law: lambda = 1 + LAM_SPAN t^2, t in [0, 1] (dense near 1)
LAM_SPAN = 4.5
N_GRID = 2401
_CURVES: dict = {}


def _curve(model, lam2, r_out_m, r_in_m):
    """(lambda grid, P) of the held tube at one outer hoop stretch, memoised on the model's values."""
    key = (
        type(model).__name__,
        tuple(float(v) for v in np.ravel(model.to_vector())),
        round(float(lam2), 12),
        float(r_out_m),
        float(r_in_m),
    )
    hit = _CURVES.get(key)
    if hit is not None:
        return hit
    x, wx = _GAUSS
    R = 0.5 * (r_out_m - r_in_m) * x + 0.5 * (r_out_m + r_in_m)
    w = 0.5 * (r_out_m - r_in_m) * wx
    lam = 1.0 + LAM_SPAN * np.linspace(0.0, 1.0, N_GRID) ** 2
    l2 = np.full(lam.shape, float(lam2))
    Ep = _energy(model, lam * np.exp(H), l2, r_out_m, r_in_m, R, w)
    Em = _energy(model, lam * np.exp(-H), l2, r_out_m, r_in_m, R, w)
    P = (Ep - Em) / (2.0 * H * lam) / (np.pi * (r_out_m**2 - r_in_m**2))
    if float(lam2) == 1.0:
        P[0] = 0.0  # the unstrained tube carries no stress (the difference quotient leaves rounding there)
    if len(_CURVES) > 4096:
        _CURVES.clear()
    _CURVES[key] = (lam, P)
    return lam, P


def axial_stress(model, lam, lam2, r_out_m, r_in_m):
    """Nominal axial stress of the held tube (Pa) at axial stretch ``lam`` and outer hoop stretch ``lam2``.

    Vectorised (broadcast): the law is tabulated once per distinct lambda_2 on :data:`N_GRID` stretches
    (1 .. 1 + :data:`LAM_SPAN`, interpolated linearly: 2e-6 relative). ``lam < 1`` uses the planar-tension
    law times :func:`thick_wall_factor` from the value at 1. Neo-Hookean: :func:`neo_hookean_stress` (exact,
    no table), NaN beyond the same range.
    """
    lam, lam2 = np.broadcast_arrays(np.asarray(lam, float), np.asarray(lam2, float))
    if type(model) is NeoHookean:
        P = neo_hookean_stress(model.mu, np.maximum(lam, 1.0), lam2, r_out_m, r_in_m)
        out = np.where(lam > 1.0 + LAM_SPAN, np.nan, P)
    else:
        out = np.empty(lam.shape)
        u, inv = np.unique(lam2, return_inverse=True)
        inv = inv.reshape(lam.shape)
        for k, l2 in enumerate(u):
            m = inv == k
            g, P = _curve(model, l2, r_out_m, r_in_m)
            out[m] = np.interp(np.maximum(lam[m], 1.0), g, P, right=np.nan)
    low = lam < 1.0
    if np.any(low):
        P_pt, _ = model.nominal_stress_biaxial(lam[low], lam2[low])
        P0_pt, _ = model.nominal_stress_biaxial(np.ones(int(low.sum())), lam2[low])
        out[low] = out[low] + thick_wall_factor(r_out_m, r_in_m) * (P_pt - P0_pt)
    return out
