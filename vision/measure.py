"""Tip position, bending angle, curvature and arc length of the tube in one calibrated frame.

Steps (each in its own module):

1. score: colour projection or background difference, linear in coverage (:mod:`vision.segment`);
2. centreline: sub-pixel march from the clamp, two passes (:mod:`vision.centreline`);
3. tip: the centreline (in the actuator's plane) is extrapolated past its last station along a circle
   (through all stations when they lie on one circle within ``ARC_RMS_MM``, else through the last half);
   the silhouette's end along it is found at half the local contrast of the mean profile of five lines
   parallel to it across the middle half of the tube; then the tip is moved back by the end face's own
   extent: the flat cap is a disc of radius r perpendicular to the tip tangent, which projects to an
   ellipse around the tip's image, and the silhouette ends where the lines along the centreline leave
   that ellipse, ``s_e`` px beyond the tip's image (from projecting the disc's rim);
4. back-projection of centreline and tip to the actuator's plane z = -D (:func:`vision.camera.
   backproject_to_plane`); mapping onto the board plane z = 0 instead would scale everything by
   (Z + D)/Z about the optical axis, several mm at D = 20 mm;
5. fits in that plane: a geometric circle with the curvature as a parameter (:mod:`vision.arcfit`, exact
   for a straight tube) and a free curve (degree-5 polynomials x(c), y(c) in chord length through the clamp
   point, the centreline and the tip).

Outputs (board frame, mm): ``tip_x_mm, tip_y_mm`` the centre of the end face; ``angle_deg`` the turn from
the clamp's axis (``axis_deg``) to the fitted arc's tangent at the tip, positive toward the +90 deg side;
``curvature_1_per_m`` the fitted arc's signed curvature; ``arc_length_mm`` the free curve's length from the
clamp to the tip; ``free_angle_deg`` the free curve's tip tangent turn; ``fit_rms_mm`` the arc's RMS
distance to the centreline (large: not a constant-curvature shape). ``ok`` is False when a flag says the
tip or the shape cannot be trusted.

Speed: every step after the score model runs in numba kernels (the march and edge fits of
:mod:`vision.centreline`; here the projections with OpenCV's five-coefficient model, the undistortion as
``cv2.undistortPoints`` iterates it, the end search, the end-disc extent, the circle fits and the free
curve), so the Python around them costs ~0.2 ms of the ~2.5 ms a frame (perf/bench_vision.py); the
kernels reproduce the OpenCV/numpy formulation they replaced (tip to ~1e-12 mm, angle to ~1e-7 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from hea_core.errors import InputError, ParameterError
from vision import camera
from vision.arcfit import CircleFit, _circle, _geometric_nb, _hyper_nb
from vision.centreline import end_crossing, march, refine
from vision.segment import ColourModel, background_model, chroma_mask, colour_model, hsv_mask, parse_hsv_range

#: flags that make a measurement untrustworthy (others are informative)
SEVERE = {
    "tip_not_found",
    "left_image",
    "width_out_of_range",
    "too_long",
    "length_mismatch",
    "tip_near_border",
    "no_tube",
}

#: a centreline within this RMS distance of one circle is treated as one arc when extrapolating to the tip
ARC_RMS_MM = 0.25

STOP_FLAGS = {1: "width_out_of_range", 2: "left_image", 3: "too_long"}


class NoTubeError(InputError):
    """The tube is not visible (no pixels of its colour, or none where the clamp says it starts)."""


@dataclass
class Measurement:
    """One frame's result; ``to_dict()`` gives the per-frame JSON object."""

    tip_x_mm: float | None
    tip_y_mm: float | None
    angle_deg: float | None
    curvature_1_per_m: float | None
    arc_length_mm: float | None
    ok: bool
    flags: list
    free_angle_deg: float | None = None
    fit_rms_mm: float | None = None
    width_px: float | None = None
    tip_px: tuple | None = None
    centreline_px: np.ndarray | None = field(default=None, repr=False)
    centreline_mm: np.ndarray | None = field(default=None, repr=False)
    circle: CircleFit | None = field(default=None, repr=False)
    model: ColourModel | None = field(default=None, repr=False)
    roi: tuple | None = None

    def to_dict(self) -> dict:
        def f(v, nd=4):
            return None if v is None else round(float(v), nd)

        return {
            "tip_x_mm": f(self.tip_x_mm),
            "tip_y_mm": f(self.tip_y_mm),
            "angle_deg": f(self.angle_deg),
            "curvature_1_per_m": f(self.curvature_1_per_m),
            "arc_length_mm": f(self.arc_length_mm),
            "ok": bool(self.ok),
            "flags": list(self.flags),
            "free_angle_deg": f(self.free_angle_deg),
            "fit_rms_mm": f(self.fit_rms_mm),
            "width_px": f(self.width_px, 3),
        }


def failed(flag: str) -> Measurement:
    """A measurement that found nothing (a video frame that is marked and skipped)."""
    return Measurement(None, None, None, None, None, False, [flag])


def make_model(image, *, color=None, background=None, where="image") -> ColourModel:
    """The score model for ``image``: HSV range text/tuple, a background frame, or the chroma default."""
    if background is not None:
        return background_model(image, background, where=where)[0]
    if color is not None:
        lo, hi = (
            parse_hsv_range(color)
            if isinstance(color, str)
            else (np.asarray(color[0], np.uint8), np.asarray(color[1], np.uint8))
        )
        mask = hsv_mask(image, lo, hi)
    else:
        mask = chroma_mask(image)
    try:
        return colour_model(image, mask, where=where)
    except InputError as exc:
        raise NoTubeError(exc.message, file=where) from None


def _check_image(image, calib, where):
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise InputError("expected an 8-bit BGR image", file=where)
    if (image.shape[1], image.shape[0]) != tuple(calib.image_size):
        raise InputError(
            f"image is {image.shape[1]}x{image.shape[0]} but the calibration is for "
            f"{calib.image_size[0]}x{calib.image_size[1]}",
            file=where,
        )


def _camera_vector(calib) -> np.ndarray:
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
def _proj(cam, X, Y, Z):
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
def _project_many(cam, P):
    """Pixels (N, 2) of board points (N, 3)."""
    out = np.empty((P.shape[0], 2))
    for i in range(P.shape[0]):
        out[i, 0], out[i, 1] = _proj(cam, P[i, 0], P[i, 1], P[i, 2])
    return out


@njit(cache=True)
def _backproject(cam, px, z):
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
def _end_face_extent(cam, C3x, C3y, C3z, t3x, t3y, r, ux, uy, half_len):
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
        qx[i], qy[i] = _proj(cam, C3x + r * (ca * n1x), C3y + r * (ca * n1y), C3z + r * sa)
    c0x, c0y = _proj(cam, C3x, C3y, C3z)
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
def _local_arc(Q, n):
    """Circle through the last ``n`` centreline points: foot of the last point, unit tangent along the
    tube, signed curvature (1/mm, positive toward the tangent's +90 deg side)."""
    m = min(n, Q.shape[0])
    Qn = Q[Q.shape[0] - m :]
    A, B, C, D, ox, oy, _ = _hyper_nb(Qn[:, 0].copy(), Qn[:, 1].copy())
    lx, ly = Qn[m - 1, 0], Qn[m - 1, 1]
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
    so = 1.0 if tx * (lx - Qn[j, 0]) + ty * (ly - Qn[j, 1]) >= 0 else -1.0
    return px, py, so * tx, so * ty, 2 * A * so


@njit(cache=True)
def _arc_pt(p0x, p0y, tx, ty, kappa, s):
    """Point at arc length ``s`` (mm) along the arc from p0 with tangent t and curvature kappa."""
    if abs(kappa) < 1e-9:
        a, b = s, 0.5 * kappa * s * s
    else:
        # (1 - cos) written as 2 sin^2 to keep its digits when kappa s is small
        a = math.sin(kappa * s) / kappa
        b = 2.0 * math.sin(0.5 * kappa * s) ** 2 / kappa
    return p0x + a * tx + b * -ty, p0y + a * ty + b * tx


@njit(cache=True)
def _arc_param(p0x, p0y, tx, ty, kappa, P):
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
def _find_end(img, bg, mode, w, cam, Q, D, r, half_w, n_arc):
    """Arc length (mm, from the last point's foot on the local arc) where the silhouette ends along the
    arc through the last ``n_arc`` points, extrapolated; returns (p0x, p0y, tx, ty, kappa, s_end), s_end
    NaN when not found."""
    if Q.shape[0] < 6:
        return np.nan, np.nan, np.nan, np.nan, np.nan, np.nan
    p0x, p0y, tx, ty, k = _local_arc(Q, n_arc)
    if not math.isfinite(k):
        return np.nan, np.nan, np.nan, np.nan, np.nan, np.nan
    step = 0.2
    start = -5.0
    ns = int(math.ceil((3 * r + 15.0 - start) / step))
    delta = (start + step) - start
    P = np.empty((ns, 2))
    for i in range(ns):
        P[i, 0], P[i, 1] = _arc_pt(p0x, p0y, tx, ty, k, start + i * delta)
    # five lines parallel to the centreline across the middle half of the tube, averaged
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
            pts[j, i, 0], pts[j, i, 1] = _proj(cam, P[i, 0] + off * nrm[i, 0], P[i, 1] + off * nrm[i, 1], -D)
    dl = np.empty(ns - 1)
    for i in range(ns - 1):
        dl[i] = math.sqrt((pts[2, i + 1, 0] - pts[2, i, 0]) ** 2 + (pts[2, i + 1, 1] - pts[2, i, 1]) ** 2)
    ds = np.median(dl)
    if not ds > 0:
        return np.nan, np.nan, np.nan, np.nan, np.nan, np.nan
    e = end_crossing(img, bg, mode, w, pts, ds)
    return p0x, p0y, tx, ty, k, start + e * step


@njit(cache=True)
def _tip_from_end(cam, p0x, p0y, tx, ty, k, s_e, D, r, half_w):
    """Step back from the silhouette's end by the end disc's own image extent (averaged over the lines
    across the middle half of the tube that found the end); returns the tip's arc length s (mm from p0)
    and its board point."""
    # the disc is evaluated at the silhouette's end, r|sin| ~ 1-2 mm from the tip: its image extent
    # changes by well under 0.01 px over that distance, so one evaluation suffices
    ax, ay = _arc_pt(p0x, p0y, tx, ty, k, s_e)
    bx, by = _arc_pt(p0x, p0y, tx, ty, k, s_e + 0.5)
    u0, v0 = _proj(cam, ax, ay, -D)
    u1, v1 = _proj(cam, bx, by, -D)
    du, dv = u1 - u0, v1 - v0
    nd = math.sqrt(du * du + dv * dv)
    c, sn = math.cos(k * s_e), math.sin(k * s_e)
    ext = _end_face_extent(cam, ax, ay, -D, c * tx - sn * ty, sn * tx + c * ty, r, du / nd, dv / nd, 0.5 * half_w)
    s_tip = s_e - ext / (nd / 0.5)
    x, y = _arc_pt(p0x, p0y, tx, ty, k, s_tip)
    return s_tip, x, y


@njit(cache=True)
def _polyfit(x, y, deg):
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
def _polyval_der(c, x):
    """Value at x of the derivative of the polynomial with coefficients c (highest power first)."""
    deg = c.shape[0] - 1
    v = 0.0
    for i in range(deg):
        v = v * x + c[i] * (deg - i)
    return v


@njit(cache=True)
def _free_curve(bx, by, Q, tipx, tipy, A):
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
    fx = _polyfit(ch / scale, Fx, deg)
    fy = _polyfit(ch / scale, Fy, deg)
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
        dx = _polyval_der(fx, tt)
        dy = _polyval_der(fy, tt)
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
    return arc * scale, turn, _polyval_der(fx, 1.0), _polyval_der(fy, 1.0)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def measure(
    image,
    calib,
    base_mm,
    axis_deg: float,
    plane_offset_mm: float,
    length_mm: float = 170.0,
    radius_mm: float = 8.0,
    *,
    color=None,
    background=None,
    model: ColourModel | None = None,
    step_px: float = 3.0,
    where: str = "image",
) -> Measurement:
    """Measure the tube in one frame.

    Parameters
    ----------
    image : ndarray (H, W, 3) uint8
        BGR frame of the calibrated camera.
    calib : vision.calibration.Calibration
        Intrinsics, distortion and the board pose.
    base_mm : (float, float)
        Clamp (start of the centreline) in board mm.
    axis_deg : float
        Direction of the straight tube in the board's x-y plane, deg from +x toward +y.
    plane_offset_mm : float
        D: the tube's axis lies in the plane z = -D (D mm in front of the board), mm > 0.
    length_mm, radius_mm : float
        Tube length (clamp to tip) and outer radius, mm.
    color : str or (lo, hi), optional
        HSV range ``"H1,S1,V1:H2,S2,V2"`` of the tube (default: any strongly coloured pixel).
    background : ndarray, optional
        A frame without the tube; the score is then the difference from it.
    model : ColourModel, optional
        A model from an earlier frame (video tracking); skips finding the tube's colour.
    step_px : float
        Station spacing of the centreline march, px.

    Returns
    -------
    Measurement

    Raises
    ------
    NoTubeError
        No tube of the colour in the frame, none at the clamp, or too little of it visible.
    InputError
        Wrong image type or size, or bad parameters.
    """
    _check_image(image, calib, where)
    if not plane_offset_mm > 0:
        raise ParameterError("plane_offset_mm", plane_offset_mm, "> 0 (the tube's axis in front of the board)")
    if not (length_mm > 0 and radius_mm > 0):
        raise ParameterError("length_mm/radius_mm", (length_mm, radius_mm), "> 0")
    if model is None:
        model = make_model(image, color=color, background=background, where=where)
    bg = model.background if model.background is not None else np.zeros((1, 1, 3), np.float32)
    D, r, L = float(plane_offset_mm), float(radius_mm), float(length_mm)
    A = math.radians(axis_deg)
    a3 = np.array([math.cos(A), math.sin(A), 0.0])
    n3 = np.array([-math.sin(A), math.cos(A), 0.0])
    base3 = np.array([base_mm[0], base_mm[1], -D], float)
    s0 = max(1.5 * r, 12.0)
    cam = _camera_vector(calib)
    p = _project_many(cam, np.vstack([base3 + s0 * a3, base3 + (s0 + 5) * a3, base3 + s0 * a3 + r * n3]))
    u = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    half_w = float(np.linalg.norm(p[2] - p[0]))
    px_per_mm = float(np.linalg.norm(p[1] - p[0]) / 5.0)
    max_st = int(1.6 * L * px_per_mm / step_px) + 10
    img = np.ascontiguousarray(image)
    mode, w, level = model.mode, np.asarray(model.w, float), float(model.level)
    C, _, _, code = march(
        img,
        bg,
        mode,
        w,
        float(p[0, 0]),
        float(p[0, 1]),
        float(u[0]),
        float(u[1]),
        float(step_px),
        half_w,
        level,
        max_st,
    )
    if len(C) < 3:
        raise NoTubeError(
            f"no tube at the clamp: base_mm={tuple(base_mm)} projects to pixel "
            f"({p[0, 0]:.0f}, {p[0, 1]:.0f}) where the tube's colour is not found "
            "(check --base-mm, --axis-deg and the colour range)",
            file=where,
        )
    C2, wd = refine(img, bg, mode, w, C, half_w, level, 2)
    keep = np.isfinite(wd)
    C2, wd = C2[keep], wd[keep]
    flags = []
    if code != 0:
        flags.append(STOP_FLAGS[code])
    H, W = image.shape[:2]
    margin = 2 * half_w + 20
    roi = (
        int(max(C2[:, 0].min() - margin, 0)),
        int(max(C2[:, 1].min() - margin, 0)),
        int(min(C2[:, 0].max() + margin, W)),
        int(min(C2[:, 1].max() + margin, H)),
    )
    Q = _backproject(cam, C2, -D)
    width = float(np.median(wd)) if len(wd) else None
    if width is not None and abs(width / (2 * half_w) - 1) > 0.25:
        flags.append("width_unexpected")
    if len(C2) < 8:
        raise NoTubeError(
            f"too little of the tube is visible: {len(C2)} usable sections from the clamp "
            f"(need >= 8, about {8 * 2 * step_px / px_per_mm:.0f} mm of tube)",
            file=where,
        )
    tip = tip_px = None
    if code == 0:
        hit = None
        # the last stations' sections may cut the end face: find the end without the last two, drop every
        # station closer to it than 0.6 r + 1 mm, and find it again if any was dropped.
        # Extrapolate to the end along the arc through all points when the centreline is one arc within
        # 0.25 mm RMS (the noise of a station is ~0.1 mm), else along the arc through its last half
        n_arc = len(Q) if _circle(_hyper_nb(Q[:, 0].copy(), Q[:, 1].copy())).rms < ARC_RMS_MM else max(14, len(Q) // 2)
        for trim in (2, 0):
            hit = _find_end(img, bg, mode, w, cam, Q[: len(Q) - trim], D, r, half_w, n_arc)
            if not math.isfinite(hit[5]):
                hit = None
            if hit is None or trim == 0:
                break
            s_st = _arc_param(*hit[:5], Q)
            nd = int(np.sum(s_st > hit[5] - (0.6 * r + 1.0)))
            if nd:
                C2, wd, Q = C2[:-nd], wd[:-nd], Q[:-nd]
            else:
                break
        if hit is not None and len(Q) >= 8:
            _, tx_mm, ty_mm = _tip_from_end(cam, *hit, D, r, half_w)
            tip = np.array([tx_mm, ty_mm])
            tip_px = tuple(float(v) for v in _proj(cam, tx_mm, ty_mm, -D))
            if min(tip_px[0], tip_px[1], W - 1 - tip_px[0], H - 1 - tip_px[1]) < 3:
                flags.append("tip_near_border")
        else:
            flags.append("tip_not_found")
    circle = _circle(_geometric_nb(Q[:, 0].copy(), Q[:, 1].copy(), 8))
    if tip is None:
        return Measurement(
            None,
            None,
            None,
            circle.curvature * 1e3,
            None,
            False,
            flags,
            fit_rms_mm=circle.rms,
            width_px=width,
            centreline_px=C2,
            centreline_mm=Q,
            circle=circle,
            model=model,
            roi=roi,
        )
    # free curve through clamp, centreline and tip
    # turning of the free curve's tangent (unwrapped): orients the arc and picks the branch beyond 180 deg
    arc_len, turn, dx1, dy1 = _free_curve(float(base3[0]), float(base3[1]), Q, tx_mm, ty_mm, A)
    gx = 2 * circle.A * (tx_mm - circle.origin[0]) + circle.B
    gy = 2 * circle.A * (ty_mm - circle.origin[1]) + circle.C
    tc = np.array([-gy, gx]) / math.hypot(gx, gy)
    so = 1.0 if tc[0] * dx1 + tc[1] * dy1 >= 0 else -1.0
    tc = so * tc
    kappa = 2 * circle.A * so  # signed, 1/mm; positive bending toward the +90 deg side

    def branch(a):
        a = _wrap(a)
        return a + 2 * np.pi * round((turn - a) / (2 * np.pi))

    angle = branch(math.atan2(tc[1], tc[0]) - A)
    free_angle = branch(math.atan2(dy1, dx1) - A)
    if abs(arc_len - L) > 0.05 * L:
        flags.append("length_mismatch")
    if circle.rms > 0.5:
        flags.append("not_constant_curvature")
    ok = not (set(flags) & SEVERE)
    return Measurement(
        float(tip[0]),
        float(tip[1]),
        math.degrees(angle),
        kappa * 1e3,
        arc_len,
        ok,
        flags,
        math.degrees(free_angle),
        circle.rms,
        width,
        tip_px,
        C2,
        Q,
        circle,
        model,
        roi,
    )


def draw_overlay(image, m: Measurement, calib=None, plane_offset_mm: float | None = None):
    """A copy of ``image`` with the centreline (green), the fitted arc (blue) and the tip (red cross)."""
    import cv2

    out = image.copy()
    if m.centreline_px is not None and len(m.centreline_px) > 1:
        pts = np.round(m.centreline_px * 4).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(out, [pts], False, (0, 220, 0), 1, cv2.LINE_AA, shift=2)
    if m.circle is not None and calib is not None and plane_offset_mm is not None and m.centreline_mm is not None:
        Qp = np.column_stack(m.circle.project(m.centreline_mm[:, 0], m.centreline_mm[:, 1]))
        uv = camera.project(calib, np.column_stack([Qp, np.full(len(Qp), -plane_offset_mm)]))
        cv2.polylines(
            out, [np.round(uv * 4).astype(np.int32).reshape(-1, 1, 2)], False, (255, 120, 0), 1, cv2.LINE_AA, shift=2
        )
    if m.tip_px is not None:
        x, y = m.tip_px
        cv2.drawMarker(out, (int(round(x)), int(round(y))), (0, 0, 255), cv2.MARKER_CROSS, 12, 1)
    label = (
        f"tip ({m.tip_x_mm:.2f}, {m.tip_y_mm:.2f}) mm  angle {m.angle_deg:.2f} deg"
        if m.tip_x_mm is not None
        else "no tip: " + ",".join(m.flags)
    )
    cv2.putText(out, label, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 255), 1, cv2.LINE_AA)
    return out
