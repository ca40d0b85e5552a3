"""Position control: the camera hook, the named modulation schedules, statistics over many runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.controllers.modulation import Modulation, capacity_fraction
from control.controllers.position import (
    Camera,
    CascadeController,
    SwitchingController,
    run_position,
    run_switching_ideal,
)
from control.formats.designfile import load_actuator
from control.models.actuator import paper_actuator
from control.scenarios.position import switching_controller
from control.scenarios.registry import SCENARIOS
from control.scenarios.run import run_scenario
from control.statistics.repeats import draw_targets, position_statistics, target_range
from hea_core.errors import InputError, ParameterError
from hea_core.paths import data_path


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


def _curling_tube():
    """The bundled design (the FEM-corrected paper tube, 0-600 kPa): its tip y peaks at 121.8 mm at
    200 kPa (139 deg), falls to -1.2 mm at 380 kPa (a full turn) and rises again (35.9 mm at 490 kPa)."""
    return load_actuator(data_path("design", "design.json"))


def test_tip_y_inverse_stays_on_the_rising_branch():
    act = _curling_tube()
    p_peak = act.max_tip_y_pressure()
    assert p_peak == pytest.approx(200e3, abs=1e3)  # the table's 10 kPa grid: 190 kPa 121.7 mm, 200 kPa 121.8
    assert act.tip(p_peak)[2] == pytest.approx(np.max(act.tip(np.linspace(0, 600e3, 6001))[2]), abs=1e-6)
    for y, p_hand in ((0.0328, 50e3), (0.0745, 100e3)):  # the table's own rows (tip y 32.8 and 74.5 mm)
        p = float(act.pressure_for_tip_y(y))
        assert p == pytest.approx(p_hand, abs=0.2e3)
        assert float(act.tip(p)[2]) == pytest.approx(y, abs=1e-6)
    # 30 mm is also the tip y at about 320 and 460 kPa (past a full turn); only 46.5 kPa is on the branch
    assert float(act.pressure_for_tip_y(0.030)) < 50e3
    assert float(act.pressure_for_tip_y(0.2)) == pytest.approx(p_peak)  # beyond the maximum: its pressure


def test_cascade_never_asks_past_the_tip_y_maximum():
    """Past 200 kPa more pressure lowers the tip: the PI would feed back positively and curl the tube
    round a full turn (before the ceiling the feedforward alone asked for the table's 600 kPa)."""
    path = data_path("design", "design.json")
    act = load_actuator(path)
    # 120 mm lies 1.8 mm below the maximum: the reference rides the ceiling on the way up
    r = run_scenario("cascade", design=path, duration_s=4.0, targets=[0.0325, 0.12])
    assert r.log["p_ref_kPa"].max() == pytest.approx(act.max_tip_y_pressure() / 1e3)
    assert r.log["angle_deg"].max() < 139.0  # the angle at the tip-y maximum (200 kPa)
    assert max(r.metrics["final_error_mm"]) < 2.0  # before the ceiling: 27.6 mm, the tube curled past 400 deg


@pytest.mark.parametrize("schedule,seed,payload", [("block", 0, 0.0), ("spread", 1, 0.0), ("block", 2, 0.01)])
def test_compiled_switching_loop_equals_the_python_loop(schedule, seed, payload):
    # the statistics use the compiled loop; the Python loop (the one a vision sensor plugs into) must agree
    act = paper_actuator()
    ctl = switching_controller(schedule=schedule)
    cam = Camera(noise_m=0.2e-3, seed=seed)
    a = run_switching_ideal(0.05, 3.0, ctl, actuator=act, camera=cam, payload_kg=payload)
    b = run_position([(0.0, 0.05)], 3.0, ctl, actuator=act, camera=cam, payload_kg=payload)
    assert (a.log["decision"].to_numpy() == b.log["decision"].to_numpy()).all()
    for c in ("pressure_kPa", "supply_kPa", "tip_y_mm", "p_eff_kPa", "u_hp", "u_lp"):
        np.testing.assert_allclose(a.log[c].to_numpy(), b.log[c].to_numpy(), rtol=0, atol=1e-9)
    assert a.metrics["final_error_mm"] == pytest.approx(b.metrics["final_error_mm"], abs=1e-9)
    m = run_switching_ideal(0.05, 3.0, ctl, actuator=act, camera=cam, payload_kg=payload, with_log=False).metrics
    assert m["final_error_mm"] == pytest.approx(a.metrics["final_error_mm"], abs=1e-12)
    assert m["settled"] == a.metrics["settled"]


# ------------------------------------------------------------------------------------ modulation schedules
def test_block_schedule_is_one_opening_at_the_period_start():
    pat = switching_controller(schedule="block", duty=0.2).pattern(1)
    assert pat.shape == (100, 2) and pat[:20, 0].all() and not pat[20:, 0].any() and not pat[:, 1].any()
    assert switching_controller(schedule="block", duty=0.2).pattern(-1)[:20, 1].all()
    # 20 ms command -> 20 + 1 - 1.5 - 1 + 0.75 = 19.25 ms of full opening: 19.25 % of capacity
    assert capacity_fraction(Modulation("block", 0.2), 0.1) == pytest.approx(0.1925, abs=1e-6)


def test_spread_schedule_is_the_old_5_ms_every_25_ms():
    pat = switching_controller(schedule="spread", duty=0.2).pattern(1)[:, 0]
    starts = np.flatnonzero(np.diff(np.concatenate([[0], pat])) == 1)
    assert starts.tolist() == [0, 25, 50, 75] and pat.sum() == 20
    # 4 pulses of 5 ms, each passing 4.25 ms: 17 %, inside the paper's 15-22 %
    assert capacity_fraction(Modulation("spread", 0.2), 0.1) == pytest.approx(0.17, abs=1e-6)


def test_pwm_needs_commands_shorter_than_the_papers_5_ms_to_hold_the_armature_partly_open():
    # a 4 ms carrier at 50 % commands 2 ms pulses: refused at the paper's 5 ms limit
    with pytest.raises(ParameterError, match="5 ms"):
        switching_controller(schedule="pwm", duty=0.5, pwm_period_ms=4.0)
    # allowed on purpose: the armature (full stroke 3.5 ms) then turns in mid-stroke, partly open
    mod = Modulation("pwm", duty=0.5, pwm_period_s=4e-3, min_command_s=1e-3)
    frac = capacity_fraction(mod, 0.1)
    assert 0.1 < frac < 0.5
    # at the 5 ms limit a 10 ms carrier opens fully in every pulse: the same as 5 ms spread pulses
    assert capacity_fraction(Modulation("pwm", 0.5, pwm_period_s=10e-3), 0.1) == pytest.approx(10 * 4.25e-3 / 0.1)


def test_former_pwm_period_option_is_the_pwm_schedule():
    m = run_scenario("position", duration_s=1.0, duty=0.2, pwm_period_s=0.025).metrics
    assert m["schedule"] == "pwm" and m["valve_capacity_fraction"] == pytest.approx(0.17, abs=1e-6)


@pytest.mark.parametrize("kw", [{"duty": 0.02}, {"schedule": "spread", "duty": 0.02}, {"schedule": "nope"}])
def test_bad_schedules_are_parameter_errors(kw):
    with pytest.raises(ParameterError):
        switching_controller(**kw)


def test_block_settles_where_spread_pulses_limit_cycle():
    # the finding on identical targets and noise: the spread pulses land after the frame the next
    # decision reads, so the loop acts on a moving tip; the block is over before that frame is taken
    act = paper_actuator()
    _, block, _ = position_statistics(act, switching_controller(schedule="block"), repeats=12, seed=3)
    _, spread, _ = position_statistics(act, switching_controller(schedule="spread"), repeats=12, seed=3)
    assert block["settled_fraction"] > spread["settled_fraction"] + 0.4
    assert block["final_error_mm_p50"] < 0.5 < spread["final_error_mm_p50"]


def test_statistics_report_median_p95_settled_and_luck():
    runs, s, logs = position_statistics(paper_actuator(), switching_controller(duty=0.05), repeats=6, seed=1)
    assert len(runs) == 6 and len(logs) == 2 and runs["seed"].tolist() == [1, 2, 3, 4, 5, 6]
    assert s["final_error_mm_p50"] == pytest.approx(np.percentile(runs["final_error_mm"], 50))
    assert s["final_error_mm_p95"] == pytest.approx(np.percentile(runs["final_error_mm"], 95))
    assert s["settled_fraction"] == pytest.approx(runs["settled"].mean())
    assert not s["enough_runs_for_findings"]  # fewer than 50 runs
    # one 5 ms pulse moves the paper actuator's tip 2-5 mm, more than twice the 0.5 mm dead band
    assert all(2.0 < v < 6.0 for v in s["tip_step_per_period_mm"])
    assert s["settling_by_luck"]
    # targets from the paper's operating pressures, 100-250 kPa
    assert runs["target_pressure_kPa"].between(100, 250).all()


# -------------------------------------------------------------------------------------------- scenarios
@pytest.mark.parametrize("name", SCENARIOS)
def test_every_scenario_runs_and_plots(name, tmp_path):
    res = run_scenario(name, duration_s=1.5)
    assert res.name == name and len(res.log) > 100
    assert "actuator" in res.metrics and res.metrics["actuator"].startswith("paper linear")
    assert res.metrics["sim_wall_s"] > 0 and res.metrics["realtime_factor"] > 0
    assert res.provenance["scenario"] == name and res.provenance["actuator"]["pressure_Pa"][0] == 0.0
    out = res.plot(tmp_path / f"{name}.png")
    assert out.stat().st_size > 5000


def test_scenario_with_design(design_json):
    res = run_scenario("position", design=design_json, duration_s=1.0)
    assert res.metrics["actuator"] == str(design_json)
    assert len(res.metrics["final_error_mm"]) == 2
    assert len(res.provenance["actuator"]["design_sha256"]) == 64


def test_position_repeats_scenario(tmp_path):
    res = run_scenario("position", duration_s=2.0, repeats=3, seed=7)
    m = res.metrics
    for k in ("final_error_mm_p50", "final_error_mm_p95", "settled_fraction", "tip_step_per_period_mm"):
        assert k in m
    assert len(res.tables["runs"]) == 3
    assert res.plot(tmp_path / "r.png").stat().st_size > 5000


def test_unknown_scenario():
    with pytest.raises(InputError, match="unknown scenario"):
        run_scenario("nope")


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
        lambda: run_scenario("chirp", duration_s=1e7),
    ],
)
def test_bad_durations_are_parameter_errors(call):
    with pytest.raises(ParameterError) as e:
        call()
    assert e.value.name in ("duration_s", "hold_s")


def test_statistics_targets_stay_on_the_rising_branch_of_the_tip_map():
    # the paper's linear angle map: tip y = L (1 - cos t) / t peaks where t sin t = 1 - cos t, i.e.
    # tan(t / 2) = t: t = 2.3311 rad (by hand), at 2.3311 / (pi / 2) * 300 kPa = 445 kPa
    lin = paper_actuator()
    assert lin.max_tip_y_pressure() == pytest.approx(2.3311 / (math.pi / 2) * 300e3, rel=2e-3)
    assert target_range(lin) == (100e3, 250e3)  # untouched
    # the FEM-corrected design tube curls back past 200 kPa: the 100-250 kPa range is cut there
    des = load_actuator(data_path("design", "design.json"))
    lo, hi = target_range(des)
    assert lo == 100e3 and hi == pytest.approx(des.max_tip_y_pressure()) and hi < 250e3
    p, y = draw_targets(des, 200, 0)
    assert p.max() <= hi
    assert np.allclose(des.pressure_for_tip_y(y), p, rtol=1e-3, atol=50.0)  # one pose per target
