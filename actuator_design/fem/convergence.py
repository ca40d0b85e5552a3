"""Mesh convergence: Richardson extrapolation of a FEM output from three meshes.

With a characteristic element size h (here ``(V_mesh / n_cells)^(1/3)``) and an output converging as
``f(h) = f_0 + C h^q``, three meshes give three equations for f_0, C and q (Richardson 1911; Roache 1998,
*Verification and Validation in Computational Science and Engineering*, ch. 5, for unequal refinement
ratios): q solves ``(f_1 - f_2) / (f_2 - f_3) = (h_1^q - h_2^q) / (h_2^q - h_3^q)`` (bisection on
0.1 <= q <= 8), then ``C = (f_1 - f_2) / (h_1^q - h_2^q)`` and ``f_0 = f_3 - C h_3^q``. A non-monotone
sequence (no such q) is reported as such, not extrapolated.
"""

from __future__ import annotations

import numpy as np


def richardson(h, f) -> dict:
    """``{"limit", "order", "C", "monotone"}`` from sizes ``h`` (coarse to fine) and values ``f``."""
    h = np.asarray(h, float)
    f = np.asarray(f, float)
    if h.shape != (3,) or f.shape != (3,) or not (h[0] > h[1] > h[2] > 0):
        raise ValueError("three sizes h1 > h2 > h3 > 0 and three values are needed")
    d12, d23 = f[0] - f[1], f[1] - f[2]
    if d23 == 0 or d12 / d23 <= 0:
        return {"limit": float(f[2]), "order": None, "C": None, "monotone": False}
    r = d12 / d23

    def g(q):
        return (h[0] ** q - h[1] ** q) / (h[1] ** q - h[2] ** q) - r

    lo, hi = 0.1, 8.0
    if g(lo) * g(hi) > 0:
        return {"limit": float(f[2]), "order": None, "C": None, "monotone": True}
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    q = 0.5 * (lo + hi)
    C = d12 / (h[0] ** q - h[1] ** q)
    return {"limit": float(f[2] - C * h[2] ** q), "order": float(q), "C": float(C), "monotone": True}


def element_size_m(tmesh) -> float:
    """``(V / n_cells)^(1/3)`` of a tube mesh (m): the size the convergence study refines."""
    import felupe as fem

    V = float(np.sum(fem.RegionHexahedron(tmesh.mesh).dV))
    return (V / tmesh.n_cells) ** (1.0 / 3.0)
