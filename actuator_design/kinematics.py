"""Constant-curvature kinematics of the bending tube and its inverse.

Base frame: origin at the clamped base, x along the straight tube, y toward the bending (layer) side.
An arc of length L, tangent to x at the base, bent through angle theta (rad; curvature theta / L) ends at
(Webster & Jones 2010, "Design and kinematic modeling of constant curvature continuum robots", IJRR 29(13),
eq. for a planar arc)::

    x = L sin(theta) / theta ,    y = L (1 - cos(theta)) / theta        (theta -> 0: x = L, y = 0)

This arc is the strain-limiting layer (inextensible, so its length stays L), with the origin at the layer's
base point; :func:`axis_tip_from_angle` gives the tube axis's tip, r_o beside it.

Inverse: the tip chord makes the angle theta / 2 with the base tangent (inscribed-angle theorem), so
``theta = 2 atan2(y, x)``, and the arc through the tip has length ``s = c theta / (2 sin(theta/2))`` with
chord c. A point is reachable by an arc of length L when ``|s - L| <= rel_tol L``; otherwise
:class:`UnreachableTip` names the offending indices.
"""

from __future__ import annotations

import numpy as np

from hea_core.errors import InputError, ParameterError


class UnreachableTip(InputError):
    """Tip positions no constant-curvature arc of the given length can reach.

    Attributes
    ----------
    indices : list[int]
        0-based positions of the unreachable points in the input arrays.
    """

    def __init__(self, indices, length, rel_tol):
        self.indices = [int(i) for i in indices]
        shown = ", ".join(str(i) for i in self.indices[:10]) + (", ..." if len(self.indices) > 10 else "")
        super().__init__(
            f"{len(self.indices)} tip position(s) at index {shown} are not on any arc of length "
            f"{length:g} m from the base (tolerance {rel_tol:g} of the length)",
            column="tip",
        )


def _sinc_terms(theta):
    """sin(t)/t and (1-cos t)/t, with series near 0 (no division by zero, no NaN)."""
    t = np.asarray(theta, dtype=float)
    small = np.abs(t) < 1e-4
    ts = np.where(small, 1.0, t)
    a = np.where(small, 1.0 - t * t / 6.0, np.sin(ts) / ts)
    b = np.where(small, t / 2.0 - t**3 / 24.0, (1.0 - np.cos(ts)) / ts)
    return a, b


def _check_length(length):
    L = float(length)
    if not np.isfinite(L) or L <= 0:
        raise ParameterError("length", length, "a finite length > 0 m")
    return L


def tip_from_angle(theta, length):
    """Tip position (x, y) in the base frame (m) of an arc of ``length`` (m) bent by ``theta`` (rad).

    Vectorised over ``theta``; scalars give floats.

    Examples
    --------
    A quarter turn (theta = pi/2) of an arc of length L = pi/20 m: radius R = L/theta = 0.1 m, so the tip is
    at (R sin theta, R (1 - cos theta)) = (0.1, 0.1) m; a straight tube's tip is at (L, 0):

    >>> import math
    >>> [round(v, 12) for v in tip_from_angle(math.pi / 2, math.pi / 20)]
    [0.1, 0.1]
    >>> tip_from_angle(0.0, 0.17)
    (0.17, 0.0)
    """
    L = _check_length(length)
    t = np.asarray(theta, dtype=float)
    if np.any(~np.isfinite(t)):
        raise InputError("bending angle must be finite", column="theta")
    a, b = _sinc_terms(t)
    x, y = L * a, L * b
    if t.ndim == 0:
        return float(x), float(y)
    return x, y


def angle_from_tip(x, y, length, rel_tol: float = 0.05):
    """Bending angle (rad) of the constant-curvature arc through the tip (x, y) (m).

    Parameters
    ----------
    x, y : array-like
        Tip position in the base frame (m).
    length : float
        Arc length L of the actuator (m).
    rel_tol : float
        Accepted relative mismatch between the arc length through the point and L.

    Raises
    ------
    UnreachableTip
        With ``.indices`` of the points whose arc length differs from L by more than ``rel_tol * L``
        (or that sit at the base).

    Examples
    --------
    The inverse of :func:`tip_from_angle`: the arc of length pi/20 m through (0.1, 0.1) m turns a quarter:

    >>> import math
    >>> round(angle_from_tip(0.1, 0.1, math.pi / 20) / math.pi, 9)
    0.5
    """
    L = _check_length(length)
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    xa, ya = np.broadcast_arrays(xa, ya)
    if np.any(~np.isfinite(xa)) or np.any(~np.isfinite(ya)):
        raise InputError("tip position must be finite", column="tip")
    theta = 2.0 * np.arctan2(ya, xa)
    c = np.hypot(xa, ya)
    half = theta / 2.0
    small = np.abs(half) < 1e-6
    s = np.where(small, c, c * half / np.where(small, 1.0, np.sin(np.where(small, 1.0, half))))
    bad = (c <= 0) | (np.abs(s - L) > rel_tol * L)
    if np.any(bad):
        raise UnreachableTip(np.flatnonzero(bad.ravel()), L, rel_tol)
    if theta.ndim == 0:
        return float(theta)
    return theta


def axis_tip_from_angle(theta, length, r_out):
    """Tip of the tube's *axis* (m) in the frame with its origin at the axis's base (x along the straight
    tube, y toward the bending side).

    The arc of :func:`tip_from_angle` is the inextensible layer, r_out beside the axis on the bending side;
    the axis's tip sits r_out from the layer's tip along the tip normal (sin theta, -cos theta)::

        x = L sin(theta)/theta + r_out sin(theta),   y = L (1 - cos(theta))/theta + r_out (1 - cos(theta))

    (the axis is the arc of radius L/theta + r_out, longer than L by the factor 1 + theta r_out / L).

    Examples
    --------
    A quarter turn of the layer (R = 0.1 m) puts the axis, 8 mm outside it, on the radius 0.108 m:

    >>> import math
    >>> [round(v, 12) for v in axis_tip_from_angle(math.pi / 2, math.pi / 20, 0.008)]
    [0.108, 0.108]
    """
    t = np.asarray(theta, dtype=float)
    x, y = tip_from_angle(t, length)
    x = x + r_out * np.sin(t)
    y = y + r_out * (1.0 - np.cos(t))
    if t.ndim == 0:
        return float(x), float(y)
    return x, y


#: angle (rad) at which the tip height y(theta) = L (1 - cos theta)/theta is largest, solved numerically:
#: d/dt[(1 - cos t)/t] = 0  <=>  t sin t = 1 - cos t  <=>  tan(t/2) = t
THETA_Y_MAX = 2.3311223704144226


def angle_from_tip_y(y, length):
    """Bending angle (rad) from the tip's transverse transition y (m) alone, for 0 <= theta <= 133.6 deg.

    ``y(theta)`` rises monotonically to ``0.7246 L`` at :data:`THETA_Y_MAX`; the inverse there is unique
    (solved by vectorised bisection to 1e-12 rad). Larger |y| raises :class:`UnreachableTip`.

    Examples
    --------
    A quarter turn of an arc of pi/20 m lifts its tip by R = 0.1 m:

    >>> import math
    >>> round(angle_from_tip_y(0.1, math.pi / 20) / math.pi, 9)
    0.5
    """
    L = _check_length(length)
    ya = np.asarray(y, dtype=float)
    if np.any(~np.isfinite(ya)):
        raise InputError("tip transition must be finite", column="tip_y")
    ymax = L * (1.0 - np.cos(THETA_Y_MAX)) / THETA_Y_MAX
    bad = np.abs(ya) > ymax
    if np.any(bad):
        raise UnreachableTip(np.flatnonzero(bad.ravel()), L, 0.0)
    target = np.abs(ya) / L
    lo = np.zeros_like(target)
    hi = np.full_like(target, THETA_Y_MAX)
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        _, b = _sinc_terms(mid)
        up = b < target
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    theta = np.sign(ya) * 0.5 * (lo + hi)
    if theta.ndim == 0:
        return float(theta)
    return theta


def added_bore_volume(r_out, length, kappa, lam2=1.0, layer_strain=0.0):
    """Fluid volume added to the bore (m^3) when the tube bends to curvature ``kappa`` (1/m) about its
    layer with the outer wall held on a circle of radius ``lam2 r_out`` (m) and an incompressible wall::

        dV = pi r_o^2 L [lambda_2^2 (1 + eps_L + kappa lambda_2 r_o) - 1]

    (the outer section's centroid, lambda_2 r_o from the layer of length L (1 + eps_L), sweeps an arc of
    length L (1 + eps_L + kappa lambda_2 r_o); the wall keeps its volume). ``layer_strain`` eps_L is the
    yarn's stretch (0: inextensible). Vectorised; see :mod:`actuator_design.volume`.

    Examples
    --------
    Straight (kappa = 0), the bore only widens: ``pi r_o^2 L (lam2^2 - 1)``, 21 % of pi r_o^2 L at lam2 = 1.1:

    >>> import math
    >>> v = added_bore_volume(0.008, 0.17, 0.0, lam2=1.1)
    >>> round(float(v) / (math.pi * 0.008**2 * 0.17), 12)
    0.21
    """
    k = np.asarray(kappa, float)
    l2 = np.asarray(lam2, float)
    return np.pi * r_out * r_out * length * (l2 * l2 * (1.0 + layer_strain + k * l2 * r_out) - 1.0)


def pose_from_segments(lengths_m, angles_rad):
    """Tip pose ``(x, y, theta)`` (m, m, rad) of planar segments in series: piecewise constant curvature.

    Segment i is an arc of current length ``lengths_m[i]`` (m) turning through ``angles_rad[i]`` (rad; 0: a
    straight piece, as an extending segment is), tangent to the previous one's end; the base is the origin,
    tangent to x. Composition of the planar arcs of :func:`tip_from_angle` (Webster & Jones 2010, IJRR 29(13),
    piecewise constant curvature)::

        x_{i+1} = x_i + R(theta_i) (L_i sin(t_i)/t_i, L_i (1 - cos t_i)/t_i),   theta_{i+1} = theta_i + t_i

    with R the rotation by the heading so far. Arrays ``(n_seg, ...)``: every further axis is broadcast
    (pressures); a single segment gives :func:`tip_from_angle` and ``theta = t``.

    Examples
    --------
    Two straight pieces of 50 mm end 100 mm along x; one quarter-turn arc of pi/20 m ends at (0.1, 0.1) m
    heading pi/2 (as :func:`tip_from_angle`):

    >>> import math
    >>> pose_from_segments([0.05, 0.05], [0.0, 0.0])
    (0.1, 0.0, 0.0)
    >>> [round(v, 12) for v in pose_from_segments([math.pi / 20], [math.pi / 2])]
    [0.1, 0.1, 1.570796326795]
    """
    Ls = np.asarray(lengths_m, float)
    ts = np.asarray(angles_rad, float)
    Ls, ts = np.broadcast_arrays(Ls, ts)
    if Ls.ndim == 0 or Ls.shape[0] == 0:
        raise InputError("at least one segment is needed", column="segments")
    if np.any(~np.isfinite(Ls)) or np.any(Ls <= 0) or np.any(~np.isfinite(ts)):
        raise InputError("segment lengths must be finite and > 0 m, angles finite", column="segments")
    x = np.zeros(Ls.shape[1:])
    y = np.zeros(Ls.shape[1:])
    th = np.zeros(Ls.shape[1:])
    for L, t in zip(Ls, ts):
        a, b = _sinc_terms(t)
        dx, dy = L * a, L * b
        c, s = np.cos(th), np.sin(th)
        x = x + c * dx - s * dy
        y = y + s * dx + c * dy
        th = th + t
    if x.ndim == 0:
        return float(x), float(y), float(th)
    return x, y, th


#: bending angle at which the constant-curvature tube meets itself (rad)
SELF_CONTACT_ANGLE_RAD = 2.0 * np.pi


def self_contact_pressure(pressure_Pa, angle_rad) -> float | None:
    """The pressure at which the bent tube begins to touch itself, from a pressure-angle curve (Pa).

    On a constant-curvature arc the tube's section spans the radii ``L/theta`` (the layer, on the inside
    of the bend) to ``L/theta + 2 r_o`` about the centre of curvature, and its end faces lie on radial
    lines ``theta`` apart; the tip's face meets the base's when the arc closes, ``theta = 2 pi``
    (:data:`SELF_CONTACT_ANGLE_RAD`). Beyond it the planar model (and the FEM, which has no contact)
    passes the tube through itself: nothing it says there is physical. (A clamp or mount beside the base
    is met earlier; it is not part of the model.) The crossing is interpolated linearly between the
    curve's samples.

    Parameters
    ----------
    pressure_Pa, angle_rad : array_like
        The curve, pressures increasing (Pa; rad).

    Returns
    -------
    float or None
        The first pressure at which the angle reaches ``2 pi`` (Pa), or None when it never does.

    Examples
    --------
    A curve rising linearly to 4 pi rad (two turns) at 400 kPa closes its arc (2 pi) at 200 kPa:

    >>> import math
    >>> self_contact_pressure([0.0, 400e3], [0.0, 4 * math.pi])
    200000.0
    """
    p = np.asarray(pressure_Pa, dtype=float)
    a = np.asarray(angle_rad, dtype=float)
    if p.shape != a.shape or p.ndim != 1:
        raise ParameterError("angle_rad", a.shape, f"one angle per pressure ({p.shape})")
    ok = np.isfinite(a) & np.isfinite(p)
    p, a = p[ok], a[ok]
    above = np.flatnonzero(a >= SELF_CONTACT_ANGLE_RAD)
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(p[0])
    f = (SELF_CONTACT_ANGLE_RAD - a[i - 1]) / (a[i] - a[i - 1])
    return float(p[i - 1] + f * (p[i] - p[i - 1]))
