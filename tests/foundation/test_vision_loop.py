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
    for j in (0, 10, 30):
        ty = tab["tip_y_m"][j]
        x, y = library.centreline(ty)
        # back from axis to layer with the shape's own tip angle
        phi = tab["angle_rad"][j]
        assert layer_tip_y_from_axis(y[-1], phi, RO) == pytest.approx(ty, abs=2e-6)


def test_sensor_measures_rendered_frames(library):
    from vision.rig import synthetic_rig

    rig = synthetic_rig()
    sensor = VisionSensor(rig, L, RO, shapes=library, supersample=1, keep_every=0)
    import json

    tab = json.loads(data_path("design", "design.json").read_text())["payload_tables"]["0"]
    # 80 and 100 kPa (the table's 10 kPa grid): 48 and 60 deg, inside the synthetic rig's view (at 200 kPa
    # the FEM-corrected paper tube bends 141 deg and curls out of it)
    for j in (8, 10):
        state = {
            "pressure_Pa": tab["pressure_Pa"][j],
            "angle_rad": tab["angle_rad"][j],
            "tip_x_m": tab["tip_x_m"][j],
            "tip_y_m": tab["tip_y_m"][j],
        }
        y = sensor(0.1 * j, state)
        assert y is not None and abs(y - state["tip_y_m"]) < 0.6e-3
    stats = sensor.error_stats()
    assert stats["frames"] == 2 and stats["frames_measured"] == 2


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
    x, y = lib.centreline(lib.y[j, -1])
    ex, ey = axis_offset(lib.x[j], lib.y[j], lib.phi[j], RO)
    np.testing.assert_allclose(x, ex, atol=1e-9)
    np.testing.assert_allclose(y, ey, atol=1e-9)
    if np.array_equal(library.pressure_Pa, lib.pressure_Pa):
        assert lib.y[j, -1] == pytest.approx(library.y[j, -1], abs=1e-9)
