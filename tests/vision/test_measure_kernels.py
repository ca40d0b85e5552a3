"""The compiled kernels of vision.plane (vision.measure's geometry) agree with OpenCV, numpy and hand-worked arcs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vision import camera
from vision.plane import arc_param, arc_point, backproject, camera_vector, free_curve, project_points


@pytest.fixture(params=["rig", "strong"])
def calib(request, rig):
    if request.param == "rig":
        return rig.calib
    # every coefficient non-zero and a stronger distortion than the rig's
    return dataclasses.replace(rig.calib, dist_coeffs=np.array([-0.21, 0.11, 1.5e-3, -1.1e-3, -0.03]))


def _board_points(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-40, 400, n), rng.uniform(-30, 280, n), rng.uniform(-40, 0, n)])


def test_projection_matches_opencv(calib):
    P = _board_points(400, 1)
    np.testing.assert_allclose(project_points(camera_vector(calib), P), camera.project(calib, P), atol=1e-9)


def test_backprojection_matches_opencv_and_round_trips(calib):
    cam = camera_vector(calib)
    rng = np.random.default_rng(2)
    px = np.column_stack([rng.uniform(20, 780, 300), rng.uniform(20, 580, 300)])
    Q = backproject(cam, px, -20.0)
    np.testing.assert_allclose(Q, camera.backproject_to_plane(calib, px, -20.0), atol=1e-9)
    np.testing.assert_allclose(project_points(cam, np.column_stack([Q, np.full(len(Q), -20.0)])), px, atol=1e-8)


@pytest.mark.parametrize("kappa", [0.0, 1e-12, 1 / 80.0, -1 / 35.0])
def test_arc_points_and_their_arc_length(kappa):
    # from (10, 5) heading 30 deg: a circle of radius 1/kappa about the point 1/kappa to the left
    a = math.radians(30.0)
    t = (math.cos(a), math.sin(a))
    s = np.linspace(-5.0, 60.0, 27)
    P = np.array([arc_point(10.0, 5.0, t[0], t[1], kappa, v) for v in s])
    if abs(kappa) < 1e-9:
        np.testing.assert_allclose(P, np.column_stack([10 + s * t[0], 5 + s * t[1]]), atol=1e-9)
    else:
        R = 1 / kappa
        centre = np.array([10.0 - R * t[1], 5.0 + R * t[0]])
        np.testing.assert_allclose(np.hypot(*(P - centre).T), abs(R), rtol=1e-12)
        # the chord from the start subtends the angle kappa s
        np.testing.assert_allclose(
            np.linalg.norm(P - [10.0, 5.0], axis=1), np.abs(2 * R * np.sin(kappa * s / 2)), atol=1e-9
        )
    np.testing.assert_allclose(arc_param(10.0, 5.0, t[0], t[1], kappa, P), s, atol=1e-9)


def _free_curve_numpy(base, Q, tip, A):
    # the same free curve with numpy's polyfit / polyval / unwrap
    F = np.vstack([base, Q, tip])
    ch = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(F, axis=0), axis=1))])
    deg, scale = min(5, len(F) - 2), ch[-1]
    dfx = np.polyder(np.polyfit(ch / scale, F[:, 0], deg))
    dfy = np.polyder(np.polyfit(ch / scale, F[:, 1], deg))
    tt = np.linspace(0.0, 1.0, 121)
    sp = np.hypot(np.polyval(dfx, tt), np.polyval(dfy, tt)) / scale
    phi = np.unwrap(np.arctan2(np.polyval(dfy, tt), np.polyval(dfx, tt)))
    w0 = (phi[0] - A + np.pi) % (2 * np.pi) - np.pi
    return (
        np.sum((sp[1:] + sp[:-1]) / 2 * np.diff(tt)) * scale,
        phi[-1] - phi[0] + w0,
        np.polyval(dfx, 1.0),
        np.polyval(dfy, 1.0),
    )


@pytest.mark.parametrize("turn_deg", [0.0, 60.0, 200.0, -120.0])
def test_free_curve_of_an_exact_arc(turn_deg):
    # 170 mm arc from the clamp (70, 50) along +x; 200 deg needs the unwrapped tangent
    L, A = 170.0, 0.0
    k = math.radians(turn_deg) / L
    s = np.linspace(12.0, 160.0, 40)
    P = np.array([arc_point(70.0, 50.0, 1.0, 0.0, k, v) for v in s])
    tip = arc_point(70.0, 50.0, 1.0, 0.0, k, L)
    got = free_curve(70.0, 50.0, P, tip[0], tip[1], A)
    np.testing.assert_allclose(got, _free_curve_numpy([70.0, 50.0], P, tip, A), rtol=1e-9, atol=1e-9)
    arc, turn, dx, dy = got
    # a degree-5 curve in chord length: 0.16 mm short at 200 deg, its end tangent up to ~0.1 deg off (the
    # reported angle comes from the circle; the free curve's turn only picks the branch)
    assert arc == pytest.approx(L, abs=0.2)
    assert math.degrees(turn) == pytest.approx(turn_deg, abs=0.5)
    th = math.radians(turn_deg)
    assert math.atan2(dy, dx) == pytest.approx(math.atan2(math.sin(th), math.cos(th)), abs=0.01)
