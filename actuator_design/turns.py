"""What the hoop turns do: ballooning between turns, and stiffening of the outer skin by dense winding.

Ballooning (radial growth between turns)
    The wall between two turns is a cylindrical shell strip held at the turns. Axisymmetric thin-shell
    bending (Timoshenko & Woinowsky-Krieger 1959, *Theory of Plates and Shells*, 2nd ed., section 114,
    eq. 274, and the ring-stiffened pipe of section 119)::

        D w'''' + (E t / a^2) w = p (1 - nu/2) ,   beta^4 = 3 (1 - nu^2) / (a^2 t^2)

    with mean radius a = (r_i + r_o)/2, wall t = r_o - r_i, E = 3 mu0 and nu = 1/2 (incompressible); the
    (1 - nu/2) is the closed-end axial stress's Poisson share. Turns are rigid rings (the aramid is ~1e4x
    stiffer than the elastomer): over a clear span l = max(L/N - d_f, 0), centred on x = 0,
    ``w = w0 [1 + A cosh(bx) cos(bx) + B sinh(bx) sin(bx)]`` with w = w' = 0 at x = +-l/2 (symmetry of equal
    spans), ``w0 = p a^2 (1 - nu/2) / (E t)`` the free-shell growth. Its span mean gives the hoop stretch of
    the wall ``lambda_2 = 1 + mean(w)/a = 1 + g p`` used by the bending model; mid-span growth gives the
    ballooning check. N = 0 gives the free shell (factor 1).

    Validity: thin-shell theory wants t/a << 1; here t/a = 0.46, so the numbers are indicative (the shell
    decay length 1/beta = 3.6 mm is what matters: pitches below ~1/beta suppress ballooning). It is linear
    (small strain): :data:`BALLOON_LIMIT` (mid-span hoop strain 0.25) is where the design is declared
    outside the model (a "ballooning limit"), not a burst prediction.

Dense-winding stiffening
    Assumption: under winding tension and pressure the turns bed into the soft wall, so the outer skin of
    thickness d_f is a unidirectional fibre/elastomer layer with the fibres across the tube axis. Its axial
    modulus is the transverse modulus of Halpin & Tsai (Halpin & Kardos 1976, Polym. Eng. Sci. 16(5)
    344-352, xi = 2 for circular fibres)::

        E_T / E_m = (1 + xi eta phi) / (1 - eta phi),   eta = (E_f/E_m - 1) / (E_f/E_m + xi)

    with fibre fraction ``phi = (pi/4) min(N d_f / L, 1)`` (circular yarns, side by side at full packing).
    The skin's stress is the matrix model's stress times E_T/E_m. ``Design.winding_stiffening=False``
    removes it (loose, sliding turns). No constant here is fitted to the paper.
"""

from __future__ import annotations

import numpy as np

from actuator_design.geometry import FIBER_MODULUS_PA

#: Halpin-Tsai shape factor for the transverse modulus of circular fibres (Halpin & Kardos 1976)
XI_TRANSVERSE = 2.0
#: mid-span hoop strain beyond which the linear ring-stiffened shell is not trusted ("ballooning limit")
BALLOON_LIMIT = 0.25
NU = 0.5


def _spans(length_m, fiber_turns, fiber_diameter_m):
    n = np.asarray(fiber_turns, dtype=float)
    with np.errstate(divide="ignore"):
        pitch = np.where(n > 0, np.asarray(length_m, dtype=float) / np.where(n > 0, n, 1.0), np.inf)
    return np.maximum(pitch - fiber_diameter_m, 0.0)


def balloon_factors(length_m, r_out_m, r_in_m, fiber_turns, fiber_diameter_m):
    """(mean, mid-span) radial growth between turns as fractions of the free-shell growth w0 (-).

    Vectorised; N = 0 gives (1, 1); a clear span of 0 gives (0, 0).
    """
    a = 0.5 * (np.asarray(r_in_m, float) + np.asarray(r_out_m, float))
    t = np.asarray(r_out_m, float) - np.asarray(r_in_m, float)
    beta = (3.0 * (1.0 - NU**2) / (a * a * t * t)) ** 0.25
    span = _spans(length_m, fiber_turns, fiber_diameter_m)
    u = np.minimum(beta * span / 2.0, 30.0)  # beyond u = 30 the end effects are below 1e-13 of w0
    u = np.where(np.isfinite(span), u, 30.0)
    ch, sh, c, s = np.cosh(u), np.sinh(u), np.cos(u), np.sin(u)
    # w(+-u) = 0 and w'(+-u) = 0 for w/w0 = 1 + A ch c + B sh s
    a11, a12 = ch * c, sh * s
    a21, a22 = sh * c - ch * s, ch * s + sh * c
    det = a11 * a22 - a12 * a21
    safe = np.abs(det) > 0
    det = np.where(safe, det, 1.0)
    A = np.where(safe, -a22 / det, 0.0)
    B = np.where(safe, a21 / det, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = 1.0 + (A * (sh * c + ch * s) + B * (ch * s - sh * c)) / (2.0 * np.where(u > 0, u, 1.0))
    mid = 1.0 + A
    zero = u <= 1e-9
    mean = np.where(zero, 0.0, np.clip(mean, 0.0, 1.0))
    mid = np.where(zero, 0.0, np.clip(mid, 0.0, 1.5))
    free = ~np.isfinite(_spans(length_m, fiber_turns, fiber_diameter_m))
    return np.where(free, 1.0, mean), np.where(free, 1.0, mid)


def hoop_compliance(length_m, r_out_m, r_in_m, fiber_turns, fiber_diameter_m, mu0_Pa):
    """(g_mean, g_mid) in ``lambda_2 = 1 + g p`` (1/Pa): mean and mid-span hoop strain per pressure."""
    a = 0.5 * (np.asarray(r_in_m, float) + np.asarray(r_out_m, float))
    t = np.asarray(r_out_m, float) - np.asarray(r_in_m, float)
    E = 3.0 * np.asarray(mu0_Pa, float)
    w0_per_p = a * a * (1.0 - NU / 2.0) / (E * t)
    fm, fmid = balloon_factors(length_m, r_out_m, r_in_m, fiber_turns, fiber_diameter_m)
    return w0_per_p * fm / a, w0_per_p * fmid / a


def fiber_fraction(length_m, fiber_turns, fiber_diameter_m):
    """Area fraction of fibre in the outer skin, ``(pi/4) min(N d_f / L, 1)`` (-)."""
    cover = np.minimum(np.asarray(fiber_turns, float) * fiber_diameter_m / np.asarray(length_m, float), 1.0)
    return np.pi / 4.0 * cover


def skin_stiffening(length_m, fiber_turns, fiber_diameter_m, mu0_Pa, enabled=True):
    """Halpin-Tsai factor E_T / E_m of the wound outer skin (-); 1 when ``enabled`` is False."""
    phi = fiber_fraction(length_m, fiber_turns, fiber_diameter_m)
    ratio = FIBER_MODULUS_PA / (3.0 * np.asarray(mu0_Pa, float))
    eta = (ratio - 1.0) / (ratio + XI_TRANSVERSE)
    s = (1.0 + XI_TRANSVERSE * eta * phi) / (1.0 - eta * phi)
    return np.where(np.asarray(enabled, bool), s, 1.0)
