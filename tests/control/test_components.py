"""Each component's compiled law against a case worked by hand (the functions the plant itself inlines)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from control.components.accumulator import supply_node, supply_pressure, supply_volume
from control.components.actuator import actuator_node, actuator_pressure, linear_table
from control.components.orifice import kv_from_orifice, orifice_dflow_ddp, orifice_flow, orifice_q
from control.components.pressure_switch import switch_state
from control.components.pump import motor_alpha, motor_speed, pump_flow
from control.components.tank import tank_step, tank_supplies
from control.components.valve import V_SIZE, V, pulse_open_integral, valve_at_rest, valve_init, valve_step
from control.plant.params import DriveParams, ValveTiming
from hea_core.errors import ParameterError


# --------------------------------------------------------------------------------------- orifice, eq. (1)
def test_kv_of_the_papers_orifice():
    # Kv = Cd pi d^2/4 sqrt(2/rho) = 0.65 * 3.8485e-7 m^2 * 0.044766 = 1.1198e-8
    assert kv_from_orifice(0.7e-3, 0.65, 998.0) == pytest.approx(1.1198e-8, rel=1e-4)


@pytest.mark.parametrize(
    "kw,name",
    [
        ({"cd": 1.03}, "cd"),  # 0.65 x 1.58: no valve seat has it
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
    assert orifice_q(1e-8, 500e3, 100e3, 1e3) == pytest.approx(6.324555e-6, rel=1e-9)
    assert orifice_q(1e-8, 100e3, 500e3, 1e3) == pytest.approx(-6.324555e-6, rel=1e-9)


def test_laminar_branch_hand_value():
    # dp = p_tr/2: Kv dp / (2 sqrt(p_tr)) (3 - 1/2) = 1e-8 * 500 / (2 * 31.6228) * 2.5 = 1.97642e-7
    assert orifice_q(1e-8, 500.0, 0.0, 1e3) == pytest.approx(1.976424e-7, rel=1e-6)
    # slope at dp = 0: 1.5 Kv / sqrt(p_tr) = 4.7434e-10 m^3/(s Pa)
    h = 1e-3
    assert (orifice_q(1e-8, h, -h, 1e3)) / (2 * h) == pytest.approx(1.5e-8 / math.sqrt(1e3), rel=1e-6)


@pytest.mark.parametrize("p_tr", [10.0, 1e3, 3e4])
def test_transition_is_c1(p_tr):
    kv = 1.1e-8
    eps = p_tr * 1e-7
    for sign in (1.0, -1.0):
        q_in = orifice_q(kv, sign * (p_tr - eps), 0.0, p_tr)
        q_out = orifice_q(kv, sign * (p_tr + eps), 0.0, p_tr)
        # both branches give Kv sqrt(p_tr) at the transition
        assert q_in == pytest.approx(sign * kv * math.sqrt(p_tr), rel=1e-6)
        assert q_out == pytest.approx(q_in, rel=1e-6)
        s_in = orifice_dflow_ddp(kv, sign * (p_tr - eps), p_tr)
        s_out = orifice_dflow_ddp(kv, sign * (p_tr + eps), p_tr)
        assert s_in == pytest.approx(s_out, rel=1e-6)
        assert s_out == pytest.approx(kv / (2 * math.sqrt(p_tr)), rel=1e-6)
    # the branches switch exactly at p_tr: 2 % either side each branch's own formula, by hand
    assert orifice_q(kv, 1.02 * p_tr, 0.0, p_tr) == pytest.approx(kv * math.sqrt(1.02 * p_tr), rel=1e-12)
    assert orifice_q(kv, 0.98 * p_tr, 0.0, p_tr) == pytest.approx(kv * math.sqrt(p_tr) * 0.98 * 2.02 / 2, rel=1e-12)
    # the compiled law's own slopes either side of p_tr: Kv / (2 sqrt(p_tr))
    h = p_tr * 1e-4
    for c in (p_tr - 2 * h, p_tr + 2 * h):
        num = (orifice_q(kv, c + h, 0, p_tr) - orifice_q(kv, c - h, 0, p_tr)) / (2 * h)
        assert num == pytest.approx(kv / (2 * math.sqrt(p_tr)), rel=2e-3)


def test_vectorised_front_end_is_the_compiled_law():
    p1 = np.array([500e3, 500.0, -2e3])
    q = orifice_flow(1e-8, p1, 0.0, 1e3, op=0.5)
    assert q == pytest.approx([0.5 * orifice_q(1e-8, float(v), 0.0, 1e3) for v in p1], rel=1e-15)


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


def test_drive_refuses_a_flow_factor_no_seat_can_have():
    # the old mismatch put +58 % on the plant's LP orifice: Cd 1.03
    with pytest.raises(ParameterError, match="discharge coefficient of 1.03") as e:
        DriveParams(kv_lp=1.58 * kv_from_orifice(0.7e-3, 0.65)).validate()
    assert e.value.name == "kv_lp"
    DriveParams(kv_lp=kv_from_orifice(0.7e-3, 0.8)).validate()  # the physical limit itself is accepted


# ------------------------------------------------------------------------------------------ valve armature
def _run_valve(cmd, dt, tim: ValveTiming):
    vs = np.zeros(V_SIZE)
    valve_init(vs, 0, 0.0)
    t_arr = tim.as_array()
    mean, end = [], []
    for k, u in enumerate(cmd):
        mean.append(valve_step(vs, 0, float(u), k * dt, dt, *t_arr))
        end.append(vs[V.opening])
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
    # (end[k] is the opening at (k + 1) dt) fully open from 3.5 ms to 6.0 ms, closed from 7.5 ms
    assert end[33] < 1.0 and end[34] == 1.0 and end[59] == 1.0 and end[60] < 1.0 and end[74] == 0.0
    assert end[14] == 0.0  # still in the opening delay at 1.5 ms
    assert end[24] == pytest.approx(0.5)  # half-way at 1.5 + 1.0 ms (2 ms stroke)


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


def test_pulse_integral_hand_cases():
    # mid-stroke turn: T = 2 ms -> closing starts at 3 ms at opening h = (3 - 1.5)/2 = 0.75;
    # integral = h (3 - 1.5)/2 + h^2 t_mc/2 = 0.5625 + 0.421875 = 0.984375 ms
    assert pulse_open_integral(2e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3) == pytest.approx(0.984375e-3)
    # sticking: T = 2.6 ms with stick 3 ms: full at 3.5 ms, held until 6.5 ms instead of 3.6 ms
    assert pulse_open_integral(2.6e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3, 3e-3) == pytest.approx(
        (6.5 - 1.5 - 1.0 + 0.75) * 1e-3
    )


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


def test_at_rest_only_at_the_commanded_stop():
    vs = np.zeros(V_SIZE)
    valve_init(vs, 0, 0.0)
    assert valve_at_rest(vs, 0, 0.0) and not valve_at_rest(vs, 0, 1.0)
    valve_step(vs, 0, 1.0, 0.0, 1e-4, *ValveTiming().as_array())
    assert not valve_at_rest(vs, 0, 1.0)  # pending opening


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 1), min_size=5, max_size=200), st.tuples(*[st.floats(0.0, 5e-3)] * 5))
def test_opening_stays_in_0_1(cmd, times):
    mean, end = _run_valve(np.array(cmd), 2e-4, ValveTiming(*times))
    assert np.all((mean >= 0) & (mean <= 1)) and np.all((end >= 0) & (end <= 1))


# -------------------------------------------------------------------------------------- pump and DC motor
def test_pump_delivery_hand_values():
    # falling line: 3.6 l/min (6e-5 m^3/s) to zero at 1.2 MPa; at 300 kPa 4.5e-5 m^3/s (power cap 7.2e-5)
    assert pump_flow(1.0, 300e3, 6e-5, 1.2e6, 21.6) == pytest.approx(4.5e-5, rel=1e-12)
    # power cap: 10 W at 600 kPa gives 1.667e-5 m^3/s, below the line's 3e-5
    assert pump_flow(1.0, 600e3, 6e-5, 1.2e6, 10.0) == pytest.approx(10.0 / 600e3, rel=1e-12)
    assert pump_flow(0.5, 300e3, 6e-5, 1.2e6, 21.6) == pytest.approx(2.25e-5, rel=1e-12)  # half speed
    assert pump_flow(1.0, 1.3e6, 6e-5, 1.2e6, 21.6) == 0.0  # beyond stall: nothing, never negative


def test_motor_speed_is_the_exact_first_order_lag():
    dt, tau = 1e-4, 0.05
    a = motor_alpha(dt, tau)
    s = 0.0
    for _ in range(500):  # 50 ms = one time constant
        s = motor_speed(s, 1.0, a)
    assert s == pytest.approx(1 - math.exp(-1.0), rel=1e-9)
    assert motor_speed(1.0 - 5e-5, 1.0, a) == 1.0  # within 1e-4 of the end: taken as there
    assert motor_speed(0.3, 0.0, a) == pytest.approx(0.3 * a, rel=1e-12)


# ------------------------------------------------------------------------------------------ pressure switch
def test_pressure_switch_band():
    off, on = 600e3, 550e3
    assert switch_state(1.0, 599.9e3, off, on) == 1.0
    assert switch_state(1.0, 600e3, off, on) == 0.0  # stops at the upper limit
    assert switch_state(0.0, 560e3, off, on) == 0.0  # inside the band it stays off
    assert switch_state(0.0, 550.1e3, off, on) == 0.0
    assert switch_state(0.0, 550e3, off, on) == 1.0  # restarts only at the lower limit
    assert switch_state(1.0, 560e3, off, on) == 1.0  # and inside the band it stays on


# -------------------------------------------------------------------------------------- accumulator + line
P_ATM = 101325.0
ACC = dict(c_line=20e-6 / 0.3e9, v_gas=0.16e-3, p_pre_abs=250e3 + P_ATM, n=1.4, p_atm=P_ATM)


def _gas_fluid(p_gauge, v0=0.16e-3, p0_abs=250e3 + P_ATM, n=1.4):
    """Fluid in the accumulator at gauge p, by hand from p V^n = p0 V0^n (absolute pressures)."""
    return v0 - v0 * (p0_abs / (p_gauge + P_ATM)) ** (1 / n)


def test_accumulator_volume_step_against_the_gas_law():
    a = ACC
    v1, dv1 = supply_volume(400e3, *a.values())
    v2, dv2 = supply_volume(500e3, *a.values())
    line = 20e-6 / 0.3e9
    # 400 -> 500 kPa: gas 0.16 l * ((351.325/501.325)^(1/1.4) - (351.325/601.325)^(1/1.4))
    # = 0.16 l * (0.775723 - 0.681217) = 15.121 ml, line 20 ml / 0.3 GPa * 100 kPa = 0.0067 ml
    hand = _gas_fluid(500e3) - _gas_fluid(400e3) + line * 100e3
    assert v2 - v1 == pytest.approx(hand, rel=1e-12)
    assert v2 - v1 == pytest.approx(15.1277e-6, rel=1e-4)
    # the derivative is the compliance: V0/(n p) (p0/p)^(1/n) + V_line/beta
    p_abs = 400e3 + P_ATM
    assert dv1 == pytest.approx(0.16e-3 / (1.4 * p_abs) * ((250e3 + P_ATM) / p_abs) ** (1 / 1.4) + line, rel=1e-12)
    # a volume step of 1 ml from 500 kPa: the pressure that holds it, from the gas law and the line
    # (Newton stops within 0.05 Pa: the state is the volume, the pressure is refined every step)
    p = supply_pressure(v2 + 1e-6, 500e3, *a.values())
    assert _gas_fluid(p) + line * p == pytest.approx(v2 + 1e-6, rel=1e-7)
    assert p - 500e3 == pytest.approx(1e-6 / dv2, rel=0.02)  # 7.8 kPa


def test_below_the_precharge_only_the_line_takes_fluid():
    v, dv = supply_volume(100e3, *ACC.values())
    assert v == pytest.approx(20e-6 / 0.3e9 * 100e3, rel=1e-12) and dv == pytest.approx(20e-6 / 0.3e9)


def test_supply_node_integrates_its_port_flows():
    v0, _ = supply_volume(500e3, *ACC.values())
    v, p = supply_node(v0, 500e3, 6e-5, 1e-5, 1e-4, *ACC.values())
    assert v - v0 == pytest.approx((6e-5 - 1e-5) * 1e-4, rel=1e-12)
    assert supply_volume(p, *ACC.values())[0] == pytest.approx(v, rel=1e-9)
    assert supply_node(v0, 500e3, 0.0, 0.0, 1e-4, *ACC.values()) == (v0, 500e3)


# -------------------------------------------------------------------------------------- actuator p(V), node
def test_linear_actuator_is_p_equals_c_a_v_everywhere():
    v_tab, p_tab = linear_table(3.3e11)
    for v in (0.0, 1e-7, 2e-6, 3e-6, -1e-7):  # inside, beyond the table (extrapolation), below
        p, _ = actuator_pressure(v, v_tab, p_tab, 0.0)
        assert p == pytest.approx(3.3e11 * v, rel=1e-12, abs=1e-9)


def test_tabulated_actuator_hand_values():
    v_tab = np.array([0.0, 1e-7, 3e-7])
    p_tab = np.array([0.0, 50e3, 100e3])  # softening: 5e11 then 2.5e11 Pa/m^3
    assert actuator_pressure(0.5e-7, v_tab, p_tab, 1.0)[0] == pytest.approx(25e3)
    assert actuator_pressure(2e-7, v_tab, p_tab, 0.0)[0] == pytest.approx(75e3)
    assert actuator_pressure(4e-7, v_tab, p_tab, 0.0)[0] == pytest.approx(125e3)  # end slope


def test_actuator_node_integrates_q_hp_minus_q_lp():
    v_tab, p_tab = linear_table(3.3e11)
    v, p, _ = actuator_node(1e-7, 3.3e4, 0, 2e-6, 0.5e-6, 1e-3, v_tab, p_tab)
    assert v == pytest.approx(1e-7 + 1.5e-9, rel=1e-12)
    assert p == pytest.approx(3.3e11 * v, rel=1e-12)
    assert actuator_node(1e-7, 3.3e4, 0, 1e-6, 1e-6, 1e-3, v_tab, p_tab)[:2] == (1e-7, 3.3e4)


# --------------------------------------------------------------------------------------------------- tank
def test_tank():
    assert tank_step(1e-4, 2e-6, 5e-6, 1e-3) == pytest.approx(1e-4 - 3e-9, rel=1e-12)
    assert tank_supplies(1e-9) and not tank_supplies(0.0)


# -------------------------------------------------------------------------------------------- parameters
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
