"""The assembled drive: hand-calculated pulses, volume conservation and invariants, the independent
solve_ivp reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from control.components.accumulator import supply_volume
from control.components.valve import pulse_open_integral
from control.plant import loop
from control.plant.drive import Drive
from control.plant.params import C_A_PAPER, KV_PAPER, DriveParams, ValveTiming
from control.plant.reference import simulate_reference

# a stiff supply (10 l of gas) holds 600 kPa during a pulse; at 600 kPa the switch keeps the motor off
STIFF = dict(acc_gas_volume_m3=1e-2)


def _rise(open_integral_s, p0=150e3, ps=600e3):
    """Hand calculation: with constant supply and p_A = C_A V, d sqrt(ps - p)/dt = -C_A Kv op / 2."""
    s = math.sqrt(ps - p0) - C_A_PAPER * KV_PAPER / 2 * open_integral_s
    return ps - s * s - p0


def _pulse(params):
    d = Drive(params, p_A0=150e3, p_S0=600e3)
    cmd = np.zeros((20, 2))
    cmd[:5, 0] = 1
    log = d.run_commands(cmd, 1e-3)
    return log[-1, loop.L.pressure_Pa] - 150e3, d


def test_single_ideal_pulse_matches_eq1():
    rise, d = _pulse(DriveParams(valve_hp=ValveTiming.ideal(), valve_lp=ValveTiming.ideal(), **STIFF))
    # sqrt(450e3) - 3.3e11 * 1.1198e-8 / 2 * 0.005 = 670.820 - 9.2385 -> rise 12.31 kPa
    assert _rise(5e-3) == pytest.approx(12.31e3, rel=1e-3)
    # Euler at 0.1 ms and the 10 l accumulator's small sag: within 3 Pa of the hand value
    assert rise == pytest.approx(_rise(5e-3), abs=3.0)
    assert d.supply_Pa == pytest.approx(600e3, abs=100.0)


def test_pulse_with_valve_dynamics_gives_less_by_the_timing_integral():
    ideal, _ = _pulse(DriveParams(valve_hp=ValveTiming.ideal(), valve_lp=ValveTiming.ideal(), **STIFF))
    dyn, _ = _pulse(DriveParams(**STIFF))
    t = ValveTiming()
    eff = pulse_open_integral(5e-3, t.delay_open_s, t.move_open_s, t.delay_close_s, t.move_close_s)
    assert eff == pytest.approx(4.25e-3)
    assert dyn < ideal
    # the armature passes the volume of an ideal 4.25 ms pulse: 10.47 kPa
    assert dyn == pytest.approx(_rise(eff), abs=3.0)
    assert _rise(eff) == pytest.approx(10.474e3, rel=1e-3)
    assert ideal - dyn == pytest.approx(_rise(5e-3) - _rise(eff), abs=5.0)  # about 1.84 kPa


def test_volume_is_conserved():
    d = Drive(DriveParams(), p_A0=100e3)
    rng = np.random.default_rng(3)
    cmd = np.zeros((3000, 2))
    u = rng.integers(-1, 2, 600).repeat(5)
    cmd[u > 0, 0] = 1
    cmd[u < 0, 1] = 1
    x0 = d.x.copy()
    total0 = x0[loop.X.actuator_volume] + x0[loop.X.supply_volume] + x0[loop.X.tank_volume]
    d.run_commands(cmd, 1e-3)
    x = d.x
    dva = x[loop.X.actuator_volume] - x0[loop.X.actuator_volume]
    assert dva == pytest.approx(x[loop.X.passed_hp] - x[loop.X.passed_lp], rel=1e-9, abs=1e-18)
    assert x[loop.X.supply_volume] - x0[loop.X.supply_volume] == pytest.approx(
        x[loop.X.passed_pump] - x[loop.X.passed_hp], rel=1e-9, abs=1e-18
    )
    assert (x[loop.X.actuator_volume] + x[loop.X.supply_volume] + x[loop.X.tank_volume]) == pytest.approx(
        total0, rel=1e-12
    )
    assert x[loop.X.passed_pump] > 0  # the pump ran


def _random_params(r):
    # flow factors up to Cd 0.8 (1.23 x the Cd 0.65 default): the largest a real seat has
    return DriveParams(
        kv_hp=KV_PAPER * (0.3 + 0.93 * r[0]),
        kv_lp=KV_PAPER * (0.3 + 0.93 * r[1]),
        p_tr_Pa=200 + 5e3 * r[2],
        valve_hp=ValveTiming(*(3e-3 * r[3:8])),
        valve_lp=ValveTiming(*(3e-3 * r[8:13])),
        motor_tau_s=0.01 + 0.1 * r[13],
        acc_gas_volume_m3=0.05e-3 + 0.3e-3 * r[14],
        switch_band_Pa=20e3 + 80e3 * r[15],
    )


def _acc(params):
    return (
        params.line_volume_m3 / params.line_bulk_modulus_Pa,
        params.acc_gas_volume_m3,
        params.acc_precharge_Pa + 101325.0,
        params.acc_polytropic_n,
        101325.0,
    )


def _check_invariants(params, cmd, p0):
    d = Drive(params, p_A0=p0)
    x0 = d.x.copy()
    log = d.run_commands(cmd, 1e-3)
    finite_cols = [c for c in range(loop.L_SIZE) if c not in (loop.L.p_ref_Pa, loop.L.p_hat_Pa)]  # NaN by design here
    assert np.all(np.isfinite(log[:, finite_cols]))
    assert np.all((log[:, loop.L.op_hp] >= 0) & (log[:, loop.L.op_hp] <= 1))
    assert np.all((log[:, loop.L.op_lp] >= 0) & (log[:, loop.L.op_lp] <= 1))
    # The switch stops the motor at p_off but the motor coasts (time constant tau), pushing about
    # Q_max tau more into the accumulator: overshoot <= Q_max tau / C_acc(p_off). When that fits inside
    # the band (the default drive: 3.6e-3 m^3 / 0.05 s -> 20 kPa < 50 kPa) the supply stays below p_off + band.
    _, c_acc = supply_volume(params.switch_off_Pa, *_acc(params))
    coast = params.pump_q_max_m3_per_s * params.motor_tau_s / c_acc
    p_max = log[:, loop.L.supply_Pa].max()
    assert p_max <= params.switch_off_Pa + coast + 100.0
    if coast < params.switch_band_Pa:
        assert p_max <= params.switch_off_Pa + params.switch_band_Pa
    x = d.x
    assert x[loop.X.actuator_volume] - x0[loop.X.actuator_volume] == pytest.approx(
        x[loop.X.passed_hp] - x[loop.X.passed_lp], rel=1e-9, abs=1e-18
    )
    # every node's volume from the flows through its ports, and the fluid in the circuit conserved
    # (the line above alone only checks V_A against the same flows it was integrated from)
    assert x[loop.X.supply_volume] - x0[loop.X.supply_volume] == pytest.approx(
        x[loop.X.passed_pump] - x[loop.X.passed_hp], rel=1e-9, abs=1e-15
    )
    assert x[loop.X.tank_volume] - x0[loop.X.tank_volume] == pytest.approx(
        x[loop.X.passed_lp] - x[loop.X.passed_pump], rel=1e-9, abs=1e-15
    )
    total0 = x0[loop.X.actuator_volume] + x0[loop.X.supply_volume] + x0[loop.X.tank_volume]
    assert x[loop.X.actuator_volume] + x[loop.X.supply_volume] + x[loop.X.tank_volume] == pytest.approx(
        total0, rel=1e-12
    )


def test_invariants_over_a_thousand_random_parameter_sets():
    rng = np.random.default_rng(2024)
    cmd = np.zeros((200, 2))
    cmd[20:80, 0] = 1  # a long HP opening drains the supply and starts the pump
    cmd[120:130, 1] = 1
    for _ in range(1000):
        _check_invariants(_random_params(rng.random(16)), cmd, float(rng.uniform(0, 400e3)))


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(0.0, 1.0), min_size=16, max_size=16),
    st.lists(st.integers(-1, 1), min_size=10, max_size=60),
    st.floats(0.0, 500e3),
)
def test_invariants_hypothesis(r, decisions, p0):
    u = np.repeat(np.array(decisions), 5)
    cmd = np.zeros((u.size, 2))
    cmd[u > 0, 0] = 1
    cmd[u < 0, 1] = 1
    _check_invariants(_random_params(np.array(r)), cmd, p0)


def test_supply_recharges_inside_the_switch_band():
    p = DriveParams()
    d = Drive(p, p_A0=0.0, p_S0=560e3)
    cmd = np.zeros((3000, 2))
    cmd[:1500, 0] = 1
    cmd[1500:, 1] = 1
    log = d.run_commands(cmd, 1e-3)
    assert log[:, loop.L.motor_on].min() == 0 and log[:, loop.L.motor_on].max() == 1
    assert log[:, loop.L.supply_Pa].max() < p.switch_off_Pa + p.switch_band_Pa
    assert log[:, loop.L.supply_Pa].min() > p.acc_precharge_Pa


def test_fixed_step_agrees_with_solve_ivp():
    from control.controllers.mbc import MBCParams, chirp_reference

    m = MBCParams()
    t = (np.arange(1500) + 1) * 1e-3
    ref = chirp_reference(t, duration_s=1.5, f1_Hz=2.0)
    d = Drive(DriveParams(), p_A0=200e3)
    log = d.run_mbc(m.arrays(1e-3), m.initial_state(200e3), ref, 1e-3)
    assert log[:, loop.L.u_hp].sum() > 10 and log[:, loop.L.u_lp].sum() > 10
    r = simulate_reference(log[:, [loop.L.u_hp, loop.L.u_lp]], 1e-3, DriveParams(), p_A0=200e3)
    # the reference shares no code with the plant (its own orifice, armature, pump, switch, accumulator)
    assert np.max(np.abs(r["pressure_Pa"] - log[:, loop.L.pressure_Pa])) < 500.0
    assert np.max(np.abs(r["supply_Pa"] - log[:, loop.L.supply_Pa])) < 500.0
    assert log[:, loop.L.motor_on].min() == 0 or log[:, loop.L.supply_Pa].min() < DriveParams().switch_off_Pa


def test_nonlinear_design_table_drives_the_plant(design_json):
    from control.formats.designfile import load_actuator

    act = load_actuator(design_json)
    d = Drive(DriveParams(**STIFF), act, p_A0=200e3, p_S0=600e3)
    v0 = d.x[loop.X.actuator_volume]
    assert v0 == pytest.approx(200e3 / 3.3e11 * 1.5, rel=1e-9)  # the table at 200 kPa
    cmd = np.zeros((10, 2))
    cmd[:5, 0] = 1
    log = d.run_commands(cmd, 1e-3)
    assert log[-1, loop.L.pressure_Pa] == pytest.approx(float(act.pressure(d.x[loop.X.actuator_volume])), rel=1e-12)
    # softer than the paper's linear C_A at 200 kPa: the same pulse raises the pressure less
    lin, _ = _pulse(DriveParams(**STIFF))
    assert 0 < log[-1, loop.L.pressure_Pa] - 200e3 < lin


def test_batch_equals_single_runs():
    from control.controllers.mbc import MBCParams, chirp_reference
    from control.models.actuator import paper_actuator
    from control.plant.batch import draw_variants

    variants, c_a = draw_variants(3, seed=5)
    m = MBCParams()
    ref = chirp_reference((np.arange(1000) + 1) * 1e-3, duration_s=1.0)
    settings, model_volume, model_pressure, decim = m.arrays(1e-3)
    drives = [Drive(v, paper_actuator(C_A_Pa_per_m3=float(c)), p_A0=200e3) for v, c in zip(variants, c_a)]
    out = loop.batch_mbc(
        np.array([d.packed_params for d in drives]),
        np.array([d.x for d in drives]),
        np.array([d.table_volume for d in drives]),
        np.array([d.table_pressure for d in drives]),
        settings,
        model_volume,
        model_pressure,
        m.initial_state(200e3),
        ref,
        10,
        decim,
        0,
    )
    for j, d in enumerate(drives):
        log = d.run_mbc((settings, model_volume, model_pressure, decim), m.initial_state(200e3), ref, 1e-3)
        e = ref - log[:, loop.L.pressure_Pa]
        assert out[j, 0] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-12)
        assert out[j, 1] == pytest.approx(np.max(np.abs(e)), rel=1e-12)
