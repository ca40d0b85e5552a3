"""The solve_ivp reference: its own laws against hand values, and that it shares no code with the plant."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from control.components.valve import pulse_open_integral
from control.plant.params import C_A_PAPER, KV_PAPER, DriveParams, ValveTiming
from control.plant.reference import armature_knots, orifice, simulate_reference, supply_pressure, supply_volume


def test_reference_imports_nothing_of_the_compiled_plant():
    import control.plant.reference as ref

    tree = ast.parse(Path(ref.__file__).read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module)
        elif isinstance(node, ast.Import):
            imported.update(a.name for a in node.names)
    banned = {"control.plant.loop", "control.plant.drive", "control.identify.replay", "numba"}
    assert not {m for m in imported if m in banned or m.startswith("control.components")}


def _integral(t, op):
    return float(np.sum(np.diff(t) * 0.5 * (op[1:] + op[:-1])))


@pytest.mark.parametrize("T_ms", [1, 2, 3, 5, 20])
@pytest.mark.parametrize("stick_ms", [0.5, 3.0])
def test_event_traced_armature_matches_the_pulse_formula(T_ms, stick_ms):
    tim = ValveTiming(1.5e-3, 2e-3, 1e-3, 1.5e-3, stick_ms * 1e-3)
    cmd = np.zeros(60)
    cmd[:T_ms] = 1
    t, op = armature_knots(cmd, 1e-3, tim)
    expected = pulse_open_integral(T_ms * 1e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3, stick_ms * 1e-3)
    assert _integral(t, op) == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert op[-1] == 0.0 and np.all((op >= 0) & (op <= 1))


def test_event_traced_armature_knots_by_hand():
    # 5 ms pulse: opening starts 1.5 ms, full at 3.5 ms, closing starts 6.0 ms, closed 7.5 ms
    cmd = np.zeros(10)
    cmd[:5] = 1
    t, op = armature_knots(cmd, 1e-3, ValveTiming())
    assert list(zip(np.round(t * 1e3, 9), op)) == [(0.0, 0.0), (1.5, 0.0), (3.5, 1.0), (6.0, 1.0), (7.5, 0.0)]


def test_reference_orifice_and_accumulator_by_hand():
    assert orifice(1e-8, 500e3, 100e3, 1e3) == pytest.approx(6.324555e-6, rel=1e-9)
    assert orifice(1e-8, 500.0, 0.0, 1e3) == pytest.approx(1.976424e-7, rel=1e-6)
    p = DriveParams()
    v = supply_volume(500e3, p)
    gas = 0.16e-3 * (1 - (351325 / 601325) ** (1 / 1.4))
    assert v == pytest.approx(gas + 20e-6 / 0.3e9 * 500e3, rel=1e-12)
    assert supply_pressure(v, p) == pytest.approx(500e3, abs=1e-3)


def test_reference_pulse_matches_the_hand_calculation():
    # stiff supply at 600 kPa, 5 ms pulse from 150 kPa through the armature: the ideal 4.25 ms pulse,
    # sqrt(ps - p) falls by C_A Kv / 2 * 4.25 ms -> rise 10.474 kPa
    cmd = np.zeros((20, 2))
    cmd[:5, 0] = 1
    r = simulate_reference(cmd, 1e-3, DriveParams(acc_gas_volume_m3=1e-2), p_A0=150e3, p_S0=600e3)
    s = math.sqrt(450e3) - C_A_PAPER * KV_PAPER / 2 * 4.25e-3
    assert r["pressure_Pa"][-1] - 150e3 == pytest.approx(600e3 - s * s - 150e3, abs=2.0)
