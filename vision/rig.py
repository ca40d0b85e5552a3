"""A documented synthetic camera rig for simulations: camera, board pose and the actuator's placement.

Synthetic, not measured. The numbers are chosen to resemble the paper's set-up (II-C: one webcam at
800x600, the chessboard behind the manipulator):

* camera: 800x600 px, fx = fy = 620 px (horizontal field of view 65.7 deg, a LifeCam-class webcam),
  principal point (403.5, 296.5) px, mild barrel distortion k1 = -0.09, k2 = 0.06, p1 = 5e-4,
  p2 = -3e-4, k3 = 0;
* board: 13x9 inner corners of 30 mm (corners span 360 x 240 mm), its centre about 450 mm from the camera,
  the camera displaced 40 mm right and 30 mm up of the board centre's normal and looking at it (so the
  board is seen slightly obliquely);
* actuator: clamp at board (70, 50) mm, straight tube along +x (``axis_deg = 0``), bending toward +y
  (down in the image), its axis ``plane_offset_mm = 20`` mm in front of the board; tube length 170 mm and
  outer radius 8 mm (the paper's Appendix), orange (BGR 40, 110, 230).

Why this geometry sees the whole workspace (numbers from the bundled ``data/design/design.json``, the
FEM-corrected paper tube with self-weight, 0-600 kPa; :func:`view_margin_px`): the camera sees about
580 x 430 mm at the board, and about 1.4 px per mm in the tube's plane (0.7 mm a pixel). Over the rising
branch of the tip-y map that a tip-y position loop works on (0-200 kPa, -3 to 139 deg; the loop's pressure
ceiling, ``control.models.actuator.Actuator.max_tip_y_pressure``) the tube's silhouette spans pixels u 243-492,
v 174-398 and stays at least 174 px inside the frame; over the whole table, curled past 700 deg, the margin
stays 174 px (the tip stays within x -37..170 mm, y -13..123 mm of the base frame, the 10 g payload
included). A loop that loses frames has another cause than the field of view. The measurement, not the
view, limits the angle: on rendered frames it finds the tip up to about 230 deg (280 kPa), not from 250 deg
(300 kPa) on, where the curled tube's end lies against its own side.

The actuator base frame (``actuator_design.kinematics``): x along the straight tube, y toward the bending
side, metres. :func:`base_to_board` maps it to board millimetres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hea_core.errors import ParameterError
from vision.calibration import Calibration


@dataclass(frozen=True)
class Rig:
    """Camera calibration plus where the actuator sits in the board frame (mm, deg)."""

    calib: Calibration
    base_mm: tuple
    axis_deg: float
    plane_offset_mm: float
    length_mm: float = 170.0
    radius_mm: float = 8.0
    color_bgr: tuple = (40, 110, 230)

    def measure_kwargs(self) -> dict:
        """Keyword arguments of :func:`vision.measure.measure` for this rig."""
        return {
            "base_mm": tuple(self.base_mm),
            "axis_deg": self.axis_deg,
            "plane_offset_mm": self.plane_offset_mm,
            "length_mm": self.length_mm,
            "radius_mm": self.radius_mm,
        }

    def to_board(self, x_m, y_m) -> np.ndarray:
        """Board-frame points (N, 3) mm of base-frame points (metres), on the plane z = -D."""
        bx, by = base_to_board(x_m, y_m, self)
        bx, by = np.atleast_1d(bx), np.atleast_1d(by)
        return np.column_stack([bx, by, np.full(bx.shape, -float(self.plane_offset_mm))])

    def arc_centreline(self, angle_rad: float, n: int = 121) -> tuple[np.ndarray, np.ndarray]:
        """Constant-curvature centreline of bending angle ``angle_rad`` and its tangents, board mm.

        ``x = sin(k s)/k, y = (1 - cos(k s))/k`` with ``k = angle / L`` (straight when angle = 0). An angle
        outside :func:`max_bend_angle_rad` is a :class:`ParameterError`.
        """
        check_bend_angle(angle_rad, self.length_mm, self.radius_mm)
        L = self.length_mm * 1e-3
        k = float(angle_rad) / L
        s = np.linspace(0.0, L, int(n))
        x = s * np.sinc(k * s / np.pi)
        y = s * np.sin(k * s / 2) * np.sinc(k * s / (2 * np.pi))
        P = self.to_board(x, y)
        phi = math.radians(self.axis_deg) + k * s
        T = np.column_stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)])
        return P, T


def max_bend_angle_rad(length_mm: float, radius_mm: float) -> float:
    """Largest constant-curvature bending angle a tube of this length and radius can take, rad.

    Two geometric limits: at 2 pi the arc closes into a full circle, so beyond it the tip passes through the
    base; and the centreline's radius L / theta must exceed the tube's radius r, else the inside of the bend
    folds through the centre of curvature (theta < L / r). For the paper's tube (170 mm, r = 8 mm) the
    circle decides: 360 deg, against about 90 deg reported and 220 deg in the model at 500 kPa.
    """
    return min(2.0 * math.pi, float(length_mm) / float(radius_mm))


def check_bend_angle(angle_rad: float, length_mm: float, radius_mm: float, name: str = "angle") -> None:
    """:class:`ParameterError` unless ``|angle_rad| < max_bend_angle_rad(length_mm, radius_mm)``."""
    lim = max_bend_angle_rad(length_mm, radius_mm)
    a = float(angle_rad)
    if not (math.isfinite(a) and abs(a) < lim):
        raise ParameterError(
            name,
            round(math.degrees(a), 6) if math.isfinite(a) else a,
            f"|angle| < {math.degrees(lim):.4g} deg for a {length_mm:g} mm tube of radius {radius_mm:g} mm "
            + (
                "(a full circle; beyond it the tube passes through itself)"
                if lim == 2.0 * math.pi
                else "(beyond it the bend's radius is smaller than the tube's)"
            ),
        )


def base_to_board(x_m, y_m, rig: Rig):
    """Map base-frame coordinates (m; x along the straight tube, y toward the bending side) to board mm.

    ``board = base_mm + 1000 (x a + y n)``, with ``a = (cos A, sin A)`` the straight tube's direction and
    ``n = (-sin A, cos A)`` its +90 deg side (``A = axis_deg``).

    Returns
    -------
    (x_mm, y_mm) : arrays (or floats for scalar input)
    """
    A = math.radians(rig.axis_deg)
    x = np.asarray(x_m, float) * 1e3
    y = np.asarray(y_m, float) * 1e3
    bx = rig.base_mm[0] + x * math.cos(A) - y * math.sin(A)
    by = rig.base_mm[1] + x * math.sin(A) + y * math.cos(A)
    if np.ndim(bx) == 0:
        return float(bx), float(by)
    return bx, by


def view_margin_px(rig: Rig, x_m, y_m, phi_rad) -> float:
    """Smallest distance (px) from the tube's silhouette to the image border; negative when it leaves.

    The silhouette is bounded by the axis curve (base frame, metres, with its tangent angle ``phi_rad``)
    offset by +-r in the tube's plane and by +-r toward and away from the board, projected by the rig's
    camera (distortion included).
    """
    from vision.camera import project

    x, y, phi = (np.asarray(v, float) for v in (x_m, y_m, phi_rad))
    r = rig.radius_mm * 1e-3
    pts = []
    for dn in (-1.0, 1.0):  # the in-plane edges, along the curve's normal (base frame; to_board rotates)
        pts.append(rig.to_board(x - dn * r * np.sin(phi), y + dn * r * np.cos(phi)))
    for dz in (-rig.radius_mm, rig.radius_mm):
        P = rig.to_board(x, y)
        P[:, 2] += dz
        pts.append(P)
    uv = project(rig.calib, np.vstack(pts))
    W, H = rig.calib.image_size
    return float(min(uv[:, 0].min(), uv[:, 1].min(), W - 1 - uv[:, 0].max(), H - 1 - uv[:, 1].max()))


def look_at_pose(eye_mm, target_mm, down=(0.0, 1.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Board -> camera ``(rvec, tvec_mm)`` of a camera at ``eye_mm`` looking at ``target_mm`` (board frame),
    its image y axis as close to ``down`` as possible."""
    import cv2

    eye = np.asarray(eye_mm, float)
    z = np.asarray(target_mm, float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(np.asarray(down, float), z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.vstack([x, y, z])  # rows: camera axes in the board frame
    rvec, _ = cv2.Rodrigues(R)
    return rvec.ravel(), -R @ eye


def synthetic_camera(
    eye_mm=(220.0, 90.0, -450.0), target_mm=(180.0, 120.0, 0.0), pattern=(13, 9), square_mm: float = 30.0
) -> Calibration:
    """The rig's synthetic camera (see the module docstring) with the board pose for a given eye."""
    rvec, tvec = look_at_pose(eye_mm, target_mm)
    K = [[620.0, 0.0, 403.5], [0.0, 620.0, 296.5], [0.0, 0.0, 1.0]]
    return Calibration(
        (800, 600),
        K,
        [-0.09, 0.06, 5e-4, -3e-4, 0.0],
        pattern,
        square_mm,
        rvec,
        tvec,
        0.0,
        [],
        None,
        "synthetic: vision.rig.synthetic_camera (no random numbers)",
    )


def synthetic_rig(plane_offset_mm: float = 20.0) -> Rig:
    """The documented synthetic rig (module docstring)."""
    if not plane_offset_mm > 8.0:
        raise ParameterError("plane_offset_mm", plane_offset_mm, "> tube radius 8 mm (tube in front)")
    return Rig(synthetic_camera(), (70.0, 50.0), 0.0, float(plane_offset_mm))


def render_angle(rig: Rig, angle_rad: float, scene=None, **options):
    """Render the rig's tube bent to a constant-curvature ``angle_rad``; returns ``(image, truth)``.

    ``scene`` (a :class:`vision.render.Scene` of ``rig.calib``) should be built once and reused; options
    go to :meth:`vision.render.Scene.render` (blur_px, noise_dn, jpeg_quality, seed, color_bgr).
    """
    from vision.render import Scene

    scene = scene or Scene(rig.calib, 2)
    P, T = rig.arc_centreline(angle_rad)
    options.setdefault("color_bgr", rig.color_bgr)
    return scene.render(P, rig.radius_mm, tangents=T, **options)


def render_centreline(rig: Rig, x_m, y_m, scene=None, **options):
    """Render any centreline given in the base frame (metres, from clamp to tip: e.g. from
    ``actuator_design`` or the drive simulation); returns ``(image, truth)``."""
    from vision.render import Scene

    scene = scene or Scene(rig.calib, 2)
    options.setdefault("color_bgr", rig.color_bgr)
    return scene.render(rig.to_board(x_m, y_m), rig.radius_mm, **options)


def board_to_base(x_mm, y_mm, rig: Rig):
    """Inverse of :func:`base_to_board`: board mm -> base frame (m; x along the straight tube, y toward the
    bending side)."""
    A = math.radians(rig.axis_deg)
    dx = (np.asarray(x_mm, float) - rig.base_mm[0]) * 1e-3
    dy = (np.asarray(y_mm, float) - rig.base_mm[1]) * 1e-3
    x = dx * math.cos(A) + dy * math.sin(A)
    y = -dx * math.sin(A) + dy * math.cos(A)
    if np.ndim(x) == 0:
        return float(x), float(y)
    return x, y


def make_sensor(rig: Rig, scene=None, seed: int = 0, **render_options):
    """A camera in the loop: ``sensor(t, state) -> tip_y_m | None`` for ``control``'s position controllers.

    Each call renders the rig's tube bent to ``state["angle_rad"]`` (constant curvature), measures it
    with :func:`vision.measure.measure` and returns the measured tip's y in the base frame (m), or None
    when the measurement is flagged not ok. The noise seed is ``seed`` plus the frame time in
    microseconds, so a run is reproducible and no state is kept between calls; the colour model is learnt
    once, here, from a straight tube (the "detect once" of a real camera).

    The tip here is the tube axis's end (an arc of length L from the clamp). The drive's and the design's
    tip is the strain-limiting layer's (r_out beside the axis) and its shape includes self-weight: the
    pipeline uses :class:`hea.vision_loop.VisionSensor`, which renders that shape and converts between them.
    """
    from vision.measure import measure
    from vision.render import Scene

    scene = scene or Scene(rig.calib, 2)
    img0, _ = render_angle(rig, 0.0, scene, seed=seed, **render_options)
    model = measure(img0, rig.calib, **rig.measure_kwargs()).model
    kw = rig.measure_kwargs()

    def sensor(t, state):
        s = (int(seed) + int(round(float(t) * 1e6))) % (2**32)
        img, _ = render_angle(rig, float(state["angle_rad"]), scene, seed=s, **render_options)
        m = measure(img, rig.calib, model=model, **kw)
        if not m.ok:
            return None
        return board_to_base(m.tip_x_mm, m.tip_y_mm, rig)[1]

    return sensor
