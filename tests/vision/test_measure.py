"""Measurement recovers the rendered ground truth (straight, gently and strongly bent tubes)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hea_core.errors import InputError
from vision.measure import NoTubeError, measure
from vision.rig import render_angle


def _err(m, tr):
    return math.hypot(m.tip_x_mm - tr["tip_x_mm"], m.tip_y_mm - tr["tip_y_mm"]), m.angle_deg - tr["angle_deg"]


@pytest.mark.parametrize("angle_deg", [0.0, 45.0, 150.0])
def test_without_compression_within_the_goals(rig, scene, angle_deg):
    # 2 DN noise, blur 0.8 px, no JPEG: vision's accuracy goals (tip <= 0.15 mm RMS, angle <= 0.3 deg) hold
    # per frame with margin to spare for these three shapes (measured: 0.05-0.15 mm, <= 0.2 deg)
    img, tr = render_angle(rig, math.radians(angle_deg), scene, seed=11, noise_dn=2.0, jpeg_quality=None)
    m = measure(img, rig.calib, **rig.measure_kwargs())
    tip, ang = _err(m, tr)
    assert m.ok and not m.flags
    assert tip < 0.2
    assert abs(ang) < 0.3
    assert m.curvature_1_per_m == pytest.approx(tr["curvature_1_per_m"], abs=0.08)
    assert m.arc_length_mm == pytest.approx(170.0, abs=1.0)


@pytest.mark.parametrize("angle_deg", [0.0, 45.0, 150.0])
def test_with_jpeg_close_to_the_goals(rig, scene, angle_deg):
    # JPEG at quality 92 (4:2:0 chroma): bench over 111 frames 0.13 mm RMS tip (max 0.30), 0.17 deg RMS
    # (max 0.34); per frame we ask for better than 0.4 mm and 0.5 deg
    img, tr = render_angle(rig, math.radians(angle_deg), scene, seed=12)
    m = measure(img, rig.calib, **rig.measure_kwargs())
    tip, ang = _err(m, tr)
    assert m.ok
    assert tip < 0.4
    assert abs(ang) < 0.5


def test_signs_follow_the_bending_side(rig, scene):
    img, tr = render_angle(rig, math.radians(-40.0), scene, seed=2, jpeg_quality=None)
    m = measure(img, rig.calib, **rig.measure_kwargs())
    assert tr["angle_deg"] == pytest.approx(-40.0)
    assert m.angle_deg == pytest.approx(-40.0, abs=0.3)
    assert m.curvature_1_per_m < 0


def test_background_difference_mode(rig, scene):
    from vision.render import _finish

    img, tr = render_angle(rig, math.radians(80.0), scene, seed=5, jpeg_quality=None)
    bg = _finish(np.repeat(scene.bg[:, :, None], 3, axis=2) * 255.0, 0.8, 2.0, None, 99)
    m = measure(img, rig.calib, background=bg, **rig.measure_kwargs())
    tip, ang = _err(m, tr)
    assert m.ok and tip < 0.5 and abs(ang) < 0.6


def test_no_tube_and_wrong_size(rig, scene):
    img, _ = render_angle(rig, 0.3, scene, seed=1)
    kw = rig.measure_kwargs()
    with pytest.raises(NoTubeError, match="no tube at the clamp"):
        measure(img, rig.calib, **{**kw, "base_mm": (300.0, 250.0)})
    blank = np.full_like(img, 128)
    with pytest.raises(NoTubeError, match="no tube visible"):
        measure(blank, rig.calib, **kw)
    with pytest.raises(InputError, match="calibration is for 800x600"):
        measure(img[:300], rig.calib, **kw)


def test_tube_leaving_the_image_is_flagged(rig, scene):
    from vision.rig import Rig

    # the clamp near the right border: the straight tube runs out of the frame
    r2 = Rig(rig.calib, (300.0, 50.0), 0.0, 20.0)
    img, _ = render_angle(r2, 0.0, scene, seed=1)
    m = measure(img, rig.calib, **r2.measure_kwargs())
    assert not m.ok and ("left_image" in m.flags or "tip_near_border" in m.flags)
    assert m.tip_x_mm is None or "tip_near_border" in m.flags


def test_too_little_tube_is_an_error(rig, scene):
    from vision.rig import Rig

    # a 12 mm stub: the march starts 12 mm from the clamp and finds next to nothing
    r2 = Rig(rig.calib, rig.base_mm, 0.0, 20.0, length_mm=20.0)
    img, _ = render_angle(r2, 0.0, scene, seed=1)
    with pytest.raises(NoTubeError, match="too little of the tube"):
        measure(img, rig.calib, **r2.measure_kwargs())
