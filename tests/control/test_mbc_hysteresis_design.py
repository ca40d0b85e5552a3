"""Model-based chirp commands, the Prandtl-Ishlinskii hysteresis and the design file as the drive reads it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from control.formats.designfile import load_actuator
from control.models.hysteresis import PIHysteresis, default_pi, fit_pi
from control.scenarios.run import run_scenario
from hea_core.errors import ValidationError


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


def test_play_operator_by_hand():
    h = PIHysteresis(0.0, (10.0,), (1.0,))
    y, _ = h.apply([0, 5, 20, 15, 5, 0, 12])
    # play of width 10: stays 0 until 10, follows p - 10, holds on reversal until p + 10 < y
    assert y.tolist() == [0, 0, 10, 10, 10, 10, 10]
    y2, _ = h.apply([0, 30, 0])
    assert y2.tolist() == [0, 20, 10]


def test_effective_pressure_by_hand():
    # p_eff = w0 p + w1 F_10[p]: [0, 30, 0] -> play [0, 20, 10] -> 0.5 p + 0.5 play = [0, 25, 5]
    h = PIHysteresis(0.5, (10.0,), (0.5,))
    y, st = h.apply([0.0, 30.0, 0.0])
    assert y.tolist() == [0.0, 25.0, 5.0] and st.tolist() == [10.0]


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
