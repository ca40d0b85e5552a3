"""Orifice (eq. 1), valve armature and parameter checks against hand-worked values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from control.orifice import kv_from_orifice, orifice_dflow_ddp, orifice_flow
from control.params import DriveParams, ValveTiming
from control.valve import V_OP, V_SIZE, pulse_open_integral, valve_init, valve_step
from hea_core.errors import ParameterError


def test_kv_of_the_papers_orifice():
    # Kv = Cd pi d^2/4 sqrt(2/rho) = 0.65 * 3.8485e-7 m^2 * 0.044766 = 1.1198e-8
    assert kv_from_orifice(0.7e-3, 0.65, 998.0) == pytest.approx(1.1198e-8, rel=1e-4)


@pytest.mark.parametrize(
    "kw,name",
    [
        ({"cd": 1.2}, "cd"),
        ({"cd": 0.0}, "cd"),
        ({"diameter_m": -1e-3}, "diameter_m"),
        ({"rho_kg_per_m3": 0.0}, "rho_kg_per_m3"),
    ],
)
def test_bad_orifice_parameters(kw, name):
    args = {"diameter_m": 0.7e-3, "cd": 0.65, "rho_kg_per_m3": 998.0, **kw}
    with pytest.raises(ParameterError) as e:
        kv_from_orifice(**args)
    assert e.value.name == name


def test_turbulent_branch_hand_value():
    # 1e-8 * sqrt(400 kPa) = 1e-8 * 632.456 = 6.32456e-6 m^3/s
    assert orifice_flow(1e-8, 500e3, 100e3, 1e3) == pytest.approx(6.324555e-6, rel=1e-6)
    assert orifice_flow(1e-8, 100e3, 500e3, 1e3) == pytest.approx(-6.324555e-6, rel=1e-6)


def test_laminar_branch_hand_value():
    # dp = p_tr/2: Kv dp / (2 sqrt(p_tr)) (3 - 1/2) = 1e-8 * 500 / (2 * 31.6228) * 2.5 = 1.97642e-7
    assert orifice_flow(1e-8, 500.0, 0.0, 1e3) == pytest.approx(1.976424e-7, rel=1e-6)


@pytest.mark.parametrize("p_tr", [10.0, 1e3, 3e4])
def test_c1_continuity_at_p_tr(p_tr):
    kv = 1.1e-8
    eps = p_tr * 1e-7
    for sign in (1.0, -1.0):
        q_in = orifice_flow(kv, sign * (p_tr - eps), 0.0, p_tr)
        q_out = orifice_flow(kv, sign * (p_tr + eps), 0.0, p_tr)
        assert q_in == pytest.approx(q_out, rel=1e-6)
        s_in = orifice_dflow_ddp(kv, sign * (p_tr - eps), p_tr)
        s_out = orifice_dflow_ddp(kv, sign * (p_tr + eps), p_tr)
        assert s_in == pytest.approx(s_out, rel=1e-6)
        # both equal Kv / (2 sqrt(p_tr)); the numerical slope agrees
        assert s_out == pytest.approx(kv / (2 * math.sqrt(p_tr)), rel=1e-6)
    h = p_tr * 1e-4
    num = (orifice_flow(kv, p_tr + h, 0, p_tr) - orifice_flow(kv, p_tr - h, 0, p_tr)) / (2 * h)
    assert num == pytest.approx(kv / (2 * math.sqrt(p_tr)), rel=1e-3)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6), st.floats(1.0, 5e4))
def test_orifice_is_odd_and_monotone(p1, p2, p_tr):
    q = orifice_flow(1e-8, p1, p2, p_tr)
    assert math.isfinite(q)
    assert orifice_flow(1e-8, p2, p1, p_tr) == pytest.approx(-q, abs=1e-20)
    assert q * (p1 - p2) >= 0
    assert orifice_flow(1e-8, p1 + 10.0, p2, p_tr) >= q


def test_orifice_rejects_bad_p_tr_and_opening():
    with pytest.raises(ParameterError):
        orifice_flow(1e-8, 1e5, 0, 0.0)
    with pytest.raises(ParameterError):
        orifice_flow(1e-8, 1e5, 0, 1e3, op=1.5)


def _run_valve(cmd, dt, tim: ValveTiming):
    vs = np.zeros(V_SIZE)
    valve_init(vs, 0, 0.0)
    t_arr = tim.as_array()
    mean, end = [], []
    for k, u in enumerate(cmd):
        mean.append(valve_step(vs, 0, float(u), k * dt, dt, *t_arr))
        end.append(vs[V_OP])
    return np.array(mean), np.array(end)


def test_pulse_integral_with_dynamics():
    # 5 ms pulse, t_do 1.5, t_mo 2.0, t_dc 1.0, t_mc 1.5 ms: 5 + 1 - 1.5 - 1 + 0.75 = 4.25 ms
    tim = ValveTiming()
    assert pulse_open_integral(5e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3) == pytest.approx(4.25e-3)
    dt = 1e-4
    cmd = np.zeros(200)
    cmd[:50] = 1
    mean, end = _run_valve(cmd, dt, tim)
    assert mean.sum() * dt == pytest.approx(4.25e-3, rel=1e-9)
    # fully open from 3.5 ms to 6.0 ms, closed from 7.5 ms
    assert end[36] == 1.0 and end[59] == 1.0 and end[75] == 0.0
    assert end[14] == 0.0  # still in the opening delay at 1.5 ms


@pytest.mark.parametrize("T_ms", [0.5, 1.0, 1.8, 2.0, 2.2, 2.5, 3.0, 5.0])
@pytest.mark.parametrize("stick_ms", [0.5, 3.0])
def test_pulse_integral_matches_the_armature_model(T_ms, stick_ms):
    # short pulses: within the opening delay nothing moves (1.0 ms), mid-stroke turns (1.8-2.2 ms), and
    # pulses whose closing would start before the sticking time has passed at the open stop (2.5, 3.0 ms)
    tim = ValveTiming(1.5e-3, 2e-3, 1e-3, 1.5e-3, stick_ms * 1e-3)
    dt = 1e-5
    cmd = np.zeros(1200)
    cmd[: int(round(T_ms * 1e-3 / dt))] = 1
    mean, _ = _run_valve(cmd, dt, tim)
    expected = pulse_open_integral(T_ms * 1e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3, stick_ms * 1e-3)
    assert mean.sum() * dt == pytest.approx(expected, rel=1e-6, abs=1e-9)


def test_ideal_valve_follows_the_command():
    mean, end = _run_valve(np.array([0, 1, 1, 0, 1, 0]), 1e-4, ValveTiming.ideal())
    assert mean.tolist() == [0, 1, 1, 0, 1, 0]


def test_sticking_time_delays_a_quick_reopening():
    # close at 10 ms; arrives closed at 10 + 1 + 1.5 = 12.5 ms; reopen commanded at 12.5 ms:
    # opening starts at max(12.5 + 1.5, 12.5 + stick 3) = 15.5 ms instead of 14 ms
    tim = ValveTiming(1.5e-3, 2e-3, 1e-3, 1.5e-3, 3e-3)
    cmd = np.zeros(300)
    cmd[:100] = 1
    cmd[125:] = 1
    _, end = _run_valve(cmd, 1e-4, tim)
    assert end[124] == 0.0
    assert end[154] < 1e-9 and end[156] == pytest.approx(0.1)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 1), min_size=5, max_size=200), st.tuples(*[st.floats(0.0, 5e-3)] * 5))
def test_opening_stays_in_0_1(cmd, times):
    mean, end = _run_valve(np.array(cmd), 2e-4, ValveTiming(*times))
    assert np.all((mean >= 0) & (mean <= 1)) and np.all((end >= 0) & (end <= 1))


@pytest.mark.parametrize(
    "kw,name",
    [
        ({"line_volume_m3": -1e-6}, "line_volume_m3"),
        ({"p_tr_Pa": 0.0}, "p_tr_Pa"),
        ({"kv_hp": -1.0}, "kv_hp"),
        ({"tank_fill_m3": 1.0}, "tank_fill_m3"),
        ({"acc_gas_volume_m3": 0.0}, "acc_gas_volume_m3"),
        ({"valve_hp": ValveTiming(-1e-3)}, "valve_hp.delay_open_s"),
        ({"pump_efficiency": 1.5}, "pump_efficiency"),
    ],
)
def test_bad_drive_parameters_raise(kw, name):
    with pytest.raises(ParameterError) as e:
        DriveParams(**kw).validate()
    assert e.value.name == name
