"""Vision in the loop: layer/axis geometry worked by hand, the shape lookup, and the sensor on renders."""

import math

import numpy as np
import pytest

from hea.vision_loop import ShapeLibrary, VisionSensor, axis_centreline, axis_offset, layer_tip_y_from_axis
from hea_core.paths import data_path

L, RO = 0.17, 0.008


@pytest.mark.parametrize("theta", [0.3, 1.0, 2.0])
def test_axis_offset_of_an_arc_is_the_concentric_arc(theta):
    # layer arc of radius R = L/theta; its axis is the arc of radius R + r_o, length L + r_o theta
    s = np.linspace(0, L, 50)
    R = L / theta
    phi = s / R
    x, y = R * np.sin(phi), R * (1 - np.cos(phi))
    ax, ay = axis_offset(x, y, phi, RO)
    ex, ey = axis_centreline(theta, L, RO, n=50)
    np.testing.assert_allclose(ax, ex, atol=1e-12)
    np.testing.assert_allclose(ay, ey, atol=1e-12)
    length = np.sum(np.hypot(np.diff(ax), np.diff(ay)))
    assert length == pytest.approx(L + RO * theta, rel=1e-3)


def test_straight_tube_axis_equals_layer():
    x, y = axis_centreline(0.0, L, RO)
    assert x[-1] == pytest.approx(L) and np.all(y == 0)


@pytest.mark.parametrize("theta", [0.0, 0.7, math.pi / 2, 2.5])
def test_layer_tip_round_trip(theta):
    # hand-worked: axis tip - layer tip = r_o (sin theta, 1 - cos theta) in the axis-base frame
    R = L / theta if theta else None
    layer_y = R * (1 - math.cos(theta)) if theta else 0.0
    axis_y = axis_centreline(theta, L, RO)[1][-1]
    assert axis_y - layer_y == pytest.approx(RO * (1 - math.cos(theta)), abs=1e-12)
    assert layer_tip_y_from_axis(axis_y, theta, RO) == pytest.approx(layer_y, abs=1e-12)


@pytest.fixture(scope="module")
def library():
    return ShapeLibrary.from_design_file(data_path("design", "design.json"))


def test_shape_library_tips_match_the_design_tables(library):
    import json

    doc = json.loads(data_path("design", "design.json").read_text())
    tab = doc["payload_tables"]["0"]
    # 30 (300 kPa, 251 deg) lies past the tip-y maximum (200 kPa): its tip y (50 mm) is also reached near
    # 70 kPa, so only the angle names the shape
    for j in (0, 10, 30):
        ty, phi = tab["tip_y_m"][j], tab["angle_rad"][j]
        x, y = library.centreline(phi)
        # back from axis to layer with the shape's own tip angle
        assert layer_tip_y_from_axis(y[-1], phi, RO) == pytest.approx(ty, abs=2e-6)


def test_sensor_measures_rendered_frames(library):
    from vision.rig import synthetic_rig

    rig = synthetic_rig()
    sensor = VisionSensor(rig, L, RO, shapes=library, supersample=1, keep_every=0)
    import json

    tab = json.loads(data_path("design", "design.json").read_text())["payload_tables"]["0"]
    # 80, 100, 200 and 250 kPa (the table's 10 kPa grid): 43, 56, 139 and 191 deg; 200 kPa is the tip-y
    # maximum, the cascade's pressure ceiling. The pixel is 0.7 mm in the tube's plane (vision.rig). The
    # jumps of 83 and 52 deg between frames leave the length prior (the last delivered angle) 11.6 mm short:
    # the sensor checks the length again against the frame's own angle instead of withholding the frame.
    for j in (8, 10, 20, 25):
        state = {
            "pressure_Pa": tab["pressure_Pa"][j],
            "angle_rad": tab["angle_rad"][j],
            "tip_x_m": tab["tip_x_m"][j],
            "tip_y_m": tab["tip_y_m"][j],
        }
        y = sensor(0.1 * j, state)
        assert y is not None and abs(y - state["tip_y_m"]) < 0.6e-3
    stats = sensor.error_stats()
    assert stats["frames"] == 4 and stats["frames_measured"] == 4


def test_rig_sees_the_whole_table(library):
    """The synthetic rig's view holds the tube's silhouette for every shape of the bundled design, 0-600 kPa
    (-3 to 749 deg): the field of view is not what limits the loop (hand count: 174 px at 0 kPa)."""
    from vision.rig import synthetic_rig, view_margin_px

    rig = synthetic_rig()
    margins = [view_margin_px(rig, *library.centreline(a), library.phi[j]) for j, a in enumerate(library.phi[:, -1])]
    assert len(margins) == 61 and min(margins) > 150
    # a rig 250 mm further right loses the straight tube's end (u ~ 490 px + 250 mm * 1.4 px/mm > 800 px)
    from dataclasses import replace

    moved = replace(rig, base_mm=(rig.base_mm[0] + 250.0, rig.base_mm[1]))
    assert view_margin_px(moved, *library.centreline(library.phi[0, -1]), library.phi[0]) < 0


def test_lost_frame_gives_none(library, monkeypatch):
    import vision.measure
    from hea_core.errors import InputError
    from vision.rig import synthetic_rig

    def no_tube(*a, **k):
        raise InputError("no tube visible")

    monkeypatch.setattr(vision.measure, "measure", no_tube)
    sensor = VisionSensor(synthetic_rig(), L, RO, shapes=library, supersample=1, keep_every=0)
    assert sensor(0.0, {"pressure_Pa": 0.0, "angle_rad": 0.0, "tip_x_m": L, "tip_y_m": 0.0}) is None
    rec = sensor.frame_table().iloc[0]
    assert not rec["ok"] and "lost" in rec["flags"]


def test_shape_library_without_payload_tables_uses_the_unloaded_tables(tmp_path, library):
    import json

    doc = json.loads(data_path("design", "design.json").read_text())
    doc["payload_tables"] = {}  # used to be min() of an empty sequence: a bare ValueError
    path = tmp_path / "design.json"
    path.write_text(json.dumps(doc))
    lib = ShapeLibrary.from_design_file(path)
    assert len(lib.pressure_Pa) == len(doc["tables"]["pressure_Pa"])
    np.testing.assert_array_equal(lib.pressure_Pa, doc["tables"]["pressure_Pa"])
    # the shapes are the unloaded (self-weight) elastica on that grid, the same as the "0" payload table's
    j = 10
    x, y = lib.centreline(lib.phi[j, -1])
    ex, ey = axis_offset(lib.x[j], lib.y[j], lib.phi[j], RO)
    np.testing.assert_allclose(x, ex, atol=1e-9)
    np.testing.assert_allclose(y, ey, atol=1e-9)
    if np.array_equal(library.pressure_Pa, lib.pressure_Pa):
        assert lib.y[j, -1] == pytest.approx(library.y[j, -1], abs=1e-9)


def test_loop_targets_must_lie_on_the_rising_branch():
    from control.formats.designfile import load_actuator
    from hea.stages.loop import check_targets
    from hea_core.errors import InputError

    act = load_actuator(data_path("design", "design.json"))
    check_targets([0.0325, 0.0743, 0.12], act)  # 50, 100 and 196 kPa
    # 125 mm is above the tip-y maximum (121.8 mm at 200 kPa); -10 mm below the sagging rest (-7.4 mm)
    for bad in (0.125, -0.010):
        with pytest.raises(InputError, match=r"\[loop\].targets_mm.*between -7.4 and 121.8 mm.*200 kPa"):
            check_targets([0.03, bad], act)
