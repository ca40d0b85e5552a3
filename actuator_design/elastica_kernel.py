"""The elastica's RK4 march, compiled: the shooting's hot loop (:mod:`actuator_design.elastica`).

One call integrates, for every row (a pressure and a payload) and every candidate base moment m(0), the
planar elastica of :mod:`actuator_design.elastica` along its pieces (segments), base to tip::

    phi' = kappa_i(M_p,i + m),   m' = -(cos(phi) g_y - sin(phi) g_x) (m_tip + W_i + rho_i (l_i - s)),
    x' = cos(phi),   y' = sin(phi)

with fixed-step classical RK4 (n_i steps over the piece's current length l_i). A piece's law is either the
tabulated wall law (``kind`` 0: kappa interpolated linearly in a strictly increasing table of M - M_lo per
row, the argument clamped to the table's ends, as :class:`actuator_design.elastica._RowTables`:
:func:`hea_core.interp_kernel.interp_held`) or the linear law ``kappa = M / B`` (``kind`` 1, an extending
segment). It inlines that compiled lookup, so its cache is stamped by hea_core's sources too
(:mod:`hea_core.numbacache`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hea_core.interp_kernel import interp_held
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("hea_core",))


@njit(cache=CACHE, inline="always")
def _kappa(kind, Mq, tab_M, tab_K, lo, B):
    if kind == 1:
        return Mq / B
    return interp_held(Mq - lo, tab_M, tab_K)


@njit(cache=CACHE)
def march(m0, m_tip, g, kinds, tab_M, tab_K, lo, B, Mp, length, steps, rho, beyond, keep):
    """RK4 over the pieces for every row and candidate (module docstring).

    Parameters
    ----------
    m0 : (n, c) float64
        Base moments (N m).
    m_tip : (n,) float64
        Tip mass of each row (kg).
    g : (2,) float64
        Gravity (m/s^2).
    kinds : (P,) int64
        0 tabulated, 1 linear.
    tab_M, tab_K : (P, n, k) float64
        Per piece and row: M - M_lo (N m, strictly increasing) and kappa (1/m); unused for linear pieces.
    lo : (P, n) float64
        M_lo of the table (N m).
    B : (P,) float64
        Bending stiffness of a linear piece (N m^2).
    Mp, length, rho, beyond : (P, n) float64
        Pressure moment (N m), current length (m), mass per current length (kg/m), tube mass beyond the
        piece (kg).
    steps : (P,) int64
    keep : bool
        Return every node's state, else the tip's.

    Returns
    -------
    (4, n, c, S + 1) with ``keep`` (S the total steps), else (4, n, c): x, y, phi, m.
    """
    n, c = m0.shape
    P = kinds.size
    S = 0
    for i in range(P):
        S += steps[i]
    out = np.zeros((4, n, c, S + 1 if keep else 1))
    gx, gy = g[0], g[1]
    for r in range(n):
        for j in range(c):
            x = 0.0
            y = 0.0
            phi = 0.0
            m = m0[r, j]
            node = 0
            if keep:
                out[3, r, j, 0] = m
            for i in range(P):
                kd = kinds[i]
                TM = tab_M[i, r]
                TK = tab_K[i, r]
                L = length[i, r]
                h = L / steps[i]
                mp = Mp[i, r]
                l0 = lo[i, r]
                b = B[i]
                base = m_tip[r] + beyond[i, r]
                rh = rho[i, r]
                sl = 0.0
                for _ in range(steps[i]):
                    # stage 1..4: (x', y', phi', m') at (s, state)
                    c1, s1 = np.cos(phi), np.sin(phi)
                    k1 = _kappa(kd, mp + m, TM, TK, l0, b)
                    q1 = -(c1 * gy - s1 * gx) * (base + rh * (L - sl))
                    p2 = phi + 0.5 * h * k1
                    m2 = m + 0.5 * h * q1
                    c2, s2 = np.cos(p2), np.sin(p2)
                    k2 = _kappa(kd, mp + m2, TM, TK, l0, b)
                    q2 = -(c2 * gy - s2 * gx) * (base + rh * (L - sl - 0.5 * h))
                    p3 = phi + 0.5 * h * k2
                    m3 = m + 0.5 * h * q2
                    c3, s3 = np.cos(p3), np.sin(p3)
                    k3 = _kappa(kd, mp + m3, TM, TK, l0, b)
                    q3 = -(c3 * gy - s3 * gx) * (base + rh * (L - sl - 0.5 * h))
                    p4 = phi + h * k3
                    m4 = m + h * q3
                    c4, s4 = np.cos(p4), np.sin(p4)
                    k4 = _kappa(kd, mp + m4, TM, TK, l0, b)
                    q4 = -(c4 * gy - s4 * gx) * (base + rh * (L - sl - h))
                    x += h / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
                    y += h / 6.0 * (s1 + 2.0 * s2 + 2.0 * s3 + s4)
                    phi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
                    m += h / 6.0 * (q1 + 2.0 * q2 + 2.0 * q3 + q4)
                    sl += h
                    node += 1
                    if keep:
                        out[0, r, j, node] = x
                        out[1, r, j, node] = y
                        out[2, r, j, node] = phi
                        out[3, r, j, node] = m
            if not keep:
                out[0, r, j, 0] = x
                out[1, r, j, 0] = y
                out[2, r, j, 0] = phi
                out[3, r, j, 0] = m
    return out
