"""``hea control``: simulate -> log with provenance -> identify, statistics, batch, and the errors a user meets."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pandas as pd
import pytest

from control.formats.logfile import read_log
from hea.cli import main


def test_simulate_out_then_identify_the_readme_pair(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["control", "simulate", "--scenario", "chirp-mismatch", "--duration-s", "3", "--out", "log.csv", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["log"] == "log.csv"
    df, prov = read_log(tmp_path / "log.csv")
    # the log says it is synthetic and what made it: scenario, actuator p(V), drive and controller, sensor
    head = (tmp_path / "log.csv").read_text().splitlines()[:3]
    assert head[0] == "# synthetic: true" and "hea control simulate" in head[1]
    assert prov["scenario"] == "chirp-mismatch" and prov["sensor"]["noise_Pa"] == 2000.0
    assert prov["drive_params"]["kv_lp"] == pytest.approx(prov["controller"]["kv_lp"] * 1.58)
    assert {"pressure_sensor_kPa", "supply_sensor_kPa", "pressure_kPa", "phase"} <= set(df.columns)
    assert main(["control", "identify", "log.csv", "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    # factors relative to the controller's presumed ones (from the provenance), with their intervals
    assert out["factor_hp"] == pytest.approx(1.08, rel=0.01) and out["factor_lp"] == pytest.approx(1.58, rel=0.01)
    assert out["factor_lp_ci95"][0] < out["factor_lp"] < out["factor_lp_ci95"][1]
    assert out["provenance"] and out["warnings"] == [] and "provenance" in out["actuator"]


def test_identify_warns_when_told_to_use_another_actuator_model(tmp_path, capsys, design_json):
    log = tmp_path / "log.csv"
    args = ["control", "simulate", "--scenario", "chirp", "--duration-s", "2", "--design", str(design_json)]
    assert main([*args, "--out", str(log)]) == 0
    capsys.readouterr()
    # made with the design, identified with the paper's linear C_A: the answer is about another model
    assert main(["control", "identify", str(log), "--c-a", "3.3e11", "--json"]) == 0
    cap = capsys.readouterr()
    doc = json.loads(cap.out)
    assert doc["warnings"] and "effective ones for that linear model" in doc["warnings"][0]
    assert "warning:" in cap.err and str(design_json) in cap.err
    # with the log's own provenance the design's p(V) is used and the factors are 1
    assert main(["control", "identify", str(log), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["warnings"] == [] and doc["factor_lp"] == pytest.approx(1.0, rel=0.01)


def test_identify_a_log_without_provenance_says_what_it_assumed(tmp_path, capsys):
    log = tmp_path / "log.csv"
    assert main(["control", "simulate", "--scenario", "chirp", "--duration-s", "2", "--out", str(log)]) == 0
    capsys.readouterr()
    measured = tmp_path / "measured.csv"
    df, _ = read_log(log)
    df.to_csv(measured, index=False)  # what a lab's own logger would write: no provenance header
    assert main(["control", "identify", str(measured), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert not doc["provenance"] and "no provenance" in doc["warnings"][0]


def test_position_repeats_json(capsys):
    argv = ["control", "simulate", "--scenario", "position", "--repeats", "4", "--duration-s", "2", "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    for k in ("final_error_mm_p50", "final_error_mm_p95", "settled_fraction"):
        assert isinstance(doc[k], float)
    assert doc["repeats"] == 4 and doc["schedule"] == "block" and doc["threshold_mm"] == 0.5


def test_position_options_go_to_position_only(capsys):
    assert main(["control", "simulate", "--scenario", "chirp", "--schedule", "spread"]) == 2
    assert "--schedule" in capsys.readouterr().err
    assert main(["control", "simulate", "--scenario", "position", "--repeats", "3", "--targets-mm", "30"]) == 2
    assert "--targets-mm" in capsys.readouterr().err
    assert main(["control", "simulate", "--scenario", "position", "--target-range-kPa", "100"]) == 2
    assert "--target-range-kPa" in capsys.readouterr().err


def test_position_camera_dead_band_and_targets_are_parameters(capsys):
    argv = ["control", "simulate", "--scenario", "position", "--duration-s", "2", "--json", "--targets-mm", "30,60"]
    argv += ["--dead-band-mm", "1.0", "--noise-mm", "0", "--fps", "15", "--latency-ms", "60", "--schedule", "spread"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["target_mm"] == pytest.approx([30.0, 60.0]) and doc["threshold_mm"] == 1.0
    assert doc["schedule"] == "spread"
    argv = ["control", "simulate", "--scenario", "position", "--repeats", "3", "--duration-s", "2", "--json"]
    assert main([*argv, "--target-range-kPa", "150,160", "--duty", "0.1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["target_pressure_range_kPa"] == [150.0, 160.0] and doc["duty"] == 0.1


def test_cli_position_json_has_final_errors(capsys):
    assert main(["control", "simulate", "--scenario", "position", "--duration-s", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["final_error_mm"]) == 2 and doc["paper_final_error_mm"] == [0.3, 0.36]
    assert doc["errors"][0]["point"] == "Desired Point 1"


def test_huge_duration_is_a_clear_parameter_error(capsys):
    # it used to try a 74 GiB allocation
    assert main(["control", "simulate", "--scenario", "chirp", "--duration-s", "1e7", "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "parameter --duration-s=" in cap.err and "2000" in cap.err
    assert re.search(r"1e\+10 rows \(about 2.62 TiB\)", cap.err)  # control.scenarios.common.log_bytes


def test_library_parameter_errors_name_the_option_the_user_typed(capsys):
    # the library says duration_s; the CLI's edge reports the option --duration-s
    assert main(["control", "simulate", "--scenario", "chirp", "--duration-s", "-1"]) == 2
    assert "parameter --duration-s=-1.0: expected >= 0.001 s" in capsys.readouterr().err


@pytest.mark.parametrize("opt,name", [("--plot", "p.xyz"), ("--out", "log.parquet")])
def test_unsupported_formats_are_refused_before_running(tmp_path, capsys, opt, name):
    assert main(["control", "simulate", "--scenario", "chirp", opt, str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert name in err and (".png" in err if opt == "--plot" else ".csv" in err)
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_cli_bad_input_exit_2(tmp_path):
    bad = tmp_path / "d.json"
    bad.write_text("{not json")
    p = subprocess.run(
        [sys.executable, "-m", "hea", "control", "simulate", "--scenario", "chirp", "--design", str(bad)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "d.json" in p.stderr
    csv = tmp_path / "l.csv"
    csv.write_text("time_s,u_hp\n0,1\n")
    p = subprocess.run([sys.executable, "-m", "hea", "control", "identify", str(csv)], capture_output=True, text=True)
    assert p.returncode == 2 and "missing column" in p.stderr


def test_cli_identify_rejects_a_zero_flow_factor(tmp_path, capsys):
    out = tmp_path / "log.csv"
    assert main(["control", "simulate", "--scenario", "chirp", "--duration-s", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    # --kv-hp 0 used to be replaced silently by the paper's Kv
    assert main(["control", "identify", str(out), "--kv-hp", "0", "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "--kv-hp" in cap.err


def test_cli_simulate_does_not_print_a_nan_metric_as_null(monkeypatch, capsys):
    import control.scenarios.run
    from control.scenarios.common import ScenarioResult

    def fake(name, design=None, duration_s=None):
        table = pd.DataFrame({"point": ["Desired Point 3"], "paper_error_mm": [float("nan")]})
        return ScenarioResult(name, pd.DataFrame({"time_s": [0.0]}), {"rms_error_kPa": float("nan")}, {"errors": table})

    monkeypatch.setattr(control.scenarios.run, "run_scenario", fake)
    # the metric used to be cleaned to null with the tables' deliberate NaN: no silent NaN
    assert main(["control", "simulate", "--scenario", "chirp", "--json"]) == 1
    cap = capsys.readouterr()
    assert cap.out == "" and "non-finite" in cap.err
    monkeypatch.setattr(
        control.scenarios.run,
        "run_scenario",
        lambda name, design=None, duration_s=None: ScenarioResult(
            name, pd.DataFrame(), {"rms_error_kPa": 1.0}, {"errors": pd.DataFrame({"paper_error_mm": [float("nan")]})}
        ),
    )
    assert main(["control", "simulate", "--scenario", "chirp", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["errors"] == [{"paper_error_mm": None}]


def test_batch_cli(tmp_path, capsys):
    out = tmp_path / "v.csv"
    assert main(["control", "batch", "--variants", "5", "--duration-s", "0.5", "--json", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["n"] == 5 and doc["executor"] == "serial" and doc["rms_error_kPa_p95"] > 0
    assert len(pd.read_csv(out)) == 5


@pytest.mark.parametrize("cmd", ["simulate", "identify", "batch"])
def test_every_control_command_shows_examples(cmd, capsys):
    with pytest.raises(SystemExit):
        main(["control", cmd, "--help"])
    text = capsys.readouterr().out
    assert "examples:" in text and f"hea control {cmd}" in text
