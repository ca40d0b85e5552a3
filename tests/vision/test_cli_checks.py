"""No silent garbage from the vision CLI: a calibration that fails its checks is refused (or written only
with --force, loudly), bending angles outside the tube's geometry are refused, and unsupported output
formats are named before any work is done. Video: an MP4 and an AVI written by OpenCV from rendered frames
are measured end to end (per-frame table)."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pandas as pd
import pytest

from hea.cli import main
from vision.calibration import Calibration, calibration_problems, load_calibration
from vision.rig import check_bend_angle, max_bend_angle_rad, render_angle

# OpenCV's 9x6 sample photographs in which a 7x5 sub-grid is also found (6 of the 13); the first three
SEVEN_BY_FIVE = ("left03.jpg", "left06.jpg", "left07.jpg", "left08.jpg", "left12.jpg", "left15.jpg")
SUBSET = SEVEN_BY_FIVE[:3]


def test_render_negative_seed_is_exit_2_naming_the_option(tmp_path, capsys):
    out = tmp_path / "f.png"
    rc = main(["vision", "render", "--angle-deg", "30", "--seed", "-1", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists() and list(tmp_path.iterdir()) == []
    assert err == "hea vision: error: parameter --seed=-1: expected an integer >= 0 (the noise generator's seed)\n"


def test_wrong_pattern_on_real_photos_is_refused_with_its_numbers(chessboard_dir, tmp_path, capsys):
    """The reported case: 7x5 on the 9x6 photos fitted rms 10.6 px, fx 8920 vs fy 3214, cx < 0, exit 0."""
    out = tmp_path / "cam.json"
    imgs = [str(chessboard_dir / n) for n in SEVEN_BY_FIVE]
    rc = main(["vision", "calibrate", *imgs, "--pattern", "7x5", "--square-mm", "25", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists()
    assert len(err.strip().splitlines()) == 1
    assert "RMS reprojection error 10.6 px exceeds 1 px" in err
    assert "fx / fy = 8920" in err and "principal point (-6" in err and "outside the 640x480 image" in err
    assert "7x5" in err and "--force" in err


def test_force_writes_it_loudly_and_the_file_remembers(chessboard_dir, tmp_path, capsys):
    out = tmp_path / "cam.json"
    imgs = [str(chessboard_dir / n) for n in SUBSET]
    rc = main(["vision", "calibrate", *imgs, "--pattern", "7x5", "--out", str(out), "--force"])
    err = capsys.readouterr().err
    assert rc == 0 and "WARNING" in err and out.exists()
    doc = json.loads(out.read_text())
    assert doc["rms_px"] > 1.0 and any("RMS" in p for p in doc["problems"])
    with pytest.warns(UserWarning, match="fails its checks"):
        load_calibration(out)


def test_right_pattern_passes_the_checks(chessboard_dir, tmp_path, capsys):
    out = tmp_path / "cam.json"
    imgs = [str(chessboard_dir / n) for n in SUBSET]
    rc = main(["vision", "calibrate", *imgs, "--pattern", "9x6", "--out", str(out), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["problems"] == [] and doc["rms_px"] < 0.5
    assert abs(doc["camera_matrix"][0][0] / doc["camera_matrix"][1][1] - 1) < 0.01


def _calib(rms, fx, fy, cx, cy):
    return Calibration(
        (640, 480), [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], [0] * 5, (9, 6), 25, [0] * 3, [0, 0, 500], rms
    )


@pytest.mark.parametrize(
    "calib,needle",
    [
        (_calib(1.01, 530, 530, 320, 240), "RMS"),
        (_calib(0.2, 530, 470, 320, 240), "fx / fy"),  # 12.8 % off square pixels
        (_calib(0.2, 530, 530, -5, 240), "principal point"),
        (_calib(0.2, 530, 530, 320, 481), "principal point"),
    ],
)
def test_each_check_on_its_own(calib, needle):
    probs = calibration_problems(calib)
    assert len(probs) == 1 and needle in probs[0]


def test_sound_calibration_has_no_problems():
    assert calibration_problems(_calib(0.99, 530, 560, 0, 480)) == []  # at the limits, still sound


def test_physical_bending_range():
    # a 170 mm tube of radius 8 mm closes into a circle at 360 deg; a 20 mm tube of radius 8 mm kinks at L / r
    assert max_bend_angle_rad(170, 8) == pytest.approx(2 * math.pi)
    assert max_bend_angle_rad(20, 8) == pytest.approx(2.5)
    check_bend_angle(math.radians(359), 170, 8)
    for bad in (math.radians(360), math.radians(-1e6), float("nan")):
        with pytest.raises(ValueError):
            check_bend_angle(bad, 170, 8)


@pytest.mark.parametrize(
    "extra,needle",
    [
        (["--angle-deg", "1000000", "--out", "f.png"], "|angle| < 360 deg"),
        (["--angle-deg", "-361", "--out", "f.png"], "|angle| < 360 deg"),
        (["--angle-deg", "60", "--out", "f.xyz"], "unsupported format '.xyz'; expected one of .png, .jpg"),
        (["--angle-deg", "60", "--out", "f"], "unsupported format '(no suffix)'"),
        (["--angle-deg", "60", "--out", "f.png", "--truth", "t.txt"], "expected one of .json"),
        (["--angle-deg", "60", "--out", "f.png", "--write-calib", "c.yaml"], "expected one of .json"),
        (["--angle-deg", "60", "--out", "f.png", "--radius-mm", "0"], "--radius-mm"),
    ],
)
def test_render_refusals_write_nothing(tmp_path, monkeypatch, capsys, extra, needle):
    monkeypatch.chdir(tmp_path)
    rc = main(["vision", "render", *extra])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "extra,needle",
    [(["--overlay", "o.gif"], "--overlay: unsupported format '.gif'"), (["--out", "t.xlsx"], "expected one of .csv")],
)
def test_measure_output_formats_checked_first(tmp_path, calib_file, capsys, extra, needle):
    img = tmp_path / "missing.png"  # never read: the output check comes first
    args = ["--calib", str(calib_file), "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]
    rc = main(["vision", "measure", str(img), *args, *extra])
    assert rc == 2 and needle in capsys.readouterr().err


@pytest.fixture(scope="module")
def rendered(rig, scene):
    angles = np.linspace(0.0, 90.0, 8)
    frames, truths = [], []
    for i, a in enumerate(angles):
        img, t = render_angle(rig, math.radians(a), scene, seed=i)
        frames.append(img)
        truths.append(t)
    return frames, truths


@pytest.mark.parametrize("name,fourcc", [("video.mp4", "mp4v"), ("video.avi", "MJPG")])
def test_measure_a_video_end_to_end(rendered, calib_file, tmp_path, capsys, name, fourcc):
    """Self-consistency (the renderer's frames through a real codec and the measurer), not validation."""
    frames, truths = rendered
    path = tmp_path / name
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), 10.0, (frames[0].shape[1], frames[0].shape[0]))
    assert w.isOpened(), f"OpenCV cannot write {fourcc} here"
    for f in frames:
        w.write(f)
    w.release()
    track = tmp_path / "track.csv"
    args = ["--calib", str(calib_file), "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]
    rc = main(["vision", "measure", str(path), *args, "--json", "--out", str(track)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    rows = json.loads(cap.out)
    assert [r["frame"] for r in rows] == list(range(len(frames)))
    assert [r["time_s"] for r in rows] == pytest.approx([i / 10.0 for i in range(len(frames))], abs=1e-6)
    assert all(r["ok"] for r in rows)
    got = np.array([r["angle_deg"] for r in rows])
    want = np.array([t["angle_deg"] for t in truths])
    assert np.max(np.abs(got - want)) < 1.0  # codec artefacts included
    tip = np.hypot(
        [r["tip_x_mm"] - t["tip_x_mm"] for r, t in zip(rows, truths)],
        [r["tip_y_mm"] - t["tip_y_mm"] for r, t in zip(rows, truths)],
    )
    assert tip.max() < 1.5
    df = pd.read_csv(track)
    assert len(df) == len(frames) and df["ok"].all() and list(df["frame"]) == list(range(len(frames)))
    assert "%|" not in cap.err  # no progress bar with --json
