"""The paper actuator's payload fallback: tip rotation of an arc under a vertical tip load."""

import numpy as np
import pytest

from control.actuator import G, paper_actuator


@pytest.mark.parametrize("p_Pa", [1.0, 100e3, 300e3])
def test_rotation_matches_integrated_moment(p_Pa):
    act = paper_actuator()
    m = 0.01
    theta0 = float(act.tip(p_Pa, 0.0)[0])
    theta1 = float(act.tip(p_Pa, m)[0])
    # integrate M/EI numerically: M(s) = m g (x_tip - x(s)) on the unloaded arc
    L, EI = act.length_m, act.bending_stiffness_Nm2
    s = np.linspace(0.0, L, 20001)
    k = theta0 / L
    x = s if k == 0 else np.sin(k * s) / k
    dtheta = m * G * np.trapezoid(x[-1] - x, s) / EI
    assert theta0 - theta1 == pytest.approx(dtheta, rel=1e-6)


def test_straight_limit_is_the_cantilever():
    act = paper_actuator()
    m = 0.005
    d = float(act.tip(0.0, 0.0)[0] - act.tip(0.0, m)[0])
    assert d == pytest.approx(m * G * act.length_m**2 / (2 * act.bending_stiffness_Nm2), rel=1e-9)


def test_tip_step_matches_a_direct_simulation():
    # paper actuator: p = C_A V, theta = (pi/2) p / 300 kPa; a 5 ms HP pulse from 100 kPa adds about
    # Kv sqrt(dp) * (open time) of volume; the tip step is the arc map's change over that pressure rise
    from control.experiments import tip_step_mm
    from control.params import DriveParams
    from control.simulator import Drive

    act = paper_actuator()
    y0 = float(act.tip(100e3)[2])
    d = Drive(DriveParams(), act, p_A0=100e3)
    d.run_commands(np.array([[1, 0]] * 5), 1e-3)
    d.run_commands(np.zeros((20, 2)), 1e-3)
    expected = (float(act.tip(d.pressure_Pa)[2]) - y0) * 1e3
    assert tip_step_mm(act, y0) == pytest.approx(expected, abs=1e-4)  # pressure_for_tip_y inverts a grid
    assert 1.0 < expected < 20.0  # several mm per pulse: why a 5 ms valve cannot settle to 0.3 mm alone
