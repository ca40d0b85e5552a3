"""Sub-pixel centreline of a tube in an image by marching from the clamp along it.

The tube is found in a *score* image that is linear in the fraction of a pixel the tube covers and zero on
any grey (see :mod:`vision.segment`). The score is never computed for the whole frame: the march samples it
(bilinearly, straight from the BGR frame) only along the tube, a few thousand samples per frame.

Pass 1 (:func:`march`) steers: at each station (``step_px`` apart) it samples the section across the tube,
takes the midpoint of the two half-level crossings as the centre, steps along the direction of the last
centres (plus the turn they show) and stops where the section's middle falls below half of the tube's
score (the free end), or where a section has no clean edges and there is no tube a width further on.

Pass 2 (:func:`refine`) measures: at every other station it re-measures the section across the normal of
the smoothed pass-1 centreline, each edge by a least-squares fit of a blurred, shaded step to the raw
pixels within 3 px along the edge and 4 px across it (:func:`_fit_edge`; raw pixels, since bilinear
interpolation of a sharp edge moves it with the sub-pixel phase). The fit runs on luma first (JPEG and
webcams keep luma at full resolution and chroma at half) and falls back to the score where a square edge
of the board behind spoils the luma fit. The midpoint of the two edges of a perpendicular section of a
band of constant width lies on its centre line; unlike a skeleton, the result has no spurs and its end is
not pulled into the end face.

Known bias: a strongly directional light makes the tube's two edges unequally bright; the linear-ramp
edge model leaves the centre about 0.1 px toward the dark side (0.07 mm at the rig's scale).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MODE_COLOUR = 0
MODE_BACKGROUND = 1
MODE_LUMA = 2
#: ITU-R BT.601 luma weights in OpenCV's B, G, R order
LUMA = np.array([0.114, 0.587, 0.299])


@njit(cache=True)
def _sample(img, bg, mode, w, x, y):
    H = img.shape[0]
    W = img.shape[1]
    if x < 0.0 or y < 0.0 or x >= W - 1 or y >= H - 1:
        return np.nan
    ix = int(x)
    iy = int(y)
    fx = x - ix
    fy = y - iy
    v = 0.0
    for dy in range(2):
        for dx in range(2):
            wt = (fx if dx else 1.0 - fx) * (fy if dy else 1.0 - fy)
            yy = iy + dy
            xx = ix + dx
            if mode == 0:
                s = w[0] * img[yy, xx, 0] + w[1] * img[yy, xx, 1] + w[2] * img[yy, xx, 2]
            else:
                s = (
                    abs(float(img[yy, xx, 0]) - bg[yy, xx, 0])
                    + abs(float(img[yy, xx, 1]) - bg[yy, xx, 1])
                    + abs(float(img[yy, xx, 2]) - bg[yy, xx, 2])
                )
            v += wt * s
    return v


@njit(cache=True)
def sample_points(img, bg, mode, w, pts):
    """Score at points (N, 2) px (NaN outside the image)."""
    out = np.empty(pts.shape[0])
    for i in range(pts.shape[0]):
        out[i] = _sample(img, bg, mode, w, pts[i, 0], pts[i, 1])
    return out


@njit(cache=True)
def _crossing(img, bg, mode, w, cx, cy, nx, ny, o_in, sgn, lim, level):
    """Offset along +-n (sgn) where the profile first drops below ``level`` going out from ``o_in``."""
    o = o_in
    prev = _sample(img, bg, mode, w, cx + o * nx, cy + o * ny)
    if not prev >= level:
        return np.nan
    while abs(o) < lim:
        o2 = o + sgn * 0.25
        v = _sample(img, bg, mode, w, cx + o2 * nx, cy + o2 * ny)
        if not v == v:
            return np.nan
        if v < level:
            return o + sgn * 0.25 * (prev - level) / (prev - v)
        prev = v
        o = o2
    return np.nan


@njit(cache=True)
def _phi(z):
    return 0.5 * (1.0 + math.erf(z * 0.7071067811865476))


@njit(cache=True)
def _solve5(M, r, n):
    """Solve the n x n system M x = r in place by Gaussian elimination with partial pivoting."""
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if M[p, k] == 0.0:
            return False
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            r[k], r[p] = r[p], r[k]
        for i in range(k + 1, n):
            f = M[i, k] / M[k, k]
            for j in range(k, n):
                M[i, j] -= f * M[k, j]
            r[i] -= f * r[k]
    for k in range(n - 1, -1, -1):
        acc = r[k]
        for j in range(k + 1, n):
            acc -= M[k, j] * r[j]
        r[k] = acc / M[k, k]
    return True


@njit(cache=True)
def _fit_edge(xi, v, min_contrast, rms_out):
    """Gauss-Newton fit of the blurred, shaded step; returns the edge offset x0 (NaN on failure).

    Model, with u = (x0 - xi) / sigma the depth inside the tube in blur units:
    ``m = A_out (1 - Phi(u)) + A_in Phi(u) + b sigma (u Phi(u) + phi(u))``: a step from the outside level
    to the tube's level at the edge with a linear shading ramp ``b * depth`` behind it, blurred by a
    Gaussian of sigma px. Analytic Jacobian (dm/du = (A_in - A_out) phi(u) + b sigma Phi(u)). A
    square-root ramp, the exact form of a cylinder's shading near its occluding contour, is not separable
    from the step at one sample per pixel: tried, it scattered three times more.
    """
    n = xi.shape[0]
    so = 0.0
    no = 0
    si = 0.0
    ni = 0
    for i in range(n):
        if xi[i] > 1.5:
            so += v[i]
            no += 1
        elif xi[i] < -1.5:
            si += v[i]
            ni += 1
    if no == 0 or ni == 0:
        return np.nan
    p = np.array([so / no, si / ni, 0.0, 0.0, 1.0])  # A_out, A_in, b, x0, sigma
    M = np.empty((5, 5))
    r = np.empty(5)
    J = np.empty(5)
    for _ in range(3):
        M[:, :] = 0.0
        r[:] = 0.0
        Ao, Ai, b, x0, sg = p[0], p[1], p[2], p[3], p[4]
        for i in range(n):
            u = (x0 - xi[i]) / sg
            F = _phi(u)
            ph = 0.3989422804014327 * math.exp(-0.5 * u * u)
            ramp = u * F + ph
            m = Ao * (1.0 - F) + Ai * F + b * sg * ramp
            dmdu = (Ai - Ao) * ph + b * sg * F
            J[0] = 1.0 - F
            J[1] = F
            J[2] = sg * ramp
            J[3] = dmdu / sg
            J[4] = -dmdu * u / sg + b * ramp
            e = v[i] - m
            for a in range(5):
                r[a] += J[a] * e
                for c in range(a, 5):
                    M[a, c] += J[a] * J[c]
        for a in range(5):
            for c in range(a):
                M[a, c] = M[c, a]
            M[a, a] *= 1.0 + 1e-6
        if not _solve5(M, r, 5):
            return np.nan
        r[3] = max(min(r[3], 0.7), -0.7)
        r[4] = max(min(r[4], 0.4), -0.4)
        for a in range(5):
            p[a] += r[a]
        if p[4] < 0.3:
            p[4] = 0.3
        if abs(r[3]) < 5e-3 and abs(r[4]) < 1e-2:
            break
    if abs(p[3]) > 2.5 or p[4] > 3.0 or not abs(p[1] - p[0]) > min_contrast:
        return np.nan
    if rms_out is not None:
        sse = 0.0
        for i in range(n):
            u = (p[3] - xi[i]) / p[4]
            F = _phi(u)
            m = p[0] * (1.0 - F) + p[1] * F + p[2] * p[4] * (u * F + 0.3989422804014327 * math.exp(-0.5 * u * u))
            sse += (v[i] - m) ** 2
        rms_out[0] = math.sqrt(sse / n) / abs(p[1] - p[0])
    return p[3]


def fit_edge(xi, v):
    """Sub-pixel position (xi units, xi increasing outward from the tube) of a blurred, shaded step:
    least squares of the model in :func:`_fit_edge` by Gauss-Newton on all five parameters (outside and
    inside levels, shading slope, x0, sigma). NaN when the fit leaves the window (|x0| > 2.5, sigma > 3) or
    the step has no contrast; either side may be the brighter one."""
    return _fit_edge(np.asarray(xi, float), np.asarray(v, float), 1e-9, None)


@njit(cache=True)
def _pixel(img, bg, mode, w, x, y):
    if mode == 0 or mode == 2:
        return w[0] * img[y, x, 0] + w[1] * img[y, x, 1] + w[2] * img[y, x, 2]
    return (
        abs(float(img[y, x, 0]) - bg[y, x, 0])
        + abs(float(img[y, x, 1]) - bg[y, x, 1])
        + abs(float(img[y, x, 2]) - bg[y, x, 2])
    )


@njit(cache=True)
def _edge_pixels(img, bg, mode, w, ex, ey, gx, gy, half_len, win, xi, v):
    """Pixels whose centres lie within ``win`` px across and ``half_len`` px along an edge through
    (ex, ey) with outward normal (gx, gy); their signed distances go to ``xi``, their scores to ``v``.
    Raw pixels, not interpolated ones: bilinear interpolation of a sharp edge shifts it with the sub-pixel
    phase."""
    H = img.shape[0]
    W = img.shape[1]
    tx, ty = -gy, gx
    ext = win + half_len
    x0 = max(int(math.floor(ex - ext)), 0)
    x1 = min(int(math.ceil(ex + ext)), W - 1)
    y0 = max(int(math.floor(ey - ext)), 0)
    y1 = min(int(math.ceil(ey + ext)), H - 1)
    k = 0
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            dx = x - ex
            dy = y - ey
            a = dx * gx + dy * gy
            b = dx * tx + dy * ty
            if abs(a) <= win and abs(b) <= half_len and k < xi.shape[0]:
                xi[k] = a
                v[k] = _pixel(img, bg, mode, w, x, y)
                k += 1
    return k


@njit(cache=True)
def _edge(img, bg, mode, w, cx, cy, nx, ny, sgn, half_w, plateau, fit):
    lim = 2.0 * half_w + 6.0
    if not fit:
        # pass 1 only steers the march: the half-level crossing is enough
        return _crossing(img, bg, mode, w, cx, cy, nx, ny, 0.0, sgn, lim, 0.5 * plateau)
    # start low on the step: a shading ramp inside the tube would pull a half-level crossing inward
    e = _crossing(img, bg, mode, w, cx, cy, nx, ny, 0.0, sgn, lim, 0.3 * plateau)
    if not e == e:
        return np.nan
    xi = np.empty(256)
    v = np.empty(256)
    rms = np.zeros(1)
    for _ in range(2):
        d = np.nan
        if mode == 0:
            # luma first: JPEG and webcams keep it at full resolution, chroma at half; a square edge
            # behind the window spoils the constant-outside model, seen in the residual
            k = _edge_pixels(img, bg, 2, LUMA, cx + e * nx, cy + e * ny, sgn * nx, sgn * ny, 3.0, 4.0, xi, v)
            if k >= 12:
                d = _fit_edge(xi[:k], v[:k], 12.0, rms)
                if d == d and rms[0] > 0.08:
                    d = np.nan
        if not d == d:
            k = _edge_pixels(img, bg, mode, w, cx + e * nx, cy + e * ny, sgn * nx, sgn * ny, 3.0, 4.0, xi, v)
            if k < 12:
                return np.nan
            # the score fit's residual is not looked at: skip its extra pass over the pixels
            d = _fit_edge(xi[:k], v[:k], 0.1 * plateau, None)
        if not d == d:
            return np.nan
        e = e + sgn * d
        if abs(d) < 0.6:
            break
    return e


@njit(cache=True)
def _section(img, bg, mode, w, px, py, nx, ny, half_w, level, fit):
    """Centre offset, width and middle score of the section through (px, py) along n.

    Callers pass ``fit`` as ``np.bool_(...)``: a literal True or False would compile a version for each."""
    m = 0.0
    k = 0
    o = -0.4 * half_w
    while o <= 0.4 * half_w:
        v = _sample(img, bg, mode, w, px + o * nx, py + o * ny)
        if not v == v:
            return np.nan, np.nan, np.nan
        m += v
        k += 1
        o += 0.5
    m /= k
    if m < 0.5 * level:
        return np.nan, np.nan, m
    left = _edge(img, bg, mode, w, px, py, nx, ny, -1.0, half_w, m, fit)
    right = _edge(img, bg, mode, w, px, py, nx, ny, 1.0, half_w, m, fit)
    if not (left == left and right == right):
        return np.nan, np.nan, m
    return 0.5 * (left + right), right - left, m


@njit(cache=True)
def march(img, bg, mode, w, x0, y0, ux, uy, step_px, half_w, level, max_stations):
    """Pass 1: returns (centres (n, 2), widths (n,), middle scores (n,), stop code).

    Stop codes: 0 the score fell below half the tube's (the free end), 1 width out of range, 2 left the
    image, 3 ``max_stations`` reached, 4 nothing at the start point.
    """
    C = np.empty((max_stations, 2))
    Wd = np.empty(max_stations)
    Mv = np.empty(max_stations)
    n = 0
    px, py = x0, y0
    code = 3
    fails = 0
    for _ in range(max_stations):
        nx, ny = -uy, ux
        off, wd, m = _section(img, bg, mode, w, px, py, nx, ny, half_w, level, np.bool_(False))
        if not m == m:
            code = 2
            break
        if m < 0.5 * level:
            code = 0
            break
        if not off == off or wd < 0.6 * 2 * half_w or wd > 1.5 * 2 * half_w:
            # a section that cuts the end face has no clean pair of edges: it is the free end if there is
            # no tube a width further on
            _, _, m2 = _section(
                img, bg, mode, w, px + 2 * half_w * ux, py + 2 * half_w * uy, nx, ny, half_w, level, np.bool_(False)
            )
            if m2 == m2 and m2 < 0.5 * level:
                code = 0
                break
            # an unusable section mid-tube (a fit that failed on noise): step over it, a few at most
            fails += 1
            if fails > 3:
                code = 1
                break
            px, py = px + step_px * ux, py + step_px * uy
            continue
        fails = 0
        cx, cy = px + off * nx, py + off * ny
        C[n, 0] = cx
        C[n, 1] = cy
        Wd[n] = wd
        Mv[n] = m
        n += 1
        if n >= 4:
            dx, dy = C[n - 1, 0] - C[n - 4, 0], C[n - 1, 1] - C[n - 4, 1]
            d = np.sqrt(dx * dx + dy * dy)
            if d > 0:
                # chord over three steps lags the tangent by 1.5 steps; add the turn seen over them
                ax, ay = C[n - 1, 0] - C[n - 2, 0], C[n - 1, 1] - C[n - 2, 1]
                bx, by = C[n - 3, 0] - C[n - 4, 0], C[n - 3, 1] - C[n - 4, 1]
                turn = np.arctan2(bx * ay - by * ax, bx * ax + by * ay) / 2.0
                cu, su = dx / d, dy / d
                ux = cu * np.cos(0.75 * turn) - su * np.sin(0.75 * turn)
                uy = su * np.cos(0.75 * turn) + cu * np.sin(0.75 * turn)
        px, py = cx + step_px * ux, cy + step_px * uy
    if n == 0 and code != 2:
        code = 4
    return C[:n].copy(), Wd[:n].copy(), Mv[:n].copy(), code


@njit(cache=True)
def refine(img, bg, mode, w, C, half_w, level, every):
    """Pass 2: re-measure every ``every``-th centre (and the last) across the normal of the smoothed
    centreline, each edge by the model fit of :func:`_fit_edge` on the raw pixels within 3 px along it.
    Returns the refined centres and their widths (NaN where a fit failed)."""
    n = C.shape[0]
    idx = np.arange(0, n, every)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    out = np.empty((idx.shape[0], 2))
    wd = np.full(idx.shape[0], np.nan)
    for j in range(idx.shape[0]):
        i = idx[j]
        a = max(i - 2, 0)
        b = min(i + 2, n - 1)
        tx, ty = C[b, 0] - C[a, 0], C[b, 1] - C[a, 1]
        d = np.sqrt(tx * tx + ty * ty)
        out[j, 0] = C[i, 0]
        out[j, 1] = C[i, 1]
        if d == 0:
            continue
        nx, ny = -ty / d, tx / d
        off, wdi, m = _section(img, bg, mode, w, C[i, 0], C[i, 1], nx, ny, half_w, level, np.bool_(True))
        if off == off:
            out[j, 0] = C[i, 0] + off * nx
            out[j, 1] = C[i, 1] + off * ny
            wd[j] = wdi
    return out, wd


@njit(cache=True)
def end_crossing(img, bg, mode, w, pts, ds):
    """Fractional index along dense parallel polylines ``pts`` (L, N, 2) (spacing ``ds`` px, first samples
    inside the tube) where their mean score falls below half of its local contrast; NaN if not found.

    The level is refined twice to midway between the mean profile 2 px inside and 2.5 px outside the
    crossing, which follows the shading of the end; averaging L lines across the tube's middle steadies it.
    """
    L = pts.shape[0]
    n = pts.shape[1]
    v = np.zeros(n)
    for j in range(L):
        for i in range(n):
            v[i] += _sample(img, bg, mode, w, pts[j, i, 0], pts[j, i, 1]) / L
    k0 = int(6.0 / ds)
    if k0 >= n:
        return np.nan
    m = 0.0
    for i in range(k0):
        m += v[i]
    m /= k0
    e = np.nan
    for i in range(1, n):
        if not v[i] == v[i]:
            return np.nan
        if v[i] < 0.5 * m:
            e = i - 1 + (v[i - 1] - 0.5 * m) / (v[i - 1] - v[i])
            break
    if not e == e:
        return np.nan
    for _ in range(2):
        ii = int(round(e - 2.0 / ds))
        io = int(round(e + 2.5 / ds))
        if ii < 0 or io >= n:
            return e
        lev = 0.5 * (v[ii] + v[io])
        e2 = np.nan
        for i in range(ii + 1, io + 1):
            if v[i] < lev:
                e2 = i - 1 + (v[i - 1] - lev) / (v[i - 1] - v[i])
                break
        if not e2 == e2:
            return e
        e = e2
    return e
