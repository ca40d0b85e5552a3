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

Speed: every step after the score model runs in compiled kernels, one family a module: the march and
edge fits and the end crossing in :mod:`vision.centreline`, the circle fits in :mod:`vision.arcfit`, the
projections, back-projection, end geometry and free curve in :mod:`vision.plane`. This module glues them
together from Python (a dozen kernel calls a frame), which costs ~0.2 ms of the ~2.5 ms a frame
(perf/bench_vision.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import InputError, ParameterError
from vision import camera
from vision.arcfit import CircleFit, _circle, _geometric_nb, _hyper_nb
from vision.centreline import end_crossing, march, refine
from vision.plane import (
    END_START_MM,
    END_STEP_MM,
    arc_foot,
    arc_param,
    backproject,
    camera_vector,
    end_lines,
    free_curve,
    project_point,
    project_points,
    tip_from_end,
)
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


@dataclass(frozen=True)
class _View:
    """The tube as the camera sees it at the clamp: where the march starts and the image scale there."""

    cam: np.ndarray  # camera vector of vision.plane
    base_mm: tuple  # clamp, board mm, as given
    base3: np.ndarray  # clamp in the actuator's plane (board mm, z = -D)
    A: float  # straight tube's direction, rad from board +x
    start_px: np.ndarray  # first station (px), s0 mm from the clamp along the axis
    u: np.ndarray  # unit direction of the straight tube in the image there
    half_w: float  # tube half width there (px)
    px_per_mm: float
    D: float
    r: float
    L: float


@dataclass
class _Line:
    """The measured centreline: refined stations (px), their widths (px), the same stations in the
    actuator's plane (mm), the march's stop code and the flags so far."""

    C: np.ndarray
    wd: np.ndarray
    Q: np.ndarray
    code: int
    flags: list
    width: float | None
    roi: tuple


def _view(calib, base_mm, axis_deg, D, r, L) -> _View:
    """Project the clamp's first metres of straight tube: start point, direction and scale in pixels."""
    A = math.radians(axis_deg)
    a3 = np.array([math.cos(A), math.sin(A), 0.0])
    n3 = np.array([-math.sin(A), math.cos(A), 0.0])
    base3 = np.array([base_mm[0], base_mm[1], -D], float)
    s0 = max(1.5 * r, 12.0)
    cam = camera_vector(calib)
    p = project_points(cam, np.vstack([base3 + s0 * a3, base3 + (s0 + 5) * a3, base3 + s0 * a3 + r * n3]))
    u = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    half_w = float(np.linalg.norm(p[2] - p[0]))
    px_per_mm = float(np.linalg.norm(p[1] - p[0]) / 5.0)
    return _View(cam, tuple(base_mm), base3, A, p[0], u, half_w, px_per_mm, D, r, L)


def _centreline(img, bg, model: ColourModel, view: _View, step_px: float, where: str) -> _Line:
    """March from the clamp (pass 1), refine every other station (pass 2), back-project to the plane."""
    mode, w, level = model.mode, np.asarray(model.w, float), float(model.level)
    max_st = int(1.6 * view.L * view.px_per_mm / step_px) + 10
    p0 = view.start_px
    C, _, _, code = march(
        img,
        bg,
        mode,
        w,
        float(p0[0]),
        float(p0[1]),
        float(view.u[0]),
        float(view.u[1]),
        float(step_px),
        view.half_w,
        level,
        max_st,
    )
    if len(C) < 3:
        raise NoTubeError(
            f"no tube at the clamp: base_mm={view.base_mm} projects to pixel "
            f"({p0[0]:.0f}, {p0[1]:.0f}) where the tube's colour is not found "
            "(check --base-mm, --axis-deg and the colour range)",
            file=where,
        )
    C2, wd = refine(img, bg, mode, w, C, view.half_w, level, 2)
    keep = np.isfinite(wd)
    C2, wd = C2[keep], wd[keep]
    flags = []
    if code != 0:
        flags.append(STOP_FLAGS[code])
    H, W = img.shape[:2]
    margin = 2 * view.half_w + 20
    roi = (
        int(max(C2[:, 0].min() - margin, 0)),
        int(max(C2[:, 1].min() - margin, 0)),
        int(min(C2[:, 0].max() + margin, W)),
        int(min(C2[:, 1].max() + margin, H)),
    )
    Q = backproject(view.cam, C2, -view.D)
    width = float(np.median(wd)) if len(wd) else None
    if width is not None and abs(width / (2 * view.half_w) - 1) > 0.25:
        flags.append("width_unexpected")
    if len(C2) < 8:
        raise NoTubeError(
            f"too little of the tube is visible: {len(C2)} usable sections from the clamp "
            f"(need >= 8, about {8 * 2 * step_px / view.px_per_mm:.0f} mm of tube)",
            file=where,
        )
    return _Line(C2, wd, Q, int(code), flags, width, roi)


def _hyper(P):
    """Hyper circle fit of points ``P`` (N, 2) as :mod:`vision.arcfit`'s kernel returns it (A, B, C, D, ox,
    oy, rms; A is NaN when degenerate): the public ``hyper_fit`` checks its input first, which costs four
    times the fit on these points, three times a frame."""
    return _hyper_nb(P[:, 0].copy(), P[:, 1].copy())


def _find_end(img, bg, model: ColourModel, view: _View, Q, n_arc):
    """Where the silhouette ends along the arc through the last ``n_arc`` points of ``Q``, extrapolated:
    ``(p0x, p0y, tx, ty, kappa, s_end)`` with ``s_end`` the arc length (mm) from the last point's foot on
    that arc, or None when not found."""
    if Q.shape[0] < 6:
        return None
    Qn = Q[Q.shape[0] - min(n_arc, Q.shape[0]) :]
    A, B, C, D, ox, oy, _ = _hyper(Qn)
    p0x, p0y, tx, ty, k = arc_foot(Qn, A, B, C, D, ox, oy)
    if not math.isfinite(k):  # also a degenerate fit (A is NaN)
        return None
    pts, ds = end_lines(view.cam, p0x, p0y, tx, ty, k, view.D, view.r, view.half_w)
    if not ds > 0:
        return None
    e = end_crossing(img, bg, model.mode, np.asarray(model.w, float), pts, ds)
    s_end = END_START_MM + e * END_STEP_MM
    if not math.isfinite(s_end):
        return None
    return p0x, p0y, tx, ty, k, s_end


def _tip(img, bg, model: ColourModel, view: _View, line: _Line):
    """The end face's centre (board mm) and its pixel, or (None, None) with a flag.

    The last stations' sections may cut the end face: the end is found without the last two, every
    station closer to it than 0.6 r + 1 mm is dropped from ``line`` and the end is found again if any was.
    It is extrapolated along the arc through all stations when the centreline is one arc within
    ``ARC_RMS_MM`` (the noise of a station is ~0.1 mm), else along the arc through its last half.
    """
    Q = line.Q
    n_arc = len(Q) if _circle(_hyper(Q)).rms < ARC_RMS_MM else max(14, len(Q) // 2)
    hit = None
    for trim in (2, 0):
        hit = _find_end(img, bg, model, view, line.Q[: len(line.Q) - trim], n_arc)
        if hit is None or trim == 0:
            break
        s_st = arc_param(*hit[:5], line.Q)
        nd = int(np.sum(s_st > hit[5] - (0.6 * view.r + 1.0)))
        if not nd:
            break
        line.C, line.wd, line.Q = line.C[:-nd], line.wd[:-nd], line.Q[:-nd]
    if hit is None or len(line.Q) < 8:
        line.flags.append("tip_not_found")
        return None, None
    _, tx_mm, ty_mm = tip_from_end(view.cam, *hit, view.D, view.r, view.half_w)
    tip_px = tuple(float(v) for v in project_point(view.cam, tx_mm, ty_mm, -view.D))
    H, W = img.shape[:2]
    if min(tip_px[0], tip_px[1], W - 1 - tip_px[0], H - 1 - tip_px[1]) < 3:
        line.flags.append("tip_near_border")
    return np.array([tx_mm, ty_mm]), tip_px


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _shape(view: _View, line: _Line, tip, circle: CircleFit):
    """Arc length, bending angle, free-curve angle (rad) and signed curvature (1/mm) from the fitted circle
    and the free curve through the clamp, the centreline and the tip."""
    # the free curve's tangent turn (unwrapped) orients the arc and picks the branch beyond 180 deg
    tx_mm, ty_mm = float(tip[0]), float(tip[1])
    arc_len, turn, dx1, dy1 = free_curve(float(view.base3[0]), float(view.base3[1]), line.Q, tx_mm, ty_mm, view.A)
    gx = 2 * circle.A * (tx_mm - circle.origin[0]) + circle.B
    gy = 2 * circle.A * (ty_mm - circle.origin[1]) + circle.C
    tc = np.array([-gy, gx]) / math.hypot(gx, gy)
    so = 1.0 if tc[0] * dx1 + tc[1] * dy1 >= 0 else -1.0
    tc = so * tc
    kappa = 2 * circle.A * so  # signed, 1/mm; positive bending toward the +90 deg side

    def branch(a):
        a = _wrap(a)
        return a + 2 * np.pi * round((turn - a) / (2 * np.pi))

    angle = branch(math.atan2(tc[1], tc[0]) - view.A)
    free_angle = branch(math.atan2(dy1, dx1) - view.A)
    return arc_len, angle, free_angle, kappa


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
    img = np.ascontiguousarray(image)
    view = _view(calib, base_mm, axis_deg, float(plane_offset_mm), float(radius_mm), float(length_mm))
    line = _centreline(img, bg, model, view, step_px, where)
    tip = tip_px = None
    if line.code == 0:
        tip, tip_px = _tip(img, bg, model, view, line)
    circle = _circle(_geometric_nb(line.Q[:, 0].copy(), line.Q[:, 1].copy(), 8))
    flags = line.flags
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
            width_px=line.width,
            centreline_px=line.C,
            centreline_mm=line.Q,
            circle=circle,
            model=model,
            roi=line.roi,
        )
    arc_len, angle, free_angle, kappa = _shape(view, line, tip, circle)
    if abs(arc_len - view.L) > 0.05 * view.L:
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
        line.width,
        tip_px,
        line.C,
        line.Q,
        circle,
        model,
        line.roi,
    )


def draw_overlay(image, m: Measurement, calib=None, plane_offset_mm: float | None = None):
    """A copy of ``image`` with the centreline (green), the fitted arc (blue) and the tip (red cross)."""
    import cv2

    out = image.copy()
    if m.centreline_px is not None and len(m.centreline_px) > 1:
        pts = np.round(m.centreline_px * 4).astype(np.int32).reshape(-1, 1, 2)
        # 3 px under the 1 px arc drawn next: the arc follows the centreline closely, and drawn at the same
        # width it hid it entirely; the green shows on both sides of the blue
        cv2.polylines(out, [pts], False, (0, 220, 0), 3, cv2.LINE_AA, shift=2)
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
