"""CLI: calibrate / measure / render, overlay and track files, exit code 2 on bad input."""

from __future__ import annotations

import json

import cv2
import pandas as pd
import pytest

from hea.cli import main
from vision.rig import render_angle


@pytest.fixture(scope="module")
def frames_dir(tmp_path_factory, rig, scene):
    d = tmp_path_factory.mktemp("frames")
    for i, a in enumerate([0.0, 0.6, 1.5]):
        img, _ = render_angle(rig, a, scene, seed=i)
        cv2.imwrite(str(d / f"f{i:02d}.png"), img)
    (d / "f03.png").write_bytes(b"not an image")
    return d


def _args(calib_file):
    return ["--calib", str(calib_file), "--base-mm", "70,50", "--axis-deg", "0", "--plane-offset-mm", "20"]


def test_measure_image_json_and_overlay(frames_dir, calib_file, tmp_path, capsys):
    ov = tmp_path / "ov.png"
    rc = main(["vision", "measure", str(frames_dir / "f01.png"), *_args(calib_file), "--json", "--overlay", str(ov)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    for k in ("tip_x_mm", "tip_y_mm", "angle_deg", "curvature_1_per_m", "arc_length_mm", "ok", "flags"):
        assert k in d
    assert d["ok"] and d["angle_deg"] == pytest.approx(34.38, abs=0.6)
    img = cv2.imread(str(ov))
    assert img is not None and img.shape == (600, 800, 3)


def test_measure_folder_goes_past_a_bad_frame(frames_dir, calib_file, tmp_path, capsys):
    out = tmp_path / "track.parquet"
    rc = main(["vision", "measure", str(frames_dir), *_args(calib_file), "--json", "--out", str(out)])
    assert rc == 0
    cap = capsys.readouterr()
    rows = json.loads(cap.out)
    assert [r["ok"] for r in rows] == [True, True, True, False]
    assert rows[3]["flags"] == ["unreadable"] and rows[3]["tip_x_mm"] is None
    assert rows[1]["time_s"] == pytest.approx(1 / 30)
    assert "frames/s" in cap.err
    df = pd.read_parquet(out)
    assert len(df) == 4 and df["ok"].tolist() == [True, True, True, False]


def test_render_cli_writes_truth(tmp_path, capsys):
    out, truth, cam = tmp_path / "r.png", tmp_path / "t.json", tmp_path / "cam.json"
    rc = main(
        [
            "vision",
            "render",
            "--angle-deg",
            "30",
            "--out",
            str(out),
            "--truth",
            str(truth),
            "--write-calib",
            str(cam),
            "--supersample",
            "1",
            "--json",
        ]
    )
    assert rc == 0
    t = json.loads(truth.read_text())
    assert t["synthetic"] is True and t["angle_deg"] == pytest.approx(30.0)
    assert json.loads(capsys.readouterr().out)["tip_x_mm"] == pytest.approx(t["tip_x_mm"])
    assert cv2.imread(str(out)).shape == (600, 800, 3) and cam.exists()


@pytest.mark.parametrize(
    "extra, msg",
    [
        (["--calib", "missing.json"], "calibration file not found"),
        (["--color", "bad"], "parameter --color"),
        (["--base-mm", "300,250"], "no tube at the clamp"),
    ],
)
def test_bad_inputs_exit_2(frames_dir, calib_file, capsys, extra, msg):
    args = _args(calib_file)
    for i in range(0, len(extra), 2):
        j = args.index(extra[i]) if extra[i] in args else None
        if j is None:
            args += extra[i : i + 2]
        else:
            args[j + 1] = extra[i + 1]
    rc = main(["vision", "measure", str(frames_dir / "f00.png"), *args])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err and len(err.strip().splitlines()) == 1


def test_unreadable_image_exits_2(frames_dir, calib_file, capsys):
    rc = main(["vision", "measure", str(frames_dir / "f03.png"), *_args(calib_file)])
    err = capsys.readouterr().err
    assert rc == 2 and "unreadable image" in err


def test_calibrate_cli_on_real_images(chessboard_dir, tmp_path, capsys):
    out = tmp_path / "cam.json"
    files = sorted(str(p) for p in chessboard_dir.glob("left*.jpg"))[:6]
    rc = main(["vision", "calibrate", *files, "--pattern", "9x6", "--square-mm", "25", "--out", str(out), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["pattern"] == [9, 6] and d["rms_px"] < 0.5 and json.loads(out.read_text())["square_mm"] == 25


@pytest.mark.parametrize("bgr", ["40,110", "a,b,c", "40,110,300"])
def test_render_cli_bad_colour_is_a_parameter_error(tmp_path, capsys, bgr):
    # used to end in a bare ValueError traceback (or a numpy broadcast error for two values)
    rc = main(
        [
            "vision",
            "render",
            "--angle-deg",
            "30",
            "--out",
            str(tmp_path / "r.png"),
            "--color-bgr",
            bgr,
            "--supersample",
            "1",
        ]
    )
    err = capsys.readouterr().err
    assert rc == 2 and "--color-bgr" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r.png").exists()


def test_render_cli_non_numeric_centreline_names_row_and_column(tmp_path, capsys):
    csv = tmp_path / "c.csv"
    csv.write_text("x_m,y_m\n0,0\n0.1,abc\n")
    rc = main(["vision", "render", "--centreline", str(csv), "--out", str(tmp_path / "r.png"), "--supersample", "1"])
    err = capsys.readouterr().err
    # used to be a bare ValueError traceback from to_numpy(float)
    assert rc == 2 and "c.csv:3" in err and "'y_m'" in err and "abc" in err
