"""Pinhole camera with OpenCV's distortion model, and the board frame.

Model (OpenCV's, Zhang 2000; Brown-Conrady distortion)::

    X_cam = R(rvec) X_board + tvec              (board -> camera, millimetres)
    x' = X/Z, y' = Y/Z,  r^2 = x'^2 + y'^2
    x'' = x'(1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x'y' + p2 (r^2 + 2x'^2)
    y'' = y'(1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2y'^2) + 2 p2 x'y'
    u = fx x'' + cx,  v = fy y'' + cy            (pixels, pixel centres at integers)

Board frame: OpenCV's object-point convention, origin at the first inner corner, x along the pattern's
columns, y along its rows, z into the board (away from the camera). A point in front of the board, toward
the camera, has z < 0; the actuator's axis lies in the plane z = -D.

The board frame is in millimetres because the CLI and the interfaces (``base_mm``, ``tip_x_mm``) are;
names carry the unit.
"""

from __future__ import annotations

import numpy as np

from hea_core.errors import ParameterError

#: undistortion criteria: the default 5 iterations leave ~1e-4 px residuals at the corners with k1 ~ -0.1;
#: 40 iterations bring them far below the measurement's noise.
_UNDISTORT_CRITERIA = (3, 40, 1e-12)  # cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS


def rotation(rvec) -> np.ndarray:
    """Rotation matrix of a Rodrigues vector (board -> camera)."""
    import cv2

    R, _ = cv2.Rodrigues(np.asarray(rvec, dtype=float).reshape(3, 1))
    return R


def project(calib, pts_board_mm) -> np.ndarray:
    """Pixel coordinates (N, 2) of board-frame points (N, 3) in mm, with distortion."""
    import cv2

    p = np.asarray(pts_board_mm, dtype=float).reshape(-1, 3)
    uv, _ = cv2.projectPoints(
        p,
        np.asarray(calib.rvec, float),
        np.asarray(calib.tvec_mm, float),
        np.asarray(calib.camera_matrix, float),
        np.asarray(calib.dist_coeffs, float),
    )
    return uv.reshape(-1, 2)


def normalized_rays(calib, px) -> np.ndarray:
    """Undistorted normalised image coordinates (x', y') (N, 2) of pixels (N, 2)."""
    import cv2

    p = np.ascontiguousarray(np.asarray(px, dtype=np.float64).reshape(-1, 1, 2))
    if p.shape[0] == 0:
        return np.zeros((0, 2))
    out = cv2.undistortPoints(
        p, np.asarray(calib.camera_matrix, float), np.asarray(calib.dist_coeffs, float), criteria=_UNDISTORT_CRITERIA
    )
    return out.reshape(-1, 2)


def backproject_to_plane(calib, px, z_mm: float) -> np.ndarray:
    """Board (x, y) in mm (N, 2) where the viewing rays of pixels ``px`` meet the plane z = ``z_mm``.

    The ray X_cam = lam * (x', y', 1) is mapped to the board frame, X_b = R^T (X_cam - t), and ``lam``
    is chosen so that its z equals ``z_mm`` (use ``z_mm = -D`` for the actuator's plane).

    Raises
    ------
    ParameterError
        A pixel whose ray runs parallel to the plane (|d_z| < 1e-9 |d|: it meets it nowhere, or
        farther than a billion times the camera's distance from it), or meets it behind the camera
        (lam <= 0); the error names the first such pixel.
    """
    p = np.asarray(px, dtype=float).reshape(-1, 2)
    xy = normalized_rays(calib, p)
    R = rotation(calib.rvec)
    t = np.asarray(calib.tvec_mm, float).reshape(3)
    d = np.column_stack([xy, np.ones(len(xy))]) @ R  # rows: R^T d
    o = -(R.T @ t)  # camera centre in the board frame
    parallel = np.abs(d[:, 2]) < 1e-9 * np.linalg.norm(d, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = (z_mm - o[2]) / d[:, 2]
    for bad, why in ((parallel, "runs parallel to it"), (~parallel & ~(lam > 0), "meets it behind the camera")):
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ParameterError(
                f"px[{i}]",
                (float(p[i, 0]), float(p[i, 1])),
                f"a pixel whose viewing ray meets the plane z = {z_mm:g} mm in front of the camera "
                f"(its ray {why}; {int(bad.sum())} of {len(p)} pixels)",
            )
    return o[:2] + lam[:, None] * d[:, :2]


def camera_centre(calib) -> np.ndarray:
    """Camera centre in the board frame (mm)."""
    R = rotation(calib.rvec)
    return -(R.T @ np.asarray(calib.tvec_mm, float).reshape(3))
