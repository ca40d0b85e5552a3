"""The actuator's plane seen through the camera: the compiled geometry of :func:`vision.measure.measure`.

One kernel family, all in this module (numba's ``cache=True`` is keyed on the defining file only, so no
cached kernel here calls a compiled function of another module; :mod:`vision.measure` glues these kernels
to those of :mod:`vision.centreline` and :mod:`vision.arcfit` from Python, a handful of calls a frame):

* the camera: :func:`project_point` / :func:`project_points` (OpenCV's ``projectPoints`` with five
  distortion coefficients, see :mod:`vision.camera`) and :func:`backproject` (``cv2.undistortPoints``'
  iteration, then the ray's intersection with the plane z = -D);
* the constant-curvature arc in that plane: :func:`arc_foot` (foot, tangent and signed curvature of the
  last centreline point on a fitted circle), :func:`arc_point`, :func:`arc_param`;
* the tube's end: :func:`end_lines` (five lines parallel to the extrapolated arc across the middle half of
  the tube, in pixels, for :func:`vision.centreline.end_crossing`), :func:`end_face_extent` and
  :func:`tip_from_end` (the flat end disc's image extent, stepped back from the silhouette's end);
* the free curve: :func:`free_curve` (degree-5 polynomials in chord length, :func:`polyfit`).

The kernels reproduce the OpenCV/numpy formulation they replace (tip to ~1e-12 mm, angle to ~1e-7 deg;
``tests/vision/test_measure_kernels.py``). Lengths in mm (board frame), pixels in px.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from vision import camera

#: the end search samples the extrapolated arc from END_START_MM before the last station's foot, every
#: END_STEP_MM, to 3 r + 15 mm beyond it
END_START_MM = -5.0
END_STEP_MM = 0.2


def camera_vector(calib) -> np.ndarray:
    """fx, fy, cx, cy, k1, k2, p1, p2, k3, R (row-major, board -> camera), t (mm): what the numba
    projections below take."""
    K = calib.camera_matrix
    return np.concatenate(
        [
            [K[0, 0], K[1, 1], K[0, 2], K[1, 2]],
            np.asarray(calib.dist_coeffs, float)[:5],
            camera.rotation(calib.rvec).ravel(),
            np.asarray(calib.tvec_mm, float).ravel(),
        ]
    )


@njit(cache=True)
def project_point(cam, X, Y, Z):
    """Pixel of a board point: OpenCV's projectPoints model (:mod:`vision.camera`), five coefficients."""
    xc = cam[9] * X + cam[10] * Y + cam[11] * Z + cam[18]
    yc = cam[12] * X + cam[13] * Y + cam[14] * Z + cam[19]
    zc = cam[15] * X + cam[16] * Y + cam[17] * Z + cam[20]
    iz = 1.0 / zc if zc != 0.0 else 1.0
    x = xc * iz
    y = yc * iz
    r2 = x * x + y * y
    r4 = r2 * r2
    r6 = r4 * r2
    a1 = 2 * x * y
    a2 = r2 + 2 * x * x
    a3 = r2 + 2 * y * y
    cdist = 1 + cam[4] * r2 + cam[5] * r4 + cam[8] * r6
    xd = x * cdist + cam[6] * a1 + cam[7] * a2
    yd = y * cdist + cam[6] * a3 + cam[7] * a1
    return xd * cam[0] + cam[2], yd * cam[1] + cam[3]


@njit(cache=True)
def project_points(cam, P):
    """Pixels (N, 2) of board points (N, 3)."""
    out = np.empty((P.shape[0], 2))
    for i in range(P.shape[0]):
        out[i, 0], out[i, 1] = project_point(cam, P[i, 0], P[i, 1], P[i, 2])
    return out


@njit(cache=True)
def backproject(cam, px, z):
    """Board (x, y) mm where the rays of pixels ``px`` (N, 2) meet the plane z: undistortion as OpenCV's
    undistortPoints does it with :data:`vision.camera._UNDISTORT_CRITERIA` (40 iterations or 1e-12 px),
    then :func:`vision.camera.backproject_to_plane`'s ray-plane intersection."""
    fx, fy, cx, cy = cam[0], cam[1], cam[2], cam[3]
    k1, k2, p1, p2, k3 = cam[4], cam[5], cam[6], cam[7], cam[8]
    ifx = 1.0 / fx
    ify = 1.0 / fy
    R = cam[9:18]
    t = cam[18:21]
    o0 = -(R[0] * t[0] + R[3] * t[1] + R[6] * t[2])
    o1 = -(R[1] * t[0] + R[4] * t[1] + R[7] * t[2])
    o2 = -(R[2] * t[0] + R[5] * t[1] + R[8] * t[2])
    out = np.empty((px.shape[0], 2))
    for i in range(px.shape[0]):
        u = px[i, 0]
        v = px[i, 1]
        x = (u - cx) * ifx
        y = (v - cy) * ify
        x0 = x
        y0 = y
        err = np.inf
        for _ in range(40):
            if err < 1e-12:
                break
            r2 = x * x + y * y
            icdist = 1.0 / (1 + ((k3 * r2 + k2) * r2 + k1) * r2)
            if icdist < 0:
                x = (u - cx) * ifx
                y = (v - cy) * ify
                break
            dX = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
            dY = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
            x = (x0 - dX) * icdist
            y = (y0 - dY) * icdist
            r2 = x * x + y * y
            r4 = r2 * r2
            cdist = 1 + k1 * r2 + k2 * r4 + k3 * r4 * r2
            xd = x * cdist + p1 * (2 * x * y) + p2 * (r2 + 2 * x * x)
            yd = y * cdist + p1 * (r2 + 2 * y * y) + p2 * (2 * x * y)
            err = math.sqrt((xd * fx + cx - u) ** 2 + (yd * fy + cy - v) ** 2)
        d0 = x * R[0] + y * R[3] + R[6]
        d1 = x * R[1] + y * R[4] + R[7]
        d2 = x * R[2] + y * R[5] + R[8]
        lam = (z - o2) / d2
        out[i, 0] = o0 + lam * d0
        out[i, 1] = o1 + lam * d1
    return out


@njit(cache=True)
def end_face_extent(cam, C3x, C3y, C3z, t3x, t3y, r, ux, uy, half_len):
    """Mean distance (px), over lines parallel to ``u`` within ``half_len`` px of the tip's image,
    from the tip's image to where they leave the end disc's image (the outline the end fit sees)."""
    nr = 64
    qx = np.empty(nr)
    qy = np.empty(nr)
    n1x, n1y = -t3y, t3x
    da = 2 * np.pi / nr
    for i in range(nr):
        ca = math.cos(i * da)
        sa = math.sin(i * da)
        qx[i], qy[i] = project_point(cam, C3x + r * (ca * n1x), C3y + r * (ca * n1y), C3z + r * sa)
    c0x, c0y = project_point(cam, C3x, C3y, C3z)
    vx, vy = -uy, ux
    tot = 0.0
    cnt = 0
    hstep = 2 * half_len / 6
    for j in range(7):
        off = j * hstep - half_len if j < 6 else half_len
        bx = c0x + off * vx
        by = c0y + off * vy
        best = -np.inf
        for i in range(nr):
            i2 = i + 1 if i + 1 < nr else 0
            ex = qx[i2] - qx[i]
            ey = qy[i2] - qy[i]
            det = -ux * ey + uy * ex
            if not abs(det) > 1e-12:
                continue
            rx = qx[i] - bx
            ry = qy[i] - by
            s = (-rx * ey + ry * ex) / det
            lam = (ux * ry - uy * rx) / det
            if lam >= 0 and lam <= 1 and s > best:
                best = s
        if np.isfinite(best):
            tot += best
            cnt += 1
    return tot / cnt if cnt else 0.0


@njit(cache=True)
def arc_point(p0x, p0y, tx, ty, kappa, s):
    """Point at arc length ``s`` (mm) along the arc from p0 with tangent t and curvature kappa."""
    if abs(kappa) < 1e-9:
        a, b = s, 0.5 * kappa * s * s
    else:
        # (1 - cos) written as 2 sin^2 to keep its digits when kappa s is small
        a = math.sin(kappa * s) / kappa
        b = 2.0 * math.sin(0.5 * kappa * s) ** 2 / kappa
    return p0x + a * tx + b * -ty, p0y + a * ty + b * tx


@njit(cache=True)
def arc_param(p0x, p0y, tx, ty, kappa, P):
    """Approximate arc length of points P along the arc (projection on the tangent, bent)."""
    out = np.empty(P.shape[0])
    for i in range(P.shape[0]):
        dx, dy = P[i, 0] - p0x, P[i, 1] - p0y
        x = dx * tx + dy * ty
        if abs(kappa) < 1e-9:
            out[i] = x
        else:
            y = dx * -ty + dy * tx
            out[i] = math.atan2(kappa * x, 1 - kappa * y) / kappa
    return out


@njit(cache=True)
def arc_foot(Q, A, B, C, D, ox, oy):
    """Foot of the last point of ``Q`` (N, 2) on the circle ``A z + B x + C y + D = 0`` about (ox, oy)
    (a fit through the points, :func:`vision.arcfit.hyper_fit`), the unit tangent there pointing along
    the tube (away from the earlier points) and the signed curvature (1/mm, positive toward the tangent's
    +90 deg side): ``(px, py, tx, ty, kappa)``."""
    m = Q.shape[0]
    lx, ly = Q[m - 1, 0], Q[m - 1, 1]
    X, Y = lx - ox, ly - oy
    P = A * (X * X + Y * Y) + B * X + C * Y + D
    d = 2 * P / (1 + math.sqrt(max(1 + 4 * A * P, 0.0)))
    gx, gy = 2 * A * X + B, 2 * A * Y + C
    g = math.hypot(gx, gy)
    px, py = lx - d * gx / g, ly - d * gy / g
    gx, gy = 2 * A * (px - ox) + B, 2 * A * (py - oy) + C
    g = math.hypot(gx, gy)
    tx, ty = -gy / g, gx / g
    j = max(m - 4, 0)
    so = 1.0 if tx * (lx - Q[j, 0]) + ty * (ly - Q[j, 1]) >= 0 else -1.0
    return px, py, so * tx, so * ty, 2 * A * so


@njit(cache=True)
def end_lines(cam, p0x, p0y, tx, ty, k, D, r, half_w):
    """Pixels of five lines parallel to the arc from p0 (tangent t, curvature k, plane z = -D) across the
    middle half of the tube (outer radius ``r`` mm, ``half_w`` px in the image), sampled every
    :data:`END_STEP_MM` from :data:`END_START_MM` to ``3 r + 15`` mm: ``pts`` (5, N, 2) and the median
    pixel spacing ``ds`` of the middle line (NaN when the lines collapse)."""
    step = END_STEP_MM
    start = END_START_MM
    ns = int(math.ceil((3 * r + 15.0 - start) / step))
    delta = (start + step) - start
    P = np.empty((ns, 2))
    for i in range(ns):
        P[i, 0], P[i, 1] = arc_point(p0x, p0y, tx, ty, k, start + i * delta)
    ppm = half_w / r
    nrm = np.empty((ns, 2))
    for i in range(ns - 1):
        dx, dy = P[i + 1, 0] - P[i, 0], P[i + 1, 1] - P[i, 1]
        dn = math.sqrt(dx * dx + dy * dy)
        nrm[i, 0], nrm[i, 1] = -dy / dn, dx / dn
    nrm[ns - 1] = nrm[ns - 2]
    pts = np.empty((5, ns, 2))
    for j in range(5):
        off = (-0.5 + 0.25 * j) * half_w / ppm
        for i in range(ns):
            pts[j, i, 0], pts[j, i, 1] = project_point(cam, P[i, 0] + off * nrm[i, 0], P[i, 1] + off * nrm[i, 1], -D)
    dl = np.empty(ns - 1)
    for i in range(ns - 1):
        dl[i] = math.sqrt((pts[2, i + 1, 0] - pts[2, i, 0]) ** 2 + (pts[2, i + 1, 1] - pts[2, i, 1]) ** 2)
    return pts, np.median(dl)


@njit(cache=True)
def tip_from_end(cam, p0x, p0y, tx, ty, k, s_e, D, r, half_w):
    """Step back from the silhouette's end by the end disc's own image extent (averaged over the lines
    across the middle half of the tube that found the end); returns the tip's arc length s (mm from p0)
    and its board point."""
    # the disc is evaluated at the silhouette's end, r|sin| ~ 1-2 mm from the tip: its image extent
    # changes by well under 0.01 px over that distance, so one evaluation suffices
    ax, ay = arc_point(p0x, p0y, tx, ty, k, s_e)
    bx, by = arc_point(p0x, p0y, tx, ty, k, s_e + 0.5)
    u0, v0 = project_point(cam, ax, ay, -D)
    u1, v1 = project_point(cam, bx, by, -D)
    du, dv = u1 - u0, v1 - v0
    nd = math.sqrt(du * du + dv * dv)
    c, sn = math.cos(k * s_e), math.sin(k * s_e)
    ext = end_face_extent(cam, ax, ay, -D, c * tx - sn * ty, sn * tx + c * ty, r, du / nd, dv / nd, 0.5 * half_w)
    s_tip = s_e - ext / (nd / 0.5)
    x, y = arc_point(p0x, p0y, tx, ty, k, s_tip)
    return s_tip, x, y


@njit(cache=True)
def polyfit(x, y, deg):
    """np.polyfit(x, y, deg): column-scaled Vandermonde least squares (highest power first)."""
    n = x.shape[0]
    order = deg + 1
    lhs = np.empty((n, order))
    for i in range(n):
        lhs[i, order - 1] = 1.0
        for j in range(order - 2, -1, -1):
            lhs[i, j] = lhs[i, j + 1] * x[i]
    scale = np.empty(order)
    for j in range(order):
        acc = 0.0
        for i in range(n):
            acc += lhs[i, j] * lhs[i, j]
        scale[j] = math.sqrt(acc)
        for i in range(n):
            lhs[i, j] /= scale[j]
    c = np.linalg.lstsq(lhs, y, rcond=n * 2.220446049250313e-16)[0]
    return c / scale


@njit(cache=True)
def polyval_der(c, x):
    """Value at x of the derivative of the polynomial with coefficients c (highest power first)."""
    deg = c.shape[0] - 1
    v = 0.0
    for i in range(deg):
        v = v * x + c[i] * (deg - i)
    return v


@njit(cache=True)
def free_curve(bx, by, Q, tipx, tipy, A):
    """Degree-5 polynomials x(c), y(c) in chord length through the clamp point, the centreline and the
    tip: (arc length mm, tangent turn from A rad (unwrapped), end tangent (x, y))."""
    nF = Q.shape[0] + 2
    Fx = np.empty(nF)
    Fy = np.empty(nF)
    Fx[0], Fy[0] = bx, by
    Fx[1 : nF - 1] = Q[:, 0]
    Fy[1 : nF - 1] = Q[:, 1]
    Fx[nF - 1], Fy[nF - 1] = tipx, tipy
    ch = np.empty(nF)
    ch[0] = 0.0
    for i in range(1, nF):
        ch[i] = ch[i - 1] + math.sqrt((Fx[i] - Fx[i - 1]) ** 2 + (Fy[i] - Fy[i - 1]) ** 2)
    deg = min(5, nF - 2)
    scale = ch[nF - 1]
    fx = polyfit(ch / scale, Fx, deg)
    fy = polyfit(ch / scale, Fy, deg)
    nt = 121
    ht = 1.0 / (nt - 1)
    arc = 0.0
    prev_sp = 0.0
    prev_t = 0.0
    prev_phi = 0.0
    phi0 = 0.0
    corr = 0.0
    phi_end = 0.0
    for i in range(nt):
        tt = i * ht if i < nt - 1 else 1.0
        dx = polyval_der(fx, tt)
        dy = polyval_der(fy, tt)
        sp = math.hypot(dx, dy) / scale
        phi = math.atan2(dy, dx)
        if i == 0:
            phi0 = phi
        else:
            arc += (sp + prev_sp) / 2 * (tt - prev_t)
            # np.unwrap with period 2 pi
            dd = phi - prev_phi
            ddmod = (dd + np.pi) % (2 * np.pi) - np.pi
            if ddmod == -np.pi and dd > 0:
                ddmod = np.pi
            if abs(dd) >= np.pi:
                corr += ddmod - dd
        prev_sp, prev_t, prev_phi = sp, tt, phi
        phi_end = phi + corr
    w0 = (phi0 - A + np.pi) % (2 * np.pi) - np.pi
    turn = (phi_end - phi0 + (w0 + A)) - A
    return arc * scale, turn, polyval_der(fx, 1.0), polyval_der(fy, 1.0)
