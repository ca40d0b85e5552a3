"""Calibration on OpenCV's real chessboard photographs and on rendered views of known intrinsics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hea_core.errors import DataFormatError, InputError, ParameterError
from vision.calibration import Calibration, calibrate, find_corners, load_calibration


def test_real_chessboards_match_opencv_sample(chessboard_dir):
    files = sorted(chessboard_dir.glob("left*.jpg"))
    assert len(files) == 13
    c = calibrate(files, (9, 6), 25.0)
    # OpenCV's own result for this set (README there): RMS 0.3926 px, fx = fy ~ 536, c ~ (342, 235)
    assert c.rms_px < 0.4
    assert c.fx == pytest.approx(536, rel=0.02) and c.fy == pytest.approx(536, rel=0.02)
    assert c.principal_point[0] == pytest.approx(342, abs=6)
    assert c.principal_point[1] == pytest.approx(235, abs=6)
    assert all(v["used"] for v in c.views)
    # the board is 25 mm squares seen from ~30-50 cm
    assert 200 < c.tvec_mm[2] < 600


def test_corner_layout_is_n_by_2(chessboard_dir):
    import cv2

    img = cv2.imread(str(chessboard_dir / "left01.jpg"))
    c, det = find_corners(img, (9, 6))
    assert c.shape == (54, 2) and det.startswith("findChessboardCorners")


def _views(rig):
    """Chessboard views (9x6, 25 mm) of the rig's camera from six poses; synthetic."""
    from vision.render import render_board_view
    from vision.rig import look_at_pose

    imgs = []
    for k, (ex, ey, ez) in enumerate(
        [(100, 60, -420), (40, 130, -380), (180, 10, -400), (150, 140, -450), (-20, 40, -430), (110, 90, -330)]
    ):
        rvec, tvec = look_at_pose((ex, ey, ez), (100 + 8 * k, 62 - 4 * k, 0))
        cam = Calibration(
            rig.calib.image_size, rig.calib.camera_matrix, rig.calib.dist_coeffs, (9, 6), 25.0, rvec, tvec
        )
        imgs.append(render_board_view(cam, supersample=1, blur_px=1.0, noise_dn=1.5, jpeg_quality=None, seed=k))
    return imgs


def test_rendered_views_recover_the_intrinsics(rig, tmp_path):
    imgs = _views(rig)
    c = calibrate(imgs, (9, 6), 25.0)
    K = rig.calib.camera_matrix
    assert c.rms_px < 0.5  # one ray per pixel (no anti-aliasing) keeps the test fast; 0.34 px seen
    assert c.fx == pytest.approx(K[0, 0], rel=0.01) and c.fy == pytest.approx(K[1, 1], rel=0.01)
    assert c.principal_point[0] == pytest.approx(K[0, 2], abs=4)
    assert c.principal_point[1] == pytest.approx(K[1, 2], abs=4)
    assert c.dist_coeffs[0] == pytest.approx(rig.calib.dist_coeffs[0], abs=0.03)
    # round trip through the JSON file
    p = c.save(tmp_path / "cam.json")
    d = json.loads(p.read_text())
    for key in ("image_size", "camera_matrix", "dist_coeffs", "pattern", "square_mm", "rvec", "tvec_mm", "rms_px"):
        assert key in d
    c2 = load_calibration(p)
    assert np.allclose(c2.camera_matrix, c.camera_matrix) and np.allclose(c2.tvec_mm, c.tvec_mm)


def test_bad_calibration_files(tmp_path, rig):
    p = tmp_path / "x.json"
    p.write_text("{not json")
    with pytest.raises(DataFormatError, match="x.json"):
        load_calibration(p)
    d = rig.calib.to_dict()
    del d["tvec_mm"]
    p.write_text(json.dumps(d))
    with pytest.raises(DataFormatError, match="tvec_mm"):
        load_calibration(p)
    d = rig.calib.to_dict()
    d["camera_matrix"][0][0] = -5
    p.write_text(json.dumps(d))
    with pytest.raises(DataFormatError, match="camera_matrix"):
        load_calibration(p)


def test_too_few_views_is_an_input_error(chessboard_dir):
    with pytest.raises(InputError, match="found in 1 of 1"):
        calibrate([chessboard_dir / "left01.jpg"], (9, 6), 25.0)


def test_inconsistent_view_is_rejected(rig):
    # five good views and one whose image is warped non-projectively (+-2.5 px sine waves, like a board
    # that moved or bent during the shot): no camera explains its corners, it stands out and is dropped
    import cv2

    imgs = _views(rig)
    yy, xx = np.mgrid[0:600, 0:800].astype(np.float32)
    mx = xx + 2.5 * np.sin(2 * np.pi * yy / 80.0)
    my = yy + 2.5 * np.sin(2 * np.pi * xx / 90.0)
    imgs[5] = cv2.remap(imgs[5], mx, my, cv2.INTER_LINEAR)
    c = calibrate(imgs, (9, 6), 25.0)
    used = [v["used"] for v in c.views]
    assert used[5] is False and all(used[:5])
    assert c.views[5]["rms_px"] > 1.0 and "rejected" in c.views[5]
    assert c.fx == pytest.approx(620.0, rel=0.01)


def test_a_scaled_camera_sees_each_point_at_the_scaled_pixel():
    """Calibration.scaled: pixel centres map as u' = (u + 0.5) s - 0.5 (hand-worked: u = 403.5 at s = 0.5 is
    201.5), with the distortion and the pose unchanged."""
    from vision.camera import project
    from vision.rig import synthetic_camera

    full = synthetic_camera()
    half = full.scaled(0.5)
    assert half.image_size == (400, 300)
    assert half.principal_point == (201.5, 148.0) and half.fx == 310.0
    pts = np.array([[0.0, 0.0, 0.0], [180.0, 120.0, -20.0], [350.0, 230.0, 0.0]])
    assert np.allclose(project(half, pts), (project(full, pts) + 0.5) * 0.5 - 0.5, atol=1e-9)
    with pytest.raises(ParameterError, match="scale"):
        full.scaled(0.333)
