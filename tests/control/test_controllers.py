"""Model-based pressure control, identification of Kv, hysteresis, design file."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from control import plant
from control.designfile import load_actuator
from control.experiments import run_scenario
from control.hysteresis import PIHysteresis, default_pi, fit_pi
from control.identify import identify_kv
from control.mbc import MBCParams
from control.params import C_A_PAPER, KV_PAPER, DriveParams
from control.simulator import Drive, log_frame
from hea_core.errors import InputError, ParameterError, ValidationError


def _decide(p_hat, p_ref, tol=10e3):
    m = MBCParams(tol_Pa=tol)
    C, cV, cP, _ = m.arrays(1e-3)
    cs = m.initial_state(p_hat)
    x = np.zeros(plant.X_SIZE)
    plant.mbc_decide(x, C, cV, cP, cs, p_ref)
    return int(cs[plant.CS_UHP]), int(cs[plant.CS_ULP]), cs[plant.CS_PHAT]


def test_mbc_decisions_by_hand():
    # from 150 kPa at the assumed 575 kPa supply, pressures held over the period (the paper's
    # assumption), a 5 ms HP pulse predicts C_A Kv sqrt(425 kPa) T = 3.3e11 * 1.1198e-8 * 651.9 * 0.005
    # = 12.05 kPa (the exact sqrt law would give 11.95 kPa)
    u_hp, u_lp, p = _decide(150e3, 170e3)
    assert (u_hp, u_lp) == (1, 0)
    assert p - 150e3 == pytest.approx(C_A_PAPER * KV_PAPER * np.sqrt(425e3) * 5e-3, rel=1e-9)
    assert p - 150e3 == pytest.approx(12.05e3, rel=1e-3)
    assert _decide(150e3, 158e3)[:2] == (0, 0)  # inside the 10 kPa tolerance: hold
    assert _decide(150e3, 130e3)[:2] == (0, 1)  # LP
    assert _decide(150e3, 162e3, tol=0.0)[:2] == (1, 0)
    assert _decide(150e3, 155e3, tol=0.0)[:2] == (0, 0)  # closer to staying than to a +12 kPa pulse


def test_chirp_commands_are_never_shorter_than_5_ms():
    res = run_scenario("chirp", duration_s=4.0)
    assert res.metrics["min_command_ms"] >= 5.0
    for c in ("u_hp", "u_lp"):
        u = np.concatenate([[0], res.log[c].to_numpy(), [0]])
        d = np.diff(u)
        runs = np.flatnonzero(d == -1) - np.flatnonzero(d == 1)
        assert runs.min() >= 5
    assert res.metrics["valve_switches"] > 10
    assert res.metrics["rms_error_kPa"] < 15.0


def test_mismatch_raises_error_and_identification_corrects_it():
    res = run_scenario("chirp-mismatch", duration_s=6.0)
    m = res.metrics
    assert m["identified_factor_hp"] == pytest.approx(1.08, rel=0.02)
    assert m["identified_factor_lp"] == pytest.approx(1.58, rel=0.02)
    matched = run_scenario("chirp", duration_s=6.0).metrics["rms_error_kPa"]
    assert m["rms_error_before_kPa"] > 1.5 * matched
    assert m["rms_error_after_kPa"] < 0.6 * m["rms_error_before_kPa"]


def _logged_response(factors, seconds=4.0, noise_Pa=0.0, seed=0):
    true = DriveParams(kv_hp=KV_PAPER * factors[0], kv_lp=KV_PAPER * factors[1])
    d = Drive(true, p_A0=100e3)
    rng = np.random.default_rng(seed)
    n = int(seconds * 200)
    u = rng.choice([-1, 0, 0, 1], n).repeat(5)  # random 5 ms decisions
    cmd = np.zeros((u.size, 2))
    cmd[u > 0, 0] = 1
    cmd[u < 0, 1] = 1
    cmd[0] = 0
    df = log_frame(d.run_commands(cmd, 1e-3))
    df["pressure_kPa"] += rng.normal(0, noise_Pa / 1e3, len(df))
    return df


@pytest.mark.parametrize("factors", [(1.08, 1.58), (0.9, 1.2)])
def test_identification_recovers_known_factors(factors):
    res = identify_kv(_logged_response(factors, noise_Pa=200.0))
    assert res.factor_hp == pytest.approx(factors[0], rel=0.02)
    assert res.factor_lp == pytest.approx(factors[1], rel=0.02)
    assert res.rms_residual_Pa < 400.0


def test_identification_input_errors():
    df = _logged_response((1.0, 1.0), seconds=0.5)
    with pytest.raises(InputError, match="missing column"):
        identify_kv(df.drop(columns=["supply_kPa"]))
    bad = df.astype({"u_hp": float})
    bad.loc[7, "u_hp"] = 0.5
    with pytest.raises(InputError) as e:
        identify_kv(bad, file="log.csv")
    assert e.value.row == 9 and e.value.column == "u_hp"
    with pytest.raises(ParameterError):
        identify_kv(df, kv0=(-1.0, KV_PAPER))


def test_play_operator_by_hand():
    h = PIHysteresis(0.0, (10.0,), (1.0,))
    y, _ = h.apply([0, 5, 20, 15, 5, 0, 12])
    # play of width 10: stays 0 until 10, follows p - 10, holds on reversal until p + 10 < y
    assert y.tolist() == [0, 0, 10, 10, 10, 10, 10]
    y2, _ = h.apply([0, 30, 0])
    assert y2.tolist() == [0, 20, 10]


def test_pi_loop_is_path_dependent_and_identifiable():
    h = default_pi()
    up = np.linspace(0, 300e3, 61)
    seq = np.concatenate([up, up[::-1], up])
    y, _ = h.apply(seq)
    # at 150 kPa: loading and unloading branches differ by up to the loop width (12 kPa)
    i_up, i_down = 30, 61 + 30
    assert seq[i_up] == seq[i_down] == 150e3
    gap = y[i_down] - y[i_up]
    assert 5e3 < gap <= 12e3 + 1e-6
    fit = fit_pi(seq, y, h.r_Pa)
    assert fit.w0 == pytest.approx(h.w0, abs=1e-6)
    assert np.allclose(fit.weights, h.weights, atol=1e-6)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(0, 5e5), min_size=2, max_size=40))
def test_pi_output_bounded_by_input_envelope(seq):
    h = default_pi()
    y, _ = h.apply(seq)
    assert np.all(np.isfinite(y))
    # each play output stays within +-r of the input, so |p_eff - p| <= sum w_i r_i (= 6 kPa)
    assert np.all(np.abs(y - np.asarray(seq)) <= np.dot(h.weights, h.thresholds) + 1e-6)


def test_design_file_loads_and_validates(design_json, tmp_path):
    act = load_actuator(design_json)
    assert act.pressure(200e3 / 3.3e11 * 1.5) == pytest.approx(200e3, rel=1e-9)
    ang, x, y = act.tip(400e3)
    assert np.degrees(ang) == pytest.approx(80.0)
    ang_l, _, _ = act.tip(400e3, payload_kg=0.01)
    assert np.degrees(ang_l) == pytest.approx(72.0)  # the payload table
    doc = json.loads(design_json.read_text())
    doc["schema"] = "other/9"
    doc["tables"]["volume_m3"][3] = 0.0
    del doc["design"]["length_m"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(ValidationError) as e:
        load_actuator(bad)
    cols = {p.column for p in e.value.problems}
    assert {"schema", "design.length_m", "tables.volume_m3"} <= cols
    assert str(bad) in str(e.value)


def test_bundled_design_loads_with_its_own_payload_grids():
    from hea_core.paths import data_path

    path = data_path("design", "design.json")
    if not path.is_file():
        pytest.skip("no bundled design.json yet")
    act = load_actuator(path)
    # p(V) increasing; the tip tables are the design's; a payload table lowers the tip at 200 kPa
    assert np.all(np.diff(act.pressure_Pa) > 0) and act.pressure(0.0) == pytest.approx(0.0, abs=1e-6)
    if 0.01 in act.payload_tables:
        assert act.tip(200e3, 0.01)[2] < act.tip(200e3, 0.0)[2]
