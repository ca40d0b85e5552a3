"""vision.camera: back-projection to a plane refuses rays that never meet it in front of the camera."""

from __future__ import annotations

import numpy as np
import pytest

from hea_core.errors import ParameterError
from vision.calibration import Calibration
from vision.camera import backproject_to_plane, project
from vision.rig import look_at_pose


def _camera(eye, target):
    rvec, tvec = look_at_pose(eye, target)
    K = [[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]
    return Calibration((640, 480), K, [0.0] * 5, (9, 6), 25.0, rvec, tvec, source="synthetic test camera")


def test_round_trip_on_a_plane_in_front():
    cam = _camera((50.0, 40.0, -400.0), (60.0, 50.0, 0.0))
    P = np.array([[0.0, 0.0, -20.0], [120.0, 80.0, -20.0], [-30.0, 90.0, -20.0]])
    np.testing.assert_allclose(backproject_to_plane(cam, project(cam, P), -20.0), P[:, :2], atol=1e-9)


def test_ray_parallel_to_the_plane_is_a_clear_error():
    # the optical axis runs along +x in the plane z = -100: the principal point's ray never meets z = -20
    cam = _camera((0.0, 0.0, -100.0), (100.0, 0.0, -100.0))
    with pytest.raises(ParameterError, match=r"px\[1\].*runs parallel to it"):
        backproject_to_plane(cam, [[300.0, 240.0], [320.0, 240.0]], -20.0)


def test_plane_behind_the_camera_is_a_clear_error():
    cam = _camera((0.0, 0.0, -100.0), (100.0, 0.0, -100.0))
    # left of the principal point the rays climb toward z = -20, right of it they go away from it
    assert backproject_to_plane(cam, [[300.0, 240.0]], -20.0).shape == (1, 2)
    with pytest.raises(ParameterError, match=r"px\[0\].*behind the camera.*1 of 1 pixels"):
        backproject_to_plane(cam, [[340.0, 240.0]], -20.0)
