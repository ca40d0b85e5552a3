"""The FEM's load-cell test: the tube bends freely to a contact angle, then a point stop holds its tip's
height and takes the force. Checked on tiny meshes against limits worked by hand: superposition in the
linear range (the stop at the free tip's height at p_c takes F_straight(p) - F_straight(p_c)), contact
angle 0 is the straight stop, the force is 0 up to contact, continuous there and rises with pressure, and
the stop holds its height through every increment."""

import math

import numpy as np
import pytest

fem = pytest.importorskip("felupe")

from actuator_design.fem import measures  # noqa: E402
from actuator_design.fem.model import build  # noqa: E402
from actuator_design.fem.simulate import simulate  # noqa: E402
from actuator_design.fem.stepping import ramp  # noqa: E402
from actuator_design.geometry import Design  # noqa: E402
from elastomers.hyperelastic import NeoHookean  # noqa: E402
from hea_core.errors import ParameterError  # noqa: E402

MU = 0.5e6
LINEAR_P = [0.0, 2e3, 4e3, 6e3, 8e3]  # 0-4 deg: the linear range of this tube


def tube(mu=MU):
    return Design(fiber_turns=240, material_model=NeoHookean(mu))


@pytest.fixture(scope="module")
def straight():
    return simulate(tube(), LINEAR_P, mesh="tiny", blocked_force=True)


def test_contact_angle_zero_is_the_straight_stop(straight):
    zero = simulate(tube(), LINEAR_P, mesh="tiny", blocked_force=0.0)
    assert np.array_equal(zero.blocked_force_N, straight.blocked_force_N)
    assert zero.contact["pressure_Pa"] == 0.0 and zero.contact["stop_drift_m"] == 0.0
    # the straight point stop is linear in p here (within 0.3 % at 8 kPa) and pushes (> 0)
    f = straight.blocked_force_N
    assert f[0] == 0.0 and np.all(np.diff(f) > 0)
    assert f[-1] / f[1] == pytest.approx(4.0, rel=5e-3)


def test_contact_stop_superposes_in_the_linear_range(straight):
    # linear elasticity: the tube stopped at its free tip's height y(p_c) carries the straight stop's
    # force of the pressure above contact, F(p) = k (p - p_c) with k = F_straight / p
    res = simulate(tube(), LINEAR_P, mesh="tiny", blocked_force=math.radians(1.5))
    c = res.contact
    assert c["angle_rad"] == pytest.approx(math.radians(1.5), rel=1e-3)
    assert 2e3 < c["pressure_Pa"] < 4e3 and c["stop_drift_m"] < 1e-12 and c["stop_reason"] is None
    k = straight.blocked_force_N[1] / LINEAR_P[1]
    p = np.array(LINEAR_P)
    f = res.blocked_force_N
    assert np.all(f[p <= c["pressure_Pa"]] == 0.0)  # the load cell is not touched yet
    after = p > c["pressure_Pa"]
    assert f[after] == pytest.approx(k * (p[after] - c["pressure_Pa"]), rel=5e-3)
    # the stop sits at the free tip's height at contact: the straight run's free tip point there
    assert c["stop_y_m"] == pytest.approx(0.0023, rel=0.02)


def test_contact_force_is_continuous_and_rises_in_the_large_strain_range():
    p = np.arange(0.0, 62.5e3 + 1, 12.5e3)
    d = tube(0.42e6)
    res = simulate(d, p, mesh="tiny", blocked_force=math.radians(10))
    s = simulate(d, p, mesh="tiny", blocked_force=True)
    c = res.contact
    f, fs = res.blocked_force_N, s.blocked_force_N
    assert c["angle_rad"] == pytest.approx(math.radians(10), rel=1e-3) and c["stop_drift_m"] < 1e-12
    # free angle at p_c is the contact angle: interpolated on the free ramp's own angles (12.5 kPa grid)
    assert np.interp(c["pressure_Pa"], p, res.angle_rad) == pytest.approx(math.radians(10), rel=0.03)
    after = p > c["pressure_Pa"]
    assert np.all(f[~after] == 0.0) and np.all(np.diff(f[after]) > 0) and f[after][0] > 0
    # continuous at contact: the first point after it carries about the straight stop's force of the
    # pressure step above contact (linear estimate, within 30 %), far less than the straight force
    k = fs[1] / p[1]
    first = int(np.flatnonzero(after)[0])
    assert f[first] == pytest.approx(k * (p[first] - c["pressure_Pa"]), rel=0.3)
    # a tube bent toward the cell pushes less than one held straight, by less than the contact offset
    assert np.all(f[after] < fs[after]) and np.all(fs[after] - f[after] < 1.5 * k * c["pressure_Pa"])


def test_a_tube_that_never_reaches_the_cell_pushes_nothing():
    res = simulate(tube(), [0.0, 4e3], mesh="tiny", blocked_force=math.radians(30))
    assert res.blocked_force_N.tolist() == [0.0, 0.0] and res.contact["pressure_Pa"] is None
    doc = res.to_dict()
    assert doc["contact"]["pressure_kPa"] is None and doc["points"][1]["blocked_force_N"] == 0.0


def test_ramp_continues_from_a_converged_state_and_keeps_its_prescribed_values():
    fm = build(tube(), "tiny", blocked=True)
    tip = fm.tmesh.tip_point
    ramp(fm.items, fm.field, fm.pressure, [2e3], fm.free_bounds, lambda *a: None)
    y = float(fm.field[0].values[tip, 1])
    assert y > 1e-3  # bent freely toward +y
    fm.hold_stop()
    ramp(fm.items, fm.field, fm.pressure, [4e3], fm.bounds, lambda *a: None, start_Pa=2e3)
    assert fm.field[0].values[tip, 1] == y  # the stop, switched on at 2 kPa, held (its Boundary value)
    # global equilibrium in y: the pressure on the cavity (closed but for the clamped, flat base port) has
    # no net y force, so the clamp takes exactly the stop's force (tests the reaction and its half factor)
    r = measures.residual(fm)
    clamp_y = -2.0 * float(np.sum(r[3 * np.asarray(fm.tmesh.base) + 1]))
    F = measures.stop_reaction_N(fm)
    assert F > 0.0 and clamp_y == pytest.approx(-F, rel=1e-4)
    with pytest.raises(ParameterError, match="start pressure"):
        ramp(fm.items, fm.field, fm.pressure, [3e3], fm.bounds, lambda *a: None, start_Pa=4e3)
