"""Exact large-strain inflation of a neo-Hookean thick-walled tube in plane strain: the FEM's first check.

Incompressible neo-Hookean wall (W = mu/2 (I1 - 3)), reference radii A < B, axial stretch 1 (plane
strain), internal pressure p, free outer surface. Incompressibility maps R to
``r^2 = R^2 + a^2 - A^2``; with the hoop stretch ``l = r/R`` the radial equilibrium
``d sigma_r / dr = (sigma_t - sigma_r) / r`` integrates in closed form (Ogden 1984, *Non-Linear Elastic
Deformations*, sec. 5.3.2; Holzapfel 2000, *Nonlinear Solid Mechanics*, sec. 6.9)::

    p = mu [ ln(l_a / l_b) + (l_b^-2 - l_a^-2) / 2 ],    l_b^2 = 1 + (l_a^2 - 1) A^2 / B^2

with ``l_a = a/A`` the bore stretch and ``l_b = b/B`` the outer stretch. Hand check: A = 5, B = 8,
l_a = 1.2 gives l_b^2 = 1.171875, p/mu = ln(1.2/1.082532) + (0.853333 - 0.694444)/2 = 0.103018 +
0.079444 = 0.182463.
"""

from __future__ import annotations

import numpy as np


def inflation_pressure(bore_stretch, r_in_m, r_out_m, mu_Pa):
    """Internal pressure (Pa) that holds a plane-strain neo-Hookean tube at ``bore_stretch`` (vectorised)."""
    la = np.asarray(bore_stretch, dtype=float)
    lb = np.sqrt(1.0 + (la**2 - 1.0) * (r_in_m / r_out_m) ** 2)
    return mu_Pa * (np.log(la / lb) + 0.5 * (lb**-2 - la**-2))


def bore_stretch(pressure_Pa, r_in_m, r_out_m, mu_Pa):
    """Inverse of :func:`inflation_pressure` by bisection (p is monotone in l_a for plane strain)."""
    p = np.atleast_1d(np.asarray(pressure_Pa, float))
    lo = np.ones_like(p)
    hi = np.full_like(p, 50.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        up = inflation_pressure(mid, r_in_m, r_out_m, mu_Pa) < p
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    out = 0.5 * (lo + hi)
    return float(out[0]) if np.ndim(pressure_Pa) == 0 else out
