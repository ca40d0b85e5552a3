"""Circle (constant-curvature arc) fits that stay unbiased on short arcs and exact for straight lines.

Circles and lines are written in the algebraic form ``A (x^2 + y^2) + B x + C y + D = 0`` (a line when
A = 0), so a nearly straight tube needs no special case: the curvature is ``2A`` under the normalisation
``B^2 + C^2 - 4 A D = 1``.

* :func:`kasa_fit` - the classical algebraic fit (I. Kasa, IEEE Trans. Instrum. Meas. 25, 1976); biased
  toward small circles on short noisy arcs, kept only for comparison.
* :func:`hyper_fit` - Al-Sharadqa & Chernov's "hyperaccurate" algebraic fit (Electron. J. Statist. 3,
  886-911, 2009; moment form of Chernov's CircleFitByHyper), with no essential bias up to second order
  in the noise.
* :func:`geometric_fit` - minimises the true geometric distances with the curvature as a parameter
  (N. Chernov and C. Lesort, "Least squares fitting of circles", J. Math. Imaging Vision 23, 2005):
  ``(A, D, theta)`` with ``B = sqrt(1 + 4AD) cos(theta)``, ``C = sqrt(1 + 4AD) sin(theta)`` and the
  signed distance ``d_i = 2 P_i / (1 + sqrt(1 + 4 A P_i))``, ``P_i = A z_i + B x_i + C y_i + D``. It is
  started from the hyper fit and solved by Gauss-Newton.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from hea_core.errors import ModelError, ParameterError


@dataclass(frozen=True)
class CircleFit:
    """An algebraic circle/line in data units about ``origin``: ``A z + B x + C y + D = 0`` with
    ``x, y`` measured from ``origin`` and ``B^2 + C^2 - 4AD = 1``."""

    A: float
    B: float
    C: float
    D: float
    origin: tuple
    rms: float

    @property
    def curvature(self) -> float:
        """Unsigned curvature, 1/(data unit)."""
        return abs(2.0 * self.A)

    @property
    def centre(self):
        """Circle centre, or None for a line (|A| tiny)."""
        if abs(self.A) < 1e-15:
            return None
        return (self.origin[0] - self.B / (2 * self.A), self.origin[1] - self.C / (2 * self.A))

    def gradient(self, x, y):
        """Gradient of ``A z + B x + C y + D`` (normal direction of the curve) at points x, y."""
        X = np.asarray(x, float) - self.origin[0]
        Y = np.asarray(y, float) - self.origin[1]
        return 2 * self.A * X + self.B, 2 * self.A * Y + self.C

    def distance(self, x, y):
        """Signed geometric distances of points to the circle."""
        X = np.asarray(x, float) - self.origin[0]
        Y = np.asarray(y, float) - self.origin[1]
        return _dist(self.A, self.B, self.C, self.D, X, Y)

    def project(self, x, y):
        """Closest points on the circle/line to (x, y)."""
        d = self.distance(x, y)
        gx, gy = self.gradient(x, y)
        g = np.hypot(gx, gy)
        return np.asarray(x, float) - d * gx / g, np.asarray(y, float) - d * gy / g


def _dist(A, B, C, D, X, Y):
    P = A * (X * X + Y * Y) + B * X + C * Y + D
    return 2 * P / (1 + np.sqrt(np.clip(1 + 4 * A * P, 0.0, None)))


def _check(x, y, n_min=3):
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    if x.shape != y.shape or x.size < n_min:
        raise ParameterError("points", f"{x.size} points", f">= {n_min} points with matching x and y")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ParameterError("points", "non-finite", "finite coordinates")
    return x, y


def _normalise(a, origin, x, y) -> CircleFit:
    A, B, C, D = (float(v) for v in a)
    q = B * B + C * C - 4 * A * D
    if not q > 0:
        raise ModelError("circle fit degenerate (B^2 + C^2 - 4AD <= 0)")
    s = np.sqrt(q)
    A, B, C, D = A / s, B / s, C / s, D / s
    X, Y = x - origin[0], y - origin[1]
    rms = float(np.sqrt(np.mean(_dist(A, B, C, D, X, Y) ** 2)))
    return CircleFit(A, B, C, D, (float(origin[0]), float(origin[1])), rms)


def kasa_fit(x, y) -> CircleFit:
    """Kasa's algebraic fit: least squares of ``z + B x + C y + D`` (biased on short arcs)."""
    x, y = _check(x, y)
    o = (x.mean(), y.mean())
    X, Y = x - o[0], y - o[1]
    M = np.column_stack([X, Y, np.ones_like(X)])
    sol, *_ = np.linalg.lstsq(M, -(X * X + Y * Y), rcond=None)
    return _normalise([1.0, *sol], o, x, y)


@njit(cache=True)
def _hyper_moments(X, Y):
    """Hyper fit from the centred moments (Chernov's CircleFitByHyper: Newton on the characteristic
    polynomial from x = 0), returned as (A, B, C, D), which stays finite for a line (A -> 0)."""
    n = X.shape[0]
    Mxx = Myy = Mxy = Mxz = Myz = Mzz = 0.0
    for i in range(n):
        z = X[i] * X[i] + Y[i] * Y[i]
        Mxx += X[i] * X[i]
        Myy += Y[i] * Y[i]
        Mxy += X[i] * Y[i]
        Mxz += X[i] * z
        Myz += Y[i] * z
        Mzz += z * z
    Mxx /= n
    Myy /= n
    Mxy /= n
    Mxz /= n
    Myz /= n
    Mzz /= n
    Mz = Mxx + Myy
    cov = Mxx * Myy - Mxy * Mxy
    var_z = Mzz - Mz * Mz
    A2 = 4 * cov - 3 * Mz * Mz - Mzz
    A1 = var_z * Mz + 4 * cov * Mz - Mxz * Mxz - Myz * Myz
    A0 = Mxz * (Mxz * Myy - Myz * Mxy) + Myz * (Myz * Mxx - Mxz * Mxy) - var_z * cov
    x = 0.0
    y = A0
    for _ in range(99):
        dy = A1 + x * (2 * A2 + 16 * x * x)
        if dy == 0:
            break
        xn = x - y / dy
        if xn == x or not np.isfinite(xn):
            break
        yn = A0 + xn * (A1 + xn * (A2 + 4 * xn * xn))
        if abs(yn) >= abs(y):
            break
        x = xn
        y = yn
    det = x * x - x * Mz + cov
    B = -(Mxz * (Myy - x) - Myz * Mxy)
    C = -(Myz * (Mxx - x) - Mxz * Mxy)
    return det, B, C, -det * (Mz + 2 * x)


@njit(cache=True)
def _hyper_nb(x, y):
    """Hyper fit of points x, y about their mean, normalised: (A, B, C, D, ox, oy, rms); A is NaN when
    degenerate (B^2 + C^2 - 4AD <= 0)."""
    n = x.shape[0]
    ox = 0.0
    oy = 0.0
    for i in range(n):
        ox += x[i]
        oy += y[i]
    ox /= n
    oy /= n
    X = np.empty(n)
    Y = np.empty(n)
    ss = 0.0
    for i in range(n):
        X[i] = x[i] - ox
        Y[i] = y[i] - oy
        ss += X[i] * X[i] + Y[i] * Y[i]
    # scale to O(1) so that the polynomial's Newton iteration is well conditioned
    sc = np.sqrt(ss / n)
    if sc == 0.0:
        sc = 1.0
    A, B, C, D = _hyper_moments(X / sc, Y / sc)
    # undo the scaling: A z/sc^2 + B x/sc + C y/sc + D = 0
    return _normalise_nb(A / sc**2, B / sc, C / sc, D, ox, oy, X, Y)


@njit(cache=True)
def _normalise_nb(A, B, C, D, ox, oy, X, Y):
    q = B * B + C * C - 4 * A * D
    if not q > 0:
        return np.nan, np.nan, np.nan, np.nan, ox, oy, np.nan
    s = np.sqrt(q)
    A, B, C, D = A / s, B / s, C / s, D / s
    sse = 0.0
    for i in range(X.shape[0]):
        P = A * (X[i] * X[i] + Y[i] * Y[i]) + B * X[i] + C * Y[i] + D
        d = 2 * P / (1 + np.sqrt(max(1 + 4 * A * P, 0.0)))
        sse += d * d
    return A, B, C, D, ox, oy, np.sqrt(sse / X.shape[0])


def _circle(res) -> CircleFit:
    A, B, C, D, ox, oy, rms = res
    if not A == A:
        raise ModelError("circle fit degenerate (B^2 + C^2 - 4AD <= 0)")
    return CircleFit(float(A), float(B), float(C), float(D), (float(ox), float(oy)), float(rms))


def hyper_fit(x, y) -> CircleFit:
    """Al-Sharadqa & Chernov (2009) hyperaccurate algebraic fit (moment form, Chernov's CircleFitByHyper)."""
    x, y = _check(x, y)
    return _circle(_hyper_nb(x, y))


@njit(cache=True)
def _gdist(A, D, th, X, Y, out):
    q = np.sqrt(max(1 + 4 * A * D, 0.0))
    B = q * np.cos(th)
    C = q * np.sin(th)
    sse = 0.0
    for i in range(X.shape[0]):
        P = A * (X[i] * X[i] + Y[i] * Y[i]) + B * X[i] + C * Y[i] + D
        d = 2 * P / (1 + np.sqrt(max(1 + 4 * A * P, 0.0)))
        out[i] = d
        sse += d * d
    return sse


@njit(cache=True)
def _gauss_newton(X, Y, A, D, th, iterations):
    n = X.shape[0]
    r = np.empty(n)
    rn = np.empty(n)
    J = np.empty((n, 3))
    p = np.array([A, D, th])
    cost = _gdist(p[0], p[1], p[2], X, Y, r)
    for _ in range(iterations):
        for k in range(3):
            h = 1e-7 * max(1.0, abs(p[k]))
            q = p.copy()
            q[k] += h
            _gdist(q[0], q[1], q[2], X, Y, rn)
            for i in range(n):
                J[i, k] = (rn[i] - r[i]) / h
        step = np.linalg.lstsq(J, -r)[0]
        pn = p + step
        cn = _gdist(pn[0], pn[1], pn[2], X, Y, rn)
        if cn > cost:
            break
        gain = cost - cn
        p = pn
        r[:] = rn
        cost = cn
        # from the hyper fit, Gauss-Newton converges in 2-3 steps; stop at a 1e-10 relative gain
        if gain < 1e-10 * max(cost, 1e-30):
            break
    return p


@njit(cache=True)
def _geometric_nb(x, y, iterations):
    """Geometric fit started from the hyper fit, about the points' mean: (A, B, C, D, ox, oy, rms)."""
    A0, B0, C0, D0, ox, oy, _ = _hyper_nb(x, y)
    if not A0 == A0:
        return A0, B0, C0, D0, ox, oy, np.nan
    X = x - ox
    Y = y - oy
    p = _gauss_newton(X, Y, A0, D0, np.arctan2(C0, B0), iterations)
    A, D, th = p[0], p[1], p[2]
    q = np.sqrt(max(1 + 4 * A * D, 0.0))
    return _normalise_nb(A, q * np.cos(th), q * np.sin(th), D, ox, oy, X, Y)


def geometric_fit(x, y, init: CircleFit | None = None, iterations: int = 8) -> CircleFit:
    """Geometric (orthogonal-distance) circle fit parameterised by curvature (Chernov & Lesort 2005)."""
    x, y = _check(x, y)
    if init is None:
        return _circle(_geometric_nb(x, y, int(iterations)))
    o = init.origin
    X, Y = x - o[0], y - o[1]
    A, D, th = _gauss_newton(X, Y, init.A, init.D, float(np.arctan2(init.C, init.B)), int(iterations))
    q = np.sqrt(max(1 + 4 * A * D, 0.0))
    return _normalise([A, q * np.cos(th), q * np.sin(th), D], o, x, y)
