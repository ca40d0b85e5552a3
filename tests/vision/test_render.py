"""Renderer: ground truth against hand-worked geometry, determinism, the true perspective silhouette."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from hea_core.errors import ParameterError
from vision import camera
from vision.rig import base_to_board, render_angle


def test_truth_of_a_constant_curvature_arc(rig, scene):
    # theta = 90 deg over L = 170 mm: R = 2L/pi = 108.225 mm, tip (R, R) from the clamp in the base frame
    img, tr = render_angle(rig, math.pi / 2, scene, seed=0)
    R = 2 * 170 / math.pi
    assert tr["tip_x_mm"] == pytest.approx(70 + R, abs=1e-6)
    assert tr["tip_y_mm"] == pytest.approx(50 + R, abs=1e-6)
    assert tr["angle_deg"] == pytest.approx(90.0, abs=1e-9)
    assert tr["curvature_1_per_m"] == pytest.approx(1e3 / R, rel=1e-4)
    assert tr["synthetic"] is True
    assert img.shape == (600, 800, 3) and img.dtype == np.uint8
    assert tr["tip_px"] == pytest.approx(camera.project(rig.calib, [[70 + R, 50 + R, -20]])[0].tolist())


def test_base_to_board():
    from vision.rig import Rig

    r = Rig(None, (10.0, 20.0), 90.0, 20.0)
    # axis along board +y: base x -> board +y, base y (bending side) -> board -x
    assert base_to_board(0.1, 0.0, r) == pytest.approx((10.0, 120.0))
    assert base_to_board(0.0, 0.05, r) == pytest.approx((-40.0, 20.0))


def test_same_seed_same_image_other_seed_other_noise(rig, scene):
    a, _ = render_angle(rig, 0.5, scene, seed=3)
    b, _ = render_angle(rig, 0.5, scene, seed=3)
    c, _ = render_angle(rig, 0.5, scene, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_straight_tube_silhouette_is_the_true_perspective_one(rig, scene):
    # Noise-free, unblurred, flat-lit red tube on black: each column's coverage gives its silhouette edges;
    # they must agree with the rays tangent to the cylinder (distance from the axis line = r).
    from dataclasses import replace

    from vision.render import Lighting, Scene

    cal = rig.calib
    # render only the window the columns below look at: the same camera with the principal point moved
    # by the window's corner maps every window pixel to the same ray (16 rays per pixel over the whole
    # frame took ~12 s)
    x0, y0 = 280, int(camera.project(cal, [[70 + 40 / 1.4, 50, -20]])[0][1]) - 60
    K = np.array(cal.camera_matrix, float)
    K[0, 2] -= x0
    K[1, 2] -= y0
    win = replace(cal, image_size=(200, 120), camera_matrix=K)
    sc = Scene(
        win, 4, board_white=0.0, board_black=0.0, wall=0.0, lighting=Lighting(ambient=1.0, diffuse=0.0, specular=0.0)
    )
    img, _ = render_angle(
        replace(rig, calib=win), 0.0, sc, noise_dn=0, blur_px=0, jpeg_quality=None, color_bgr=(0, 0, 255)
    )
    R = camera.rotation(cal.rvec)
    o = camera.camera_centre(cal)
    a = np.array([0.0, 50.0, -20.0])
    e = np.array([1.0, 0.0, 0.0])

    def dist(x, y):
        xy = camera.normalized_rays(cal, [[x, y]])[0]
        d = R.T @ np.array([xy[0], xy[1], 1.0])
        c = np.cross(d, e)
        return abs((o - a) @ c) / np.linalg.norm(c) - 8.0

    errs = []
    for x in range(300, 460, 20):
        v0 = camera.project(cal, [[70 + (x - 260) / 1.4, 50, -20]])[0][1]
        top = brentq(lambda y, x=x: dist(x, y), v0 - 20, v0)
        bot = brentq(lambda y, x=x: dist(x, y), v0, v0 + 20)
        cov = img[:, x - x0, 2].astype(float) / 255.0
        assert cov[0] == 0 and cov[-1] == 0  # the window holds the whole section
        i0 = y0 + int(np.argmax(cov > 0))
        i1 = y0 + len(cov) - 1 - int(np.argmax(cov[::-1] > 0))
        errs += [i0 + 0.5 - cov[i0 - y0] - top, i1 - 0.5 + cov[i1 - y0] - bot]
    # 16 rays per pixel: coverage is known to about 1/16 px; the tube is ~22 px thick
    assert np.max(np.abs(errs)) < 0.15
    assert abs(np.mean(errs)) < 0.03


def test_render_tube_is_the_scene_render_with_a_given_scene(rig, scene):
    from vision.render import render_tube

    P, T = rig.arc_centreline(0.7)
    a, ta = render_tube(rig.calib, P, 8.0, scene=scene, tangents=T, seed=5)
    b, tb = scene.render(P, 8.0, tangents=T, seed=5)
    assert np.array_equal(a, b) and ta == tb


def test_tube_behind_the_board_is_refused(rig, scene):
    P, T = rig.arc_centreline(0.0)
    P[:, 2] = -5.0
    with pytest.raises(ParameterError, match="in front of the board"):
        scene.render(P, 8.0, tangents=T)


@pytest.mark.parametrize("seed", [-1, 2.5, "3", True, None])
def test_a_bad_seed_is_a_parameter_error_naming_it(rig, scene, seed):
    from vision.render import render_board_view

    P, T = rig.arc_centreline(0.3)
    with pytest.raises(ParameterError, match=r"parameter seed=.*: expected an integer >= 0"):
        scene.render(P, 8.0, tangents=T, seed=seed)
    with pytest.raises(ParameterError, match=r"parameter seed=.*: expected an integer >= 0"):
        render_board_view(rig.calib, seed=seed)
    # numpy's own integers are seeds too
    img, _ = scene.render(P, 8.0, tangents=T, seed=np.int64(4))
    assert np.array_equal(img, scene.render(P, 8.0, tangents=T, seed=4)[0])


def test_board_to_base_inverts_base_to_board():
    from vision.rig import Rig, board_to_base

    r = Rig(None, (12.0, -7.0), 33.0, 20.0)
    x, y = base_to_board(np.array([0.1, 0.02]), np.array([0.05, -0.01]), r)
    xb, yb = board_to_base(x, y, r)
    assert xb == pytest.approx([0.1, 0.02]) and yb == pytest.approx([0.05, -0.01])


def test_sensor_in_the_loop_returns_the_tip_y(rig, scene):
    from vision.rig import make_sensor

    sensor = make_sensor(rig, scene, seed=7)
    th = 1.0
    L = 0.17
    y_true = L * (1 - math.cos(th)) / th  # constant curvature: y = (1 - cos theta) / kappa
    y = sensor(0.5, {"angle_rad": th, "pressure_Pa": 0.0, "tip_x_m": 0.0, "tip_y_m": y_true})
    assert y == pytest.approx(y_true, abs=0.5e-3)


def test_render_any_centreline_in_the_base_frame(rig, scene):
    # a centreline given as points in the base frame (as actuator_design or control would give it)
    from vision.measure import measure
    from vision.rig import render_centreline

    L, th = 0.17, 1.2
    s = np.linspace(0, L, 41)
    k = th / L
    img, tr = render_centreline(rig, np.sin(k * s) / k, (1 - np.cos(k * s)) / k, scene, seed=4, jpeg_quality=None)
    assert tr["angle_deg"] == pytest.approx(math.degrees(th), abs=0.01)
    x_tip, y_tip = base_to_board(np.sin(th) / k, (1 - np.cos(th)) / k, rig)
    assert (tr["tip_x_mm"], tr["tip_y_mm"]) == pytest.approx((x_tip, y_tip), abs=1e-9)
    m = measure(img, rig.calib, **rig.measure_kwargs())
    assert math.hypot(m.tip_x_mm - x_tip, m.tip_y_mm - y_tip) < 0.3
