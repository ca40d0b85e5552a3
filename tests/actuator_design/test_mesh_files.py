"""`hea design mesh` writes what it claims: every file read back from disk is one watertight solid (STL,
OBJ, PLY: one body a file), and a GLB holds the bodies as separate named nodes."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from actuator_design.geometry import Design
from actuator_design.meshes import actuator_meshes, export, reload_checks
from hea.cli import main

BODIES = ("tube", "hoop_fiber", "layer_fiber")


def _mesh(capsys, out, *extra):
    rc = main(["design", "mesh", "--out", str(out), "--json", *extra])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return json.loads(cap.out)


@pytest.mark.parametrize("ext", ["stl", "ply"])
def test_each_written_file_reloads_as_one_watertight_solid(tmp_path, capsys, ext):
    doc = _mesh(capsys, tmp_path / f"actuator.{ext}", "--pressure-kPa", "200", "--mould")
    assert doc["unit"] == "mm"
    names = [p.split("/")[-1] for p in doc["written"]]
    assert names[:3] == [f"actuator.{ext}", f"actuator_hoop_fiber.{ext}", f"actuator_layer_fiber.{ext}"]
    assert {f"actuator_{m}.{ext}" for m in ("mould_top", "mould_bottom", "core")} <= set(names)
    assert doc["checks"]["ok"] and doc["checks"]["files_watertight"]
    for p in doc["written"]:  # read back here, independently of the command's own check
        m = trimesh.load(p, force="mesh")
        assert m.is_watertight and m.is_winding_consistent and m.volume > 0, p
        assert m.body_count == 1, p


def test_glb_scene_has_the_bodies_as_separate_nodes(tmp_path, capsys):
    doc = _mesh(capsys, tmp_path / "actuator.glb", "--pressure-kPa", "150")
    assert [p.split("/")[-1] for p in doc["written"]] == ["actuator.glb"]
    scene = trimesh.load(tmp_path / "actuator.glb")
    assert isinstance(scene, trimesh.Scene)
    assert sorted(scene.graph.nodes_geometry) == sorted(BODIES)
    for name in BODIES:
        g = scene.geometry[name]
        assert g.is_watertight and g.volume > 0, name


def test_written_tube_keeps_its_volume(tmp_path):
    """The file holds the model's solid: pi (r_o^2 (L + cap) - r_i^2 L) within the 96-gon's 0.07 %."""
    d = Design()
    [path, *_] = export(actuator_meshes(d), tmp_path / "a.stl")
    exact = np.pi * (d.r_out_m**2 * (d.length_m + d.cap_length_m) - d.r_in_m**2 * d.length_m)
    vol = reload_checks([path])[str(path)]["volume_m3"]
    assert vol == pytest.approx(exact, rel=2e-3)


def test_the_old_single_file_was_not_watertight_on_disk(tmp_path):
    """Why one body a file: the three bodies concatenated into one STL share edges once a reader merges
    coincident vertices (170 edges on four faces for the paper's design), so the file is not a solid."""
    parts = actuator_meshes(Design())
    p = tmp_path / "joined.stl"
    p.write_bytes(trimesh.util.concatenate(list(parts.values())).export(file_type="stl"))
    assert not trimesh.load(p).is_watertight
    assert reload_checks([p])[str(p)]["watertight"] is False


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["sweep", "--turns", "0:40:20", "--out", "s.xlsx"], "--out: unsupported format '.xlsx'"),
        (["sweep", "--turns", "0:40:20", "--out", "s.csv", "--figure", "f.xyz"], "--figure: unsupported format"),
        (["choose", "missing.parquet", "--out", "d.txt"], "expected one of .json"),
        (["mesh", "--out", "a.step"], "expected one of .stl, .obj, .ply, .glb"),
    ],
)
def test_unsupported_outputs_are_named_before_any_work(tmp_path, monkeypatch, capsys, argv, needle):
    monkeypatch.chdir(tmp_path)
    assert main(["design", *argv]) == 2
    assert needle in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_print_files_are_in_millimetres_and_glb_in_metres(tmp_path):
    """A slicer reads STL as millimetres: the straight paper tube is 171.5 x 16 x 16 mm on disk (170 mm plus
    the 1.5 mm cap, 2 r_o = 16 mm; the 96-gon's extent is exact at its vertices), OBJ and PLY too, each with
    the unit in its header; the GLB is 0.1715 m long. The checks read every file back in SI."""
    tube = {"tube": actuator_meshes(Design())["tube"]}
    files = {ext: export(tube, tmp_path / f"a.{ext}")[0] for ext in ("stl", "obj", "ply", "glb")}
    for ext in ("stl", "obj", "ply"):
        np.testing.assert_allclose(trimesh.load(files[ext], force="mesh").extents, [171.5, 16.0, 16.0], rtol=1e-6)
    assert files["stl"].read_bytes()[:80].rstrip().endswith(b"units: mm")
    assert "units: mm" in files["obj"].read_text()[:200]
    assert b"comment hea-toolkit actuator_design.meshes tube, units: mm" in files["ply"].read_bytes()[:300]
    assert trimesh.load(files["glb"]).geometry["tube"].extents[0] == pytest.approx(0.1715, rel=1e-6)
    back = reload_checks(files.values())
    for ext, f in files.items():
        assert back[str(f)]["unit"] == ("m" if ext == "glb" else "mm")
        np.testing.assert_allclose(back[str(f)]["extents_m"], [0.1715, 0.016, 0.016], rtol=1e-6)
