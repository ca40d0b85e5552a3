"""Segmented designs in design.json (schema hea-design/2; version-1 files still read), the CLI's
``--segments`` and ``--design``, and the FEM mesh of a segmented tube (no solve)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from actuator_design.designfile import design_document, load_design, write_design
from actuator_design.evaluate import evaluate
from actuator_design.geometry import Design, Segment
from hea.cli import main
from hea_core.designschema import check_design_document
from hea_core.errors import ValidationError

SEG = Design.from_segments([Segment(0.085, 120, "extending"), Segment(0.085, 120, "bending")])


@pytest.fixture(scope="module")
def seg_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("s") / "design.json"
    write_design(path, SEG, n_pressures=7)
    return path


def test_segmented_design_json_round_trip(seg_json):
    raw = json.loads(seg_json.read_text())
    assert raw["schema"] == "hea-design/2" and len(raw["design"]["segments"]) == 2
    assert "segmented" in raw["payload_note"]
    # the soft extending base sags under the water-filled tip half: at the operating pressure even the empty
    # tip ends below the base, so nothing can be lifted (the lift limit is 0, and it binds)
    pl, unloaded = raw["payload_limit"], raw["payload_tables"]["0"]
    k = unloaded["pressure_Pa"].index(raw["operating_pressure_Pa"])
    assert unloaded["tip_y_m"][k] < 0 and pl["lift_kg"] == 0 and pl["binding"] == "lift against gravity"
    df = load_design(seg_json)
    # the payload tables are the segmented elastica's, at the table's pressures
    from actuator_design.elastica import shapes

    tab = raw["payload_tables"]["0.01"]
    got, ok = shapes(SEG, tab["pressure_Pa"], 0.01)
    assert ok.all()
    np.testing.assert_allclose(tab["tip_y_m"], [sh.tip_y_m for sh in got], rtol=1e-9, atol=1e-12)
    assert df.design == SEG
    r = evaluate(SEG, df.tables["pressure_Pa"])
    np.testing.assert_allclose(df.tables["tip_x_m"], r.tip_x_m, rtol=1e-12)
    np.testing.assert_allclose(df.tables["angle_rad"], r.angle_rad, rtol=1e-12)
    # the drive reads it like any other: p(V) from the segments' summed volume
    from control.formats.designfile import load_actuator

    act = load_actuator(seg_json)
    assert act.pressure(float(df.tables["volume_m3"][3])) == pytest.approx(df.tables["pressure_Pa"][3], rel=1e-9)
    assert 0.01 in act.payload_tables


def test_version_1_files_still_read(tmp_path):
    """A hea-design/1 file (no segments) is the uniform tube, for the design loader and the drive alike."""
    doc = json.loads(json.dumps(design_document(Design(), n_pressures=7), default=lambda a: np.asarray(a).tolist()))
    doc["schema"] = "hea-design/1"
    del doc["design"]["segments"]
    path = tmp_path / "v1.json"
    path.write_text(json.dumps(doc))
    df = load_design(path)
    assert df.design == Design() and df.design.uniform
    assert check_design_document(doc).segments is None
    from control.formats.designfile import load_actuator

    assert load_actuator(path).length_m == pytest.approx(0.17)


def test_schema_names_every_bad_field_of_segments(seg_json, tmp_path):
    raw = json.loads(seg_json.read_text())
    raw["design"]["segments"][0]["kind"] = "twisting"
    raw["design"]["segments"][1]["length_m"] = -1
    raw["tables"]["tip_x_m"] = raw["tables"]["tip_x_m"][:-1]
    raw["tables"]["angle_rad"][2] = "x"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    with pytest.raises(ValidationError) as ei:
        load_design(bad)
    cols = {p.column for p in ei.value.problems}
    assert {"design.segments[0].kind", "design.segments[1].length_m", "tables.angle_rad"} <= cols
    text = str(ei.value)
    assert "bending" in text and "greater than 0" in text and str(bad) in text
    # segments that do not fill the length
    raw = json.loads(seg_json.read_text())
    raw["design"]["segments"][0]["length_m"] = 0.05
    with pytest.raises(ValidationError, match="sum to 0.135 m"):
        check_design_document(raw)


def test_cli_evaluate_segments_and_design_file(seg_json, capsys):
    argv = ["design", "evaluate", "--segments", "extending:85:120,bending:85:120", "--pressure-kPa", "100", "--json"]
    assert main(argv) == 0
    a = json.loads(capsys.readouterr().out)["points"][0]
    assert main(["design", "evaluate", "--design", str(seg_json), "--pressure-kPa", "100", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)["points"][0]
    r = evaluate(SEG, 1e5)
    assert a["tip_x_mm"] == pytest.approx(float(r.tip_x_m) * 1e3, rel=1e-12) and a == b
    assert a["segment_stretch"][0] > 1 and a["segment_stretch"][1] == 1


def test_cli_segments_bad_item_exit_2(capsys):
    assert main(["design", "evaluate", "--segments", "bending:85", "--json"]) == 2
    assert "--segments item 1" in capsys.readouterr().err


def test_fem_mesh_of_segments():
    """Each segment's rows from its own pitch, a node row at the boundary, the fibre only where it bends."""
    pytest.importorskip("felupe")  # the FEM is the optional extra hea-toolkit[fem]
    from actuator_design.fem.mesh import tube_mesh

    d = Design.from_segments([Segment(0.05, 10, "bending"), Segment(0.12, 240, "extending")])
    tm = tube_mesh(d, "coarse")
    x = np.asarray(tm.mesh.points)[tm.layer, 0]
    assert np.any(np.isclose(x, 0.05, atol=1e-9))
    # 10 discrete rings at (k + 1/2) 5 mm, then the lumped rows of the second segment
    np.testing.assert_allclose(tm.ring_x[:10], (np.arange(10) + 0.5) * 0.005, atol=1e-12)
    assert tm.turns_per_row.sum() == pytest.approx(250)
    mids = 0.5 * (x[:-1] + x[1:])
    assert np.array_equal(tm.layer_fiber, mids < 0.05)


def test_bent_segmented_meshes_follow_the_segments(tmp_path):
    """segment_shape ends at evaluate's tip; the bent wall stays watertight and keeps its volume; the hoop
    yarn is one helix per segment and the layer fiber covers the bending segment only."""
    from actuator_design import meshes

    theta, shape = meshes.bent_by(SEG, 2e5)
    assert theta is None
    r = evaluate(SEG, 2e5)
    assert (shape.tip_x_m, shape.tip_y_m) == pytest.approx((float(r.tip_x_m), float(r.tip_y_m)), abs=1e-9)
    checks = meshes.check_meshes(SEG, shape=shape)
    assert checks["ok"] and abs(checks["bent_wall_volume_change"]) < 0.01
    parts = meshes.actuator_meshes(SEG)
    assert parts["hoop_fiber"].body_count == 2
    lx = parts["layer_fiber"].bounds[:, 0]
    assert lx[0] == pytest.approx(0.085, abs=1e-9) and lx[1] == pytest.approx(0.17, abs=1e-9)
    [stl, *_] = meshes.export(meshes.actuator_meshes(SEG, shape=shape), tmp_path / "seg.stl")
    assert meshes.reload_checks([stl])[str(stl)]["watertight"]


def test_drive_has_no_elastica_for_a_segmented_tube(seg_json):
    """The payload elastica is of the uniform tube: the drive of a segmented file has no payload model."""
    from control.formats.designfile import load_actuator

    assert load_actuator(seg_json).payload_model is None
