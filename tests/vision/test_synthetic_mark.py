"""Rendered images say "synthetic" inside the file (PNG text chunks, a JPEG comment), as their truth JSON does."""

from __future__ import annotations

import io
import json

import pytest
from PIL import Image

from hea.cli import main


@pytest.mark.parametrize("suffix", [".png", ".jpg"])
def test_rendered_image_carries_generator_and_parameters(tmp_path, suffix):
    out, truth = tmp_path / f"r{suffix}", tmp_path / "t.json"
    args = ["vision", "render", "--angle-deg", "25", "--seed", "7", "--supersample", "1"]
    assert main([*args, "--out", str(out), "--truth", str(truth)]) == 0
    pil = Image.open(io.BytesIO(out.read_bytes()))
    if suffix == ".png":
        assert pil.text["Source"] == "synthetic"
        doc = json.loads(pil.text["Comment"])
    else:
        doc = json.loads(pil.info["comment"])
    t = json.loads(truth.read_text())
    assert doc["synthetic"] is True and t["synthetic"] is True
    assert doc["generator"] == t["generator"] and "vision.render" in doc["generator"]
    assert doc["seed"] == 7 and doc["angle_deg"] == 25.0 and doc["supersample"] == 1
    assert doc["options"] == t["options"] and doc["radius_mm"] == 8.0


def test_measurement_overlay_of_any_image_is_not_marked(tmp_path, calib_file, rig, scene):
    import cv2

    from vision.rig import render_angle

    img, _ = render_angle(rig, 0.5, scene, seed=1)
    src, ov = tmp_path / "f.png", tmp_path / "ov.png"
    cv2.imwrite(str(src), img)
    args = ["--calib", str(calib_file), "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]
    assert main(["vision", "measure", str(src), *args, "--overlay", str(ov)]) == 0
    assert "Source" not in Image.open(ov).text
