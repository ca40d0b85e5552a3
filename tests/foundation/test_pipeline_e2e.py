"""End to end: the pipeline on a reduced configuration, checking summary.json's headline figures.

Reduced: a subset of the bundled (synthetic) bench files, one real tensile file, PDMS and TPE at three
turn counts, a short chirp and one position run, a one-second vision-in-the-loop run on one target.
"""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from hea_core.paths import data_path


@pytest.fixture(scope="module")
def run(tmp_path_factory, srmd_dir):
    tmp = tmp_path_factory.mktemp("pipe")
    srmd = tmp / "srmd"
    srmd.mkdir()
    shutil.copy(srmd_dir / "Dragon Skin 30.csv", srmd)  # a copy in a temp dir, never in the repo
    bench = data_path("bench")
    files = [str(bench / n) for n in ("force_PDMS.csv", "force_TPE.csv", "bending_PDMS.lvm", "bending_TPE.lvm")]
    cfg = tmp / "pipeline.toml"
    cfg.write_text(
        "[bench]\n"
        f"data = {json.dumps(files)}\n"
        f"srmd_dir = {json.dumps(str(srmd))}\n"
        "[design]\nmaterials = ['TPE', 'PDMS']\nturns = [0, 240, 120]\nfem_mesh = 'tiny'\n"
        "[control]\nscenarios = ['chirp', 'position']\nduration_s = 2.0\nrepeats = 3\n"
        "[loop]\nduration_s = 1.0\ntargets_mm = [30.0]\n"
    )
    out = tmp / "out"
    r = subprocess.run(
        [sys.executable, "-m", "hea", "pipeline", "--config", str(cfg), "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "HEA_PROGRESS": "1"},  # bars forced on, yet --json keeps them quiet
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return out, json.loads(r.stdout), r.stderr


def test_stdout_is_the_summary(run):
    out, summary, _ = run
    assert summary == json.loads((out / "summary.json").read_text())


def test_progress_per_stage_on_stderr(run):
    _, _, err = run
    for stage in ("bench", "materials", "design", "control", "loop"):
        assert f"{stage}: done" in err


def test_bench_headlines(run):
    s = run[1]["bench"]
    assert s["files_ingested"] >= 4 and s["material_tests"] == 1
    assert s["synthetic_reference_data"] is False  # the config named files, so the flag follows the config
    mu = s["fitted_mu_kPa"]
    # the synthetic files were generated with mu(PDMS) = 0.42 MPa and mu(TPE) = 1.15 MPa (data/bench/README.md)
    assert 300 < mu["PDMS_240_bending"] < 550 and 900 < mu["TPE_240_bending"] < 1400


def test_design_headlines(run):
    d = run[1]["design"]
    assert d["n_designs"] == 6 and d["chosen_material"] in ("TPE", "PDMS")
    assert 0 < d["angle_at_operating_deg"] < 180 and 0 < d["blocked_force_at_operating_N"] < 10
    assert 1e10 < d["compliance_Pa_per_m3"] < 1e13
    # where the chosen tube's bend reaches a full turn (None when it stays below one), said in the report
    html = (run[0] / "index.html").read_text()
    if d["self_contact_from_kPa"] is None:
        assert "stays below a full turn" in html
    else:
        assert f"bends a full turn (360 deg) at {d['self_contact_from_kPa']:.0f} kPa" in html
    assert (run[0] / "design" / "design.json").exists()
    # the FEM check ran (on the tiny mesh of this config: its error says little)
    assert np.isfinite(d["fem_check_max_abs_err_angle_pct"]) and (run[0] / "design" / "fem_check.csv").exists()


def test_control_headlines(run):
    c = run[1]["control"]
    assert 0 < c["chirp"]["rms_error_kPa"] < 50 and c["chirp"]["min_command_ms"] >= 5.0
    assert len(c["position"]["final_error_mm"]) == 2 and all(np.isfinite(c["position"]["final_error_mm"]))
    # the statistics are wired in with the configured 3 runs per setting (their physics: tests/control); 3
    # runs are fewer than findings need (50), and the conclusions say so first
    st = c["position_statistics"]
    assert all(v["repeats"] == 3 and 0 <= v["settled_fraction"] <= 1 for v in st.values())
    assert set(st) >= {"block", "spread"}
    assert "too few for findings" in c["conclusions"][0]
    assert any("0.30" in s for s in c["conclusions"])
    # the figure's caption names the targets' range the runs used (it said 100-250 kPa for a 100-200 run)
    lo, hi = st["block"]["target_pressure_range_kPa"]
    assert f"random targets in {lo:g}-{hi:g} kPa" in (run[0] / "index.html").read_text()


def test_loop_headlines(run):
    """One second at 30 fps toward 30 mm (47 kPa, 22 deg) on the chosen design. The rig's pixel is 0.7 mm
    in the tube's plane (vision.rig); vision's own error on rendered frames is a fraction of it. Before the
    loop's pressure stayed on the tip-y map's rising branch, the feedforward asked for 600 kPa, the tube
    curled past 400 deg and 23 of 30 frames were measured, 13.9 mm rms off (those frames rendered the
    other branch's shape)."""
    lp = run[1]["loop"]
    assert lp["vision_frames"] == 30 and lp["vision_frames_measured"] >= 0.95 * lp["vision_frames"]
    assert lp["vision_tip_y_error_rms_mm"] < 0.7  # under one pixel (measured 0.2 mm in make demo)
    assert lp["vision_tip_y_error_max_mm"] < 1.4  # under two pixels
    assert lp["pressure_ceiling_kPa"] == pytest.approx(200.0, abs=5.0)  # the tip-y maximum of the paper tube
    # one second does not settle the cascade's overshoot (4.2 mm left; 0.2 mm after the demo's 4 s), and the
    # camera changes the final error by a fraction of a millimetre (measured 0.07 mm)
    assert abs(lp["mean_final_error_vision_mm"]) < 5 and abs(lp["mean_final_error_ideal_mm"]) < 5
    assert abs(lp["mean_final_error_vision_mm"] - lp["mean_final_error_ideal_mm"]) < 0.5


def test_report_is_self_contained(run):
    out = run[0]
    html = (out / "index.html").read_text()
    assert "http://" not in html and "https://" not in html  # nothing to fetch: opens offline
    assert html.count("data:image/png;base64,") >= 6
    for title in (
        "Bench data",
        "Material comparison",
        "Design sweep",
        "Digital hydraulic drive",
        "vision in the loop",
        "Run parameters and software",
    ):
        assert title in html


def test_stage_alone_reuses_outputs(run):
    out = run[0]
    r = subprocess.run(
        [sys.executable, "-m", "hea", "pipeline", "--out", str(out), "--stages", "report"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert "design" in summary and "loop" in summary  # earlier stages' figures kept


def test_bad_config_exits_2(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[design]\nturnz = [0, 1, 1]\n")
    r = subprocess.run(
        [sys.executable, "-m", "hea", "pipeline", "--config", str(p), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "[design].turnz" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_json_run_shows_no_progress_bars(run):
    _, _, err = run
    assert "%|" not in err and "frame/s" not in err


def _pipeline(out, *args, json_out=False):
    cmd = [sys.executable, "-m", "hea", "pipeline", "--out", str(out), *args] + (["--json"] if json_out else [])
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env={**os.environ, "HEA_PROGRESS": "1"})
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stderr


def test_partial_run_marks_dependants_stale_and_bars_show(run, tmp_path):
    """--stages design with another operating pressure: control and loop describe the old design.json
    until they run again; index.html and summary.json say so together. Bars on every long stage."""
    src = run[0]
    out = tmp_path / "out"
    shutil.copytree(src, out)
    base = (src.parent / "pipeline.toml").read_text()
    cfg = tmp_path / "changed.toml"
    # another operating pressure; the re-run of control and loop kept short (one chirp, half a second of loop)
    # (the FEM check of the design stage is covered by the module's run)
    changed = base.replace("[design]\n", "[design]\noperating_pressure_kPa = 150.0\nfem_check = false\n", 1)
    changed = changed.replace("scenarios = ['chirp', 'position']", "scenarios = ['chirp']")
    cfg.write_text(changed.replace("[loop]\nduration_s = 1.0", "[loop]\nduration_s = 0.5"))
    err = _pipeline(out, "--config", str(cfg), "--stages", "design")
    assert "design: sweep" in err and "STALE" in err
    s = json.loads((out / "summary.json").read_text())
    assert set(s["stale"]) == {"control", "loop"}
    assert all("design was re-run" in why for why in s["stale"].values())
    page = (out / "index.html").read_text()
    assert page.count('class="stale"') == 3  # the banner and the two sections
    assert "control (stale)" in page and "loop (stale)" in page and "bench (stale)" not in page
    err = _pipeline(out, "--config", str(cfg), "--stages", "control,loop")
    assert "control: " in err and "scenario" in err and "loop: vision in the loop" in err and "frame" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["stale"] == {}
    assert 'class="stale"' not in (out / "index.html").read_text()
    assert s["stages"]["loop"]["inputs"]["design"] == s["stages"]["design"]["output"]
