"""Position control with the camera hook, the scenarios and the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from control.experiments import SCENARIOS, run_scenario
from control.position import Camera, CascadeController, SwitchingController, run_position
from hea.cli import main
from hea_core.errors import InputError, ParameterError


def test_sensor_hook_timing_and_delay():
    calls = []

    def sensor(t, state):
        calls.append((t, dict(state)))
        return None if len(calls) % 3 == 0 else state["tip_y_m"]  # every third frame: no detection

    r = run_position([(0.0, 0.04)], 1.0, SwitchingController(), sensor=sensor, camera=Camera(fps=30, latency_s=0.040))
    t = np.array([c[0] for c in calls])
    assert len(calls) == 30
    assert np.allclose(np.diff(t), 1 / 30, atol=1.01e-3)  # frame times rounded to the 1 ms tick
    assert set(calls[0][1]) >= {"pressure_Pa", "angle_rad", "tip_x_m", "tip_y_m"}
    # the state given is the true one: tip from pressure through hysteresis and the tip map
    assert calls[0][1]["tip_y_m"] == 0.0
    fr = r.frames
    assert np.allclose(fr["arrival_s"] - fr["time_s"], 0.044, atol=1e-9)
    assert fr["measured_tip_y_mm"].isna().sum() == 10
    # the first decision waits for a measurement: valves closed until the first frame has arrived
    first_open = r.log.loc[(r.log["u_hp"] + r.log["u_lp"]) > 0, "time_s"].min()
    assert first_open > 0.044


def test_sensor_returning_nan_is_an_error():
    with pytest.raises(InputError, match="sensor returned"):
        run_position([(0.0, 0.04)], 0.2, sensor=lambda t, s: float("nan"))


def test_cascade_reaches_targets_without_pressure_sensor():
    r = run_position([(0.0, 0.04), (3.0, 0.07)], 6.0, CascadeController())
    assert r.metrics["final_error_mm"][0] < 3.0 and r.metrics["final_error_mm"][1] < 3.0
    # the tube pressure never feeds the controller: p_hat differs from the true pressure
    assert not np.allclose(r.log["p_hat_kPa"], r.log["pressure_kPa"])


def test_switching_pwm_gives_papers_valve_capacity():
    ctl = SwitchingController()
    pat = ctl.pattern(1)
    assert pat.shape == (100, 2) and pat[:, 0].sum() == 20 and pat[:, 1].sum() == 0
    assert ctl.pattern(-1)[:, 1].sum() == 20
    r = run_position([(0.0, 0.06)], 2.0, ctl)
    assert 0.15 <= r.metrics["valve_capacity_fraction"] <= 0.22  # 4.25 ms of each 25 ms = 17 %
    with pytest.raises(ParameterError):
        SwitchingController(duty=0.1).validate()  # 2.5 ms on-time < 5 ms


@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_runs_and_plots(name, tmp_path):
    res = run_scenario(name, duration_s=1.5)
    assert res.name == name and len(res.log) > 100
    assert "actuator" in res.metrics and res.metrics["actuator"].startswith("paper linear")
    assert res.metrics["sim_wall_s"] > 0 and res.metrics["realtime_factor"] > 0
    out = res.plot(tmp_path / f"{name}.png")
    assert out.stat().st_size > 5000


def test_scenario_with_design(design_json):
    res = run_scenario("position", design=design_json, duration_s=1.0)
    assert res.metrics["actuator"] == str(design_json)
    assert len(res.metrics["final_error_mm"]) == 2


def test_unknown_scenario():
    with pytest.raises(InputError, match="unknown scenario"):
        run_scenario("nope")


def test_cli_simulate_json(tmp_path, capsys):
    out = tmp_path / "log.csv"
    rc = main(
        [
            "control",
            "simulate",
            "--scenario",
            "chirp",
            "--duration-s",
            "2",
            "--json",
            "--out",
            str(out),
            "--plot",
            str(tmp_path / "c.png"),
        ]
    )
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    for k in ("rms_error_kPa", "max_error_kPa", "valve_switches", "sim_wall_s", "realtime_factor", "actuator"):
        assert k in doc
    df = pd.read_csv(out)
    assert {"time_s", "pressure_kPa", "u_hp", "u_lp"} <= set(df.columns)
    rc = main(["control", "identify", str(out), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["factor_hp"] == pytest.approx(1.0, rel=0.02) and doc["factor_lp"] == pytest.approx(1.0, rel=0.02)


def test_cli_position_json_has_final_errors(capsys):
    assert main(["control", "simulate", "--scenario", "position", "--duration-s", "1", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["final_error_mm"]) == 2 and doc["paper_final_error_mm"] == [0.3, 0.36]
    assert doc["errors"][0]["point"] == "Desired Point 1"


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


def test_fusion_beats_delayed_vision_and_the_model_alone():
    m = run_scenario("fusion", duration_s=3.0).metrics
    assert m["fused_rms_error_mm"] < m["vision_rms_error_mm"]
    assert m["fused_rms_error_mm"] < m["model_rms_error_mm"]


def test_loaded_payload_changes_the_initial_condition():
    m = run_scenario("loaded", duration_s=1.0).metrics
    # paper: "the payload will change the initial condition"; 10 g sags the depressurised tip
    assert m["initial_tip_y_loaded_mm"] < m["initial_tip_y_unloaded_mm"] - 1.0


@pytest.mark.parametrize(
    "call",
    [
        lambda: run_position([(0.0, 0.04)], 0.0004),
        lambda: run_scenario("chirp", duration_s=0.0004),
        lambda: run_scenario("hysteresis", duration_s=0.005),
        lambda: run_scenario("hysteresis", hold_s=0.0002),
    ],
)
def test_durations_shorter_than_a_tick_are_parameter_errors(call):
    # these used to end in a bare ValueError / IndexError or in NaN metrics
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.name in ("duration_s", "hold_s")


def test_cli_identify_rejects_a_zero_flow_factor(tmp_path, capsys):
    out = tmp_path / "log.csv"
    assert main(["control", "simulate", "--scenario", "chirp", "--duration-s", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    # --kv-hp 0 used to be replaced silently by the paper's Kv
    assert main(["control", "identify", str(out), "--kv-hp", "0", "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "kv_hp" in cap.err


def test_cli_simulate_does_not_print_a_nan_metric_as_null(monkeypatch, capsys):
    import control.experiments
    from control.experiments import ScenarioResult

    def fake(name, design=None, duration_s=None):
        table = pd.DataFrame({"point": ["Desired Point 3"], "paper_error_mm": [float("nan")]})
        return ScenarioResult(name, pd.DataFrame({"time_s": [0.0]}), {"rms_error_kPa": float("nan")}, {"errors": table})

    monkeypatch.setattr(control.experiments, "run_scenario", fake)
    # the metric used to be cleaned to null with the tables' deliberate NaN: no silent NaN
    assert main(["control", "simulate", "--scenario", "chirp", "--json"]) == 1
    cap = capsys.readouterr()
    assert cap.out == "" and "non-finite" in cap.err
    monkeypatch.setattr(
        control.experiments,
        "run_scenario",
        lambda name, design=None, duration_s=None: ScenarioResult(
            name, pd.DataFrame(), {"rms_error_kPa": 1.0}, {"errors": pd.DataFrame({"paper_error_mm": [float("nan")]})}
        ),
    )
    assert main(["control", "simulate", "--scenario", "chirp", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["errors"] == [{"paper_error_mm": None}]
