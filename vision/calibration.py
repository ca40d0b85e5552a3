"""Chessboard camera calibration and the board pose in a reference view.

Method: Zhang's plane-based calibration as implemented by ``cv2.calibrateCamera`` (Z. Zhang, "A flexible
new technique for camera calibration", IEEE TPAMI 22(11), 2000), minimising the RMS reprojection error

    rms = sqrt( sum_views sum_corners |u_ij - proj(K, dist, R_i, t_i, X_j)|^2 / N_corners ).

Corners: ``cv2.findChessboardCorners`` refined with ``cv2.cornerSubPix``; when it fails, the sector-based
detector ``cv2.findChessboardCornersSB`` (Duda & Frese, BMVC 2018), whose corners are sub-pixel already.
Views whose own RMS reprojection error exceeds ``max(reject_px, reject_factor * median)`` are dropped one
at a time (worst first) and the calibration is redone. The board pose (``rvec``, ``tvec_mm``; board ->
camera) is the final calibration's own extrinsics of the reference view when that view is one of the used
ones (the default: the first used view), else ``cv2.solvePnP`` on the reference image with the final
intrinsics.

The JSON file (schema ``hea-camera/1``) holds ``image_size`` [w, h] px, ``camera_matrix`` 3x3 px,
``dist_coeffs`` [k1, k2, p1, p2, k3], ``pattern`` [cols, rows] inner corners, ``square_mm``, ``rvec``
(Rodrigues, rad), ``tvec_mm``, ``rms_px``, ``views`` (per-image RMS and whether it was used) and
``problems`` (the failed checks of :func:`calibration_problems`; empty for a sound calibration).

A calibration is suspect (a wrong ``pattern`` finds a sub-grid of the board and fits garbage) when its RMS
reprojection error exceeds :data:`MAX_RMS_PX` (a sound chessboard calibration reaches 0.1-0.5 px), when
fx / fy is further than :data:`MAX_ASPECT_ERROR` from 1 (pixels are square to well under 1 % on any
camera the lab would use), or when the principal point lies outside the image.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from hea_core.errors import DataFormatError, InputError, ParameterError
from vision.imagefile import MAX_PIXELS, read_image, size_problem

SCHEMA = "hea-camera/1"
MAX_RMS_PX = 1.0  # px
MAX_ASPECT_ERROR = 0.1  # |fx / fy - 1|


@dataclass
class Calibration:
    """Intrinsics, distortion and board pose of one fixed camera.

    Attributes
    ----------
    image_size : (int, int)
        Width and height in pixels.
    camera_matrix : ndarray (3, 3)
        ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels.
    dist_coeffs : ndarray (5,)
        OpenCV's ``k1, k2, p1, p2, k3``.
    pattern : (int, int)
        Inner corners per row (columns) and per column (rows).
    square_mm : float
        Square side, mm.
    rvec, tvec_mm : ndarray (3,)
        Board -> camera rotation (Rodrigues, rad) and translation (mm) in the reference view.
    rms_px : float
        RMS reprojection error of the calibration, px (0 for a synthetic camera).
    views : list of dict
        Per image: ``file``, ``found``, ``detector``, ``used``, ``rms_px`` (for a rejected view: its RMS when
        it was dropped, and ``rejected`` says why).
    source : str
        How it was obtained ("opencv calibrateCamera ..." or "synthetic ...").
    """

    image_size: tuple
    camera_matrix: np.ndarray
    dist_coeffs: np.ndarray
    pattern: tuple
    square_mm: float
    rvec: np.ndarray
    tvec_mm: np.ndarray
    rms_px: float = 0.0
    views: list = field(default_factory=list)
    reference: str | None = None
    source: str = ""
    problems: list = field(default_factory=list)

    def __post_init__(self):
        self.image_size = (int(self.image_size[0]), int(self.image_size[1]))
        self.camera_matrix = np.asarray(self.camera_matrix, dtype=float).reshape(3, 3)
        d = np.zeros(5)
        dc = np.asarray(self.dist_coeffs, dtype=float).ravel()
        if dc.size > 5:
            raise ParameterError("dist_coeffs", dc.tolist(), "at most 5 coefficients k1,k2,p1,p2,k3")
        d[: dc.size] = dc
        self.dist_coeffs = d
        self.pattern = (int(self.pattern[0]), int(self.pattern[1]))
        self.square_mm = float(self.square_mm)
        self.rvec = np.asarray(self.rvec, dtype=float).reshape(3)
        self.tvec_mm = np.asarray(self.tvec_mm, dtype=float).reshape(3)

    @property
    def fx(self) -> float:
        return float(self.camera_matrix[0, 0])

    @property
    def fy(self) -> float:
        return float(self.camera_matrix[1, 1])

    @property
    def principal_point(self) -> tuple:
        return float(self.camera_matrix[0, 2]), float(self.camera_matrix[1, 2])

    def scaled(self, factor: float) -> Calibration:
        """The same camera with its image resampled by ``factor`` (a camera set to a lower resolution).

        A pixel (u, v) of the full image (centres at integers, OpenCV's convention) lies at
        ``u' = (u + 0.5) s - 0.5`` in the scaled one, so ``fx' = s fx``, ``cx' = (cx + 0.5) s - 0.5`` (and the
        same for y); the distortion acts on normalised coordinates and the board pose is the camera's, both
        unchanged. The size is rounded to whole pixels: ``factor`` must give whole sizes.
        """
        s = float(factor)
        W, H = self.image_size
        if (
            not (math.isfinite(s) and 0 < s <= 1)
            or abs(W * s - round(W * s)) > 1e-9
            or abs(H * s - round(H * s)) > 1e-9
        ):
            raise ParameterError("scale", factor, f"in (0, 1], giving whole image sizes from {W}x{H}")
        K = self.camera_matrix.copy()
        K[0, 0] *= s
        K[1, 1] *= s
        K[0, 2] = (K[0, 2] + 0.5) * s - 0.5
        K[1, 2] = (K[1, 2] + 0.5) * s - 0.5
        return replace(
            self,
            image_size=(round(W * s), round(H * s)),
            camera_matrix=K,
            views=[],
            source=f"{self.source}; scaled by {s:g}",
        )

    def to_dict(self) -> dict:
        return {
            "schema": SCHEMA,
            "image_size": list(self.image_size),
            "camera_matrix": self.camera_matrix.tolist(),
            "dist_coeffs": self.dist_coeffs.tolist(),
            "pattern": list(self.pattern),
            "square_mm": self.square_mm,
            "rvec": self.rvec.tolist(),
            "tvec_mm": self.tvec_mm.tolist(),
            "rms_px": float(self.rms_px),
            "problems": list(self.problems),
            "views": list(self.views),
            "reference": self.reference,
            "source": self.source,
            "board_frame": "OpenCV object points: origin first inner corner, x along columns, y along rows, "
            "z into the board; rvec/tvec_mm map board -> camera",
        }

    def save(self, path) -> Path:
        """Write the JSON file atomically (temp file + rename)."""
        from hea_core.atomic import write_text

        return write_text(Path(path), json.dumps(self.to_dict(), indent=2))


def load_calibration(path) -> Calibration:
    """Read a calibration JSON file; raises :class:`DataFormatError` naming the file and the field."""
    from hea_core.jsonfile import read_json_object

    path = Path(path)
    d = read_json_object(path, "calibration file")
    need = ["image_size", "camera_matrix", "dist_coeffs", "pattern", "square_mm", "rvec", "tvec_mm"]
    missing = [k for k in need if k not in d]
    if missing:
        raise DataFormatError(f"missing field(s) {', '.join(missing)}", file=path)
    try:
        c = Calibration(
            d["image_size"],
            d["camera_matrix"],
            d["dist_coeffs"],
            d["pattern"],
            d["square_mm"],
            d["rvec"],
            d["tvec_mm"],
            float(d.get("rms_px", 0.0)),
            list(d.get("views", [])),
            d.get("reference"),
            str(d.get("source", "")),
            [str(q) for q in d.get("problems", [])] if isinstance(d.get("problems", []), list) else [],
        )
    except (TypeError, ValueError) as exc:
        raise DataFormatError(f"malformed field ({exc})", file=path) from None
    if c.problems:
        import warnings

        warnings.warn(
            f"{path}: this calibration fails its checks ({'; '.join(c.problems)}); it was written with --force",
            UserWarning,
            stacklevel=2,
        )
    K = c.camera_matrix
    bad = [
        name
        for name, ok in [
            ("camera_matrix", np.all(np.isfinite(K)) and K[0, 0] > 0 and K[1, 1] > 0 and K[2, 2] == 1),
            ("dist_coeffs", np.all(np.isfinite(c.dist_coeffs))),
            ("image_size", c.image_size[0] > 0 and c.image_size[1] > 0 and np.prod(c.image_size) <= MAX_PIXELS),
            ("tvec_mm", np.all(np.isfinite(c.tvec_mm)) and c.tvec_mm[2] > 0),
            ("rvec", np.all(np.isfinite(c.rvec))),
            ("square_mm", c.square_mm > 0),
        ]
        if not ok
    ]
    if bad:
        size = size_problem(*c.image_size) if "image_size" in bad else None
        why = f" (image_size: {size.removeprefix('the image is ')})" if size else ""
        raise DataFormatError(f"unusable calibration: bad {', '.join(bad)}{why}", file=path)
    return c


def calibration_problems(
    calib: Calibration, max_rms_px: float = MAX_RMS_PX, max_aspect_error: float = MAX_ASPECT_ERROR
) -> list[str]:
    """The checks a calibration fails, each a sentence with its numbers (``[]`` when sound).

    RMS reprojection error above ``max_rms_px``; ``|fx / fy - 1|`` above ``max_aspect_error``; principal
    point outside the image; non-finite intrinsics.
    """
    out = []
    w, h = calib.image_size
    fx, fy = calib.fx, calib.fy
    cx, cy = calib.principal_point
    if not all(np.isfinite([fx, fy, cx, cy])) or fx <= 0 or fy <= 0:
        return [f"intrinsics are not finite and positive (fx {fx}, fy {fy}, cx {cx}, cy {cy})"]
    if calib.rms_px > max_rms_px:
        out.append(f"RMS reprojection error {calib.rms_px:.3g} px exceeds {max_rms_px:g} px")
    if abs(fx / fy - 1.0) > max_aspect_error:
        out.append(
            f"fx / fy = {fx:.1f} / {fy:.1f} = {fx / fy:.3g}, not within {100 * max_aspect_error:g} % of 1 "
            "(square pixels)"
        )
    if not (0.0 <= cx <= w and 0.0 <= cy <= h):
        out.append(f"principal point ({cx:.1f}, {cy:.1f}) px lies outside the {w}x{h} image")
    return out


def object_points(pattern, square_mm: float) -> np.ndarray:
    """Board-frame inner-corner coordinates (cols*rows, 3) mm, in OpenCV's detection order."""
    cols, rows = pattern
    gx, gy = np.meshgrid(np.arange(cols), np.arange(rows))
    return np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)]).astype(np.float32) * square_mm


def _gray(image) -> np.ndarray:
    import cv2

    img = np.asarray(image)
    if img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    return img


def find_corners(image, pattern) -> tuple[np.ndarray | None, str]:
    """Inner corners (N, 2) float32 in px, or None, and the detector that found them.

    Handles both corner layouts: OpenCV 4.x returns (N, 1, 2), 5.x returns (N, 2).
    """
    import cv2

    g = _gray(image)
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    ok, c = cv2.findChessboardCorners(g, tuple(pattern), flags=flags)
    if ok and c is not None:
        c = np.ascontiguousarray(np.asarray(c, np.float32).reshape(-1, 1, 2))
        crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
        c = cv2.cornerSubPix(g, c, (5, 5), (-1, -1), crit)
        return np.asarray(c, np.float32).reshape(-1, 2), "findChessboardCorners+cornerSubPix"
    ok, c = cv2.findChessboardCornersSB(g, tuple(pattern), flags=cv2.CALIB_CB_ACCURACY)
    if ok and c is not None:
        return np.asarray(c, np.float32).reshape(-1, 2), "findChessboardCornersSB"
    return None, "none"


#: smallest side (px) of a calibration image: a chessboard's corners need some pixels each
MIN_IMAGE_PX = 32


def _read(path) -> np.ndarray:
    return read_image(path, min_px=MIN_IMAGE_PX)


def _view_rms(obj, img_pts, rvec, tvec, K, dist) -> float:
    import cv2

    proj, _ = cv2.projectPoints(obj, rvec, tvec, K, dist)
    return float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img_pts.reshape(-1, 2)) ** 2, axis=1))))


def calibrate(
    images,
    pattern=(9, 6),
    square_mm: float = 25.0,
    reference=None,
    *,
    reject_px: float = 1.0,
    reject_factor: float = 3.0,
    min_views: int = 3,
    flags: int = 0,
    names=None,
) -> Calibration:
    """Calibrate a camera from chessboard images and find the board pose in the reference view.

    Parameters
    ----------
    images : sequence of path or ndarray
        Chessboard views (BGR or greyscale), all the same size.
    pattern : (int, int)
        Inner corners (columns, rows), e.g. (9, 6).
    square_mm : float
        Square side in mm.
    reference : path, ndarray or int, optional
        The view giving the board pose: a path/array (detected anew) or an index into ``images``.
        Default: the first used view.
    reject_px, reject_factor : float
        A view is dropped when its RMS reprojection error exceeds ``max(reject_px, reject_factor *
        median)`` px (worst first, one at a time, never below ``min_views``).
    flags : int
        ``cv2.calibrateCamera`` flags (e.g. ``cv2.CALIB_FIX_ASPECT_RATIO``).
    names : sequence of str, optional
        Labels of array inputs in ``views`` and messages.

    Returns
    -------
    Calibration
        With ``problems`` filled by :func:`calibration_problems` (``hea vision calibrate`` refuses to write
        a calibration that has any, unless ``--force``).
    """
    import cv2

    pattern = (int(pattern[0]), int(pattern[1]))
    if pattern[0] < 2 or pattern[1] < 2:
        raise ParameterError("pattern", pattern, "at least 2x2 inner corners, e.g. 9x6")
    if not square_mm > 0:
        raise ParameterError("square_mm", square_mm, "> 0")
    images = list(images)
    if names is None:
        names = [str(im) if isinstance(im, (str, Path)) else f"image[{i}]" for i, im in enumerate(images)]
    obj = object_points(pattern, square_mm)
    size = None
    found = []  # (index, corners, detector)
    views = []
    for i, im in enumerate(images):
        img = _read(im) if isinstance(im, (str, Path)) else np.asarray(im)
        hw = img.shape[1], img.shape[0]
        if size is None:
            size = hw
        elif hw != size:
            raise InputError(
                f"image size {hw[0]}x{hw[1]} differs from the first image's {size[0]}x{size[1]}", file=names[i]
            )
        c, det = find_corners(img, pattern)
        views.append({"file": names[i], "found": c is not None, "detector": det, "rms_px": None, "used": False})
        if c is not None:
            found.append((i, c))
    if len(found) < min_views:
        raise InputError(
            f"pattern {pattern[0]}x{pattern[1]} found in {len(found)} of {len(images)} "
            f"images; need at least {min_views}"
        )
    used = list(range(len(found)))
    while True:
        objs = [obj] * len(used)
        pts = [found[k][1].reshape(-1, 1, 2) for k in used]
        rms, K, dist, rvecs, tvecs = cv2.calibrateCamera(objs, pts, size, None, None, flags=flags)
        errs = [_view_rms(obj, found[k][1], rvecs[j], tvecs[j], K, dist) for j, k in enumerate(used)]
        limit = max(reject_px, reject_factor * float(np.median(errs)))
        worst = int(np.argmax(errs))
        if errs[worst] <= limit or len(used) <= min_views:
            break
        v = views[found[used[worst]][0]]
        v["rms_px"] = errs[worst]
        v["rejected"] = f"RMS {errs[worst]:.3f} px > {limit:.3f} px"
        used.pop(worst)
    for j, k in enumerate(used):
        v = views[found[k][0]]
        v["used"] = True
        v["rms_px"] = errs[j]
    dist = np.asarray(dist, float).ravel()[:5]
    ref_name = None
    if reference is None:
        rvec, tvec = rvecs[0], tvecs[0]
        ref_name = views[found[used[0]][0]]["file"]
    elif isinstance(reference, (int, np.integer)):
        hit = [j for j, k in enumerate(used) if found[k][0] == int(reference)]
        if not hit:
            raise InputError(f"reference view {reference} was not used (pattern not found or rejected)")
        rvec, tvec = rvecs[hit[0]], tvecs[hit[0]]
        ref_name = names[int(reference)]
    else:
        ref_name = str(reference) if isinstance(reference, (str, Path)) else "reference"
        rimg = _read(reference) if isinstance(reference, (str, Path)) else np.asarray(reference)
        if (rimg.shape[1], rimg.shape[0]) != size:
            raise InputError(
                f"reference image size {rimg.shape[1]}x{rimg.shape[0]} differs from the "
                f"calibration images' {size[0]}x{size[1]}",
                file=ref_name,
            )
        c, _ = find_corners(rimg, pattern)
        if c is None:
            raise InputError(
                f"pattern {pattern[0]}x{pattern[1]} not found in the reference view: every "
                "inner corner must be visible there (the actuator may hide only the board's "
                "margin)",
                file=ref_name,
            )
        ok, rvec, tvec = cv2.solvePnP(obj, c.reshape(-1, 1, 2), K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            raise InputError("board pose could not be solved in the reference view", file=ref_name)
    calib = Calibration(
        size,
        K,
        dist,
        pattern,
        square_mm,
        np.ravel(rvec),
        np.ravel(tvec),
        float(rms),
        views,
        ref_name,
        f"opencv {cv2.__version__} calibrateCamera, {len(used)} of {len(images)} views used, flags={flags}",
    )
    calib.problems = calibration_problems(calib)
    return calib
