"""Geometry, kinematics, free bending and blocked force: worked cases, invariants, property tests."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from actuator_design.bending import OK, OVERSTRETCH, bending_angle, reference_angle, solve, wall_moment
from actuator_design.force import blocked_force
from actuator_design.geometry import Design
from actuator_design.kinematics import UnreachableTip, angle_from_tip, angle_from_tip_y, tip_from_angle
from actuator_design.turns import balloon_factors, skin_stiffening
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError, ModelError, ParameterError

MU = 0.5e6
NH = NeoHookean(MU)


def paper(**kw):
    kw.setdefault("material_model", NH)
    return Design(**kw)


# --- geometry -------------------------------------------------------------------------------------
def test_paper_tube_section_numbers():
    d = paper()
    assert d.Q_m3 == pytest.approx(math.pi * 0.005**2 * 0.008)  # 6.283e-7
    assert d.Q_m3 == pytest.approx(6.2832e-7, rel=1e-4)
    assert d.I_layer_m4 == pytest.approx(1.05675e-8, rel=1e-4)
    assert d.bore_volume_m3 == pytest.approx(1.33518e-5, rel=1e-4)
    # atan(2 pi 0.008 240 / 0.17) = 89.193 deg
    assert math.degrees(d.winding_angle_rad) == pytest.approx(89.193, abs=1e-3)
    assert d.pitch_m == pytest.approx(0.17 / 240)
    assert d.winding_fits and not paper(fiber_turns=400).winding_fits


@pytest.mark.parametrize(
    "kw,name",
    [
        ({"r_in_m": 0.008}, "r_in_m"),
        ({"fiber_turns": -1}, "fiber_turns"),
        ({"length_m": 0.0}, "length_m"),
        ({"fiber_turns": 2.5}, "fiber_turns"),
        ({"cap_material": "glue"}, "cap_material"),
    ],
)
def test_invalid_geometry_names_parameter(kw, name):
    with pytest.raises(ParameterError) as ei:
        Design(**kw)
    assert ei.value.name == name


def test_default_model_is_shore_a_neo_hookean():
    d = Design(material="PDMS")
    m = d.model()
    # Gent 1958 at Shore A 37: E = 1.507 MPa, mu = E/3
    assert m.mu0 == pytest.approx(1.507e6 / 3, rel=2e-3)
    assert "Gent" in d.model_source() or "gent" in d.model_source()


# --- kinematics -----------------------------------------------------------------------------------
def test_tip_worked_values():
    assert tip_from_angle(0.0, 0.17) == (pytest.approx(0.17), pytest.approx(0.0))
    x, y = tip_from_angle(math.pi / 2, 0.17)  # quarter circle of radius 2L/pi
    assert x == pytest.approx(2 * 0.17 / math.pi)
    assert y == pytest.approx(2 * 0.17 / math.pi)
    x, y = tip_from_angle(math.pi, 0.17)  # half circle: back above the base
    assert x == pytest.approx(0.0, abs=1e-15)
    assert y == pytest.approx(2 * 0.17 / math.pi)


@settings(max_examples=200, deadline=None)
@given(st.floats(-6.0, 6.0), st.floats(0.01, 1.0))
def test_tip_round_trip(theta, L):
    x, y = tip_from_angle(theta, L)
    assert angle_from_tip(x, y, L) == pytest.approx(theta, abs=1e-9)


def test_unreachable_tip_indices():
    x = np.array([0.17, 0.30, 0.10, 0.0])
    y = np.array([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(UnreachableTip) as ei:
        angle_from_tip(x, y, 0.17)
    assert ei.value.indices == [1, 2, 3]
    assert isinstance(ei.value, InputError)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 2.33))
def test_angle_from_tip_y_inverts(theta):
    _, y = tip_from_angle(theta, 0.17)
    assert angle_from_tip_y(y, 0.17) == pytest.approx(theta, abs=1e-9)


def test_angle_from_tip_y_beyond_max():
    with pytest.raises(UnreachableTip) as ei:
        angle_from_tip_y([0.01, 0.2], 0.17)
    assert ei.value.indices == [1]


# --- bending --------------------------------------------------------------------------------------
def test_small_angle_matches_hand_worked_linear_stiffness():
    # perfect turns, closed form: theta = p pi r_o^3 L / (mu (3 + rho^2) I_layer) (pressure on the cap plus
    # the wall compression, p (Q + A_w r_o) = p pi r_o^3; held-tube modulus mu (3 + rho^2));
    # at 5 kPa: 5e3*pi*5.12e-7*0.17/(0.5e6*5.56*1.056753e-8) = 1.36719e-3/2.93777e-2 = 0.046539 rad
    from actuator_design.bending import layer_compliance

    d = paper(fiber_turns=400)  # no clear span: lambda_2 = 1 exactly
    # the yarn's stretch takes delta = (1 - A_w r_o^2/I)(mu 5.56 A_w)/EA = 0.2580 * 2.78e6 * 1.2252e-4 / 8349.6
    # = 0.01052 of it back (PDMS-like mu 0.5 MPa)
    delta = layer_compliance(d)
    assert delta == pytest.approx(0.010525, rel=1e-3)
    hand = 5e3 * math.pi * 0.008**3 * 0.17 / (MU * (3 + 1.6**2) * 1.056753e-8) * (1 - delta)
    assert hand == pytest.approx(0.046539 * (1 - 0.010525), rel=1e-4)
    # at 500 Pa the nonlinearity is < 1e-3 relative
    assert bending_angle(d, 500.0, fem_correction=False) == pytest.approx(hand / 10, rel=2e-3)
    assert bending_angle(d, 5e3, fem_correction=False) == pytest.approx(hand, rel=2e-2)
    # the Polygerinos-type balance (cap pressure only, planar tension) gives 0.54 of it
    assert 5e3 * d.Q_m3 * 0.17 / (4 * MU * d.I_layer_m4) == pytest.approx(0.5427 * hand / (1 - delta), rel=1e-3)


def test_wall_compression_moment_and_thick_wall_factor_by_hand():
    from actuator_design.bending import pressure_moment, wall_pressure_moment
    from actuator_design.wall import axial_stress, thick_wall_factor

    d = paper()
    # M_q: p times the wall's first moment about the layer, p pi (r_o^2 - r_i^2) r_o
    assert float(wall_pressure_moment(d, 1e5)) == pytest.approx(1e5 * math.pi * 39e-6 * 0.008, rel=1e-12)
    # with the cap's p Q: p pi r_o^3
    tot = float(pressure_moment(d, 1e5) + wall_pressure_moment(d, 1e5))
    assert tot == pytest.approx(1e5 * math.pi * 0.008**3, rel=1e-12)
    assert thick_wall_factor(0.008, 0.005) == pytest.approx((3 + 2.56) / 4)  # 1.39
    # small strain: the held tube's axial modulus is mu (3 + rho^2)
    eps = 1e-5
    assert float(axial_stress(NH, 1 + eps, 1.0, 0.008, 0.005)) == pytest.approx(MU * 5.56 * eps, rel=1e-4)


def test_held_tube_law_against_an_independent_energy_integral():
    # r^2 = r_o^2 - (r_o^2 - R^2)/lam; W = mu/2 (lam^2 + lt^2 + lr^2 - 3); F = dE/dlam by a trapezoid rule
    from actuator_design.wall import axial_stress

    ri, ro = 0.005, 0.008
    R = np.linspace(ri, ro, 4001)

    def E(lam):
        lt = np.sqrt(ro**2 - (ro**2 - R**2) / lam) / R
        W = MU / 2 * (lam**2 + lt**2 + (1 / (lam * lt)) ** 2 - 3)
        return np.trapezoid(W * 2 * np.pi * R, R)

    A = math.pi * (ro**2 - ri**2)
    for lam in (1.05, 1.2, 1.5, 2.5):
        F = (E(lam + 1e-6) - E(lam - 1e-6)) / 2e-6
        assert float(axial_stress(NH, lam, 1.0, ro, ri)) == pytest.approx(F / A, rel=3e-6)
    # softer than the thick-wall factor times planar tension at large strain: 0.874 at lam = 1.2
    planar = 1.39 * MU * (1.2 - 1.2**-3)
    assert float(axial_stress(NH, 1.2, 1.0, ro, ri)) / planar == pytest.approx(0.8740, abs=2e-4)


def test_table_solver_matches_direct_root_finding():
    for stiff in (True, False):
        for n in (240, 20):
            d = paper(fiber_turns=n, winding_stiffening=stiff)
            p = np.array([1e3, 5e4, 2e5, 4e5])
            a, ref = bending_angle(d, p, fem_correction=False), reference_angle(d, p)
            assert np.allclose(a[1:], ref[1:], rtol=1e-4) and a[0] == pytest.approx(ref[0], rel=3e-4)


def test_moment_balance_holds_at_solution():
    from actuator_design.bending import pressure_moment, wall_pressure_moment

    d = paper()
    p = np.array([2e4, 2e5])
    sol = solve(d, p)
    assert np.all(sol.status == OK)
    from actuator_design.bending import layer_compliance

    k = sol.kappa_closed_1_per_m / (1 - layer_compliance(d))  # the wall's curvature before the yarn stretch
    Mw = wall_moment(d, k, sol.lam2)
    assert np.allclose(Mw, pressure_moment(d, p, sol.lam2) + wall_pressure_moment(d, p, sol.lam2), rtol=2e-4)


def test_fem_correction_applies_to_the_calibrated_geometry_only():
    from actuator_design import calibration

    d = paper()
    sol = solve(d, [1e5, 2e5])
    assert sol.calibrated == calibration.applies(d)
    ck, cv = calibration.factors(240, np.array([1e5, 2e5]) / MU)
    assert np.allclose(sol.kappa_1_per_m, sol.kappa_closed_1_per_m * ck, rtol=1e-12)
    other = paper(r_out_m=0.009)
    assert not calibration.applies(other) and not solve(other, 1e5).calibrated


def test_angle_zero_at_zero_pressure_and_monotone():
    d = paper()
    p = np.linspace(0, 5e5, 101)
    th = bending_angle(d, p)
    assert th[0] == 0.0
    assert np.all(np.diff(th) > 0)


@settings(max_examples=40, deadline=None)
@given(st.floats(2e5, 5e6), st.integers(30, 400), st.floats(0.0, 3e5))
def test_angle_monotone_in_pressure_and_softer_bends_more(mu, turns, p):
    d = Design(fiber_turns=turns, material_model=NeoHookean(mu))
    d_soft = Design(fiber_turns=turns, material_model=NeoHookean(mu * 0.8))
    s1 = solve(d, [p, p + 1e4])
    s2 = solve(d_soft, [p, p + 1e4])
    ok = (s1.status == OK) & (s2.status == OK)
    a1, a2 = s1.angle_rad, s2.angle_rad
    if ok.all():
        assert a1[1] > a1[0]
        assert a2[0] >= a1[0]


def test_overstretch_raises_model_error():
    d = paper(material_model=NeoHookean(2e4))
    assert solve(d, 6e5).status == OVERSTRETCH
    with pytest.raises(ModelError, match="600000 Pa"):
        bending_angle(d, [1e3, 6e5])


def test_negative_pressure_is_input_error():
    with pytest.raises(InputError):
        bending_angle(paper(), -1.0)


# --- turns ----------------------------------------------------------------------------------------
def test_ballooning_limits_and_stiffening_worked_value():
    fm, fmid = balloon_factors(0.17, 0.008, 0.005, np.array([0, 400]), 4.5e-4)
    assert fm[0] == 1.0 and fmid[0] == 1.0  # free shell
    assert fm[1] == 0.0  # pitch below the yarn diameter: no clear span
    # Halpin-Tsai, xi=2, phi = pi/4 (close packed), eta ~ 1: (1 + 2 phi)/(1 - phi) = 11.97
    s = skin_stiffening(0.17, 400, 4.5e-4, MU)
    phi = math.pi / 4
    ratio = 70e9 / (3 * MU)
    eta = (ratio - 1) / (ratio + 2)
    assert s == pytest.approx((1 + 2 * eta * phi) / (1 - eta * phi), rel=1e-12)
    assert s == pytest.approx(11.97, rel=1e-3)


def test_balloon_mean_matches_numerical_shell_solution():
    # solve_bvp of D w'''' + (E t/a^2) w = 1 on one span with clamped ends, mean deflection over w0
    from scipy.integrate import solve_bvp

    a, t, nu, E = 6.5e-3, 3e-3, 0.5, 1.5e6
    D = E * t**3 / (12 * (1 - nu**2))
    k = E * t / a**2
    span = 0.17 / 10 - 4.5e-4
    x = np.linspace(0, span, 200)
    sol = solve_bvp(
        lambda x, y: np.vstack([y[1], y[2], y[3], (1 - k * y[0]) / D]),
        lambda ya, yb: np.array([ya[0], ya[1], yb[0], yb[1]]),
        x,
        np.zeros((4, 200)),
        tol=1e-10,
        max_nodes=100000,
    )
    w = sol.sol(np.linspace(0, span, 20001))[0] * k
    fm, fmid = balloon_factors(0.17, 0.008, 0.005, 10, 4.5e-4)
    assert float(fm) == pytest.approx(w.mean(), rel=1e-3)
    assert float(fmid) == pytest.approx(w[10000], rel=1e-4)


def test_few_turns_balloon_and_are_flagged():
    d = paper(fiber_turns=5)
    sol = solve(d, 3e5)
    assert sol.hoop_strain_mid > 0.25
    with pytest.raises(ModelError, match="balloons"):
        bending_angle(d, 3e5)


# --- force ----------------------------------------------------------------------------------------
def test_blocked_force_straight_is_p_pi_ro3_over_L():
    d = paper(fiber_turns=400)  # lambda_2 = 1
    assert blocked_force(d, 5e5) == pytest.approx(5e5 * math.pi * 0.008**3 / d.length_m, rel=1e-6)  # 4.73 N
    assert blocked_force(d, 5e5) == pytest.approx(4.731, rel=1e-3)
    # material independent when held straight (perfect turns)
    assert blocked_force(paper(fiber_turns=400, material_model=NeoHookean(4e6)), 5e5) == pytest.approx(4.731, rel=1e-3)


def test_blocked_force_falls_with_angle_to_zero_at_free_angle():
    d = paper()
    th_free = bending_angle(d, 2e5)
    ang = np.linspace(0, th_free * 0.999, 20)
    F = blocked_force(d, 2e5, ang)
    assert np.all(np.diff(F) < 0)
    assert F[-1] < 0.01 * F[0]
    assert blocked_force(d, 2e5, th_free * 1.01) == 0.0
    # hand check at an angle, closed form: (p pi r_o^3 - M_w)/x_tip at lambda_2 = 1
    from actuator_design.bending import layer_compliance

    d = paper(fiber_turns=400)
    th = 0.3
    Mw = float(wall_moment(d, th / d.length_m / (1 - layer_compliance(d)), 1.0))
    x, _ = tip_from_angle(th, d.length_m)
    Mp = 2e5 * math.pi * 0.008**3
    assert blocked_force(d, 2e5, th, fem_correction=False) == pytest.approx((Mp - Mw) / x, rel=1e-6)


def test_axis_tip_is_on_the_offset_arc():
    from actuator_design.kinematics import axis_tip_from_angle

    L, ro, th = 0.17, 0.008, 1.1
    x, y = axis_tip_from_angle(th, L, ro)
    # the axis is an arc of radius R + r_o about the centre of curvature (0, R + r_o) of the axis frame
    R = L / th
    assert math.hypot(x, y - (R + ro)) == pytest.approx(R + ro, rel=1e-12)
    assert math.atan2(x, (R + ro) - y) == pytest.approx(th, rel=1e-12)
    assert axis_tip_from_angle(0.0, L, ro) == (pytest.approx(L), pytest.approx(0.0))


def test_units_question_numbers():
    from actuator_design.report import units_question

    uq = units_question(materials=("PDMS",))
    at5 = uq[uq.pressure_kPa == 5].iloc[0]
    d = Design(material="PDMS")
    hand = math.degrees(5e3 * math.pi * 0.008**3 * d.length_m / (d.model().mu0 * 5.56 * d.I_layer_m4))
    assert at5["angle_deg"] == pytest.approx(hand, rel=5e-2)  # 2.7 deg: nothing near 90 deg at 5 kPa
    assert at5["force_straight_N"] == pytest.approx(5e3 * math.pi * 0.008**3 / d.length_m, rel=1e-3)
    at500 = uq[uq.pressure_kPa == 500]
    assert (at500["angle_deg"] > 90).any()


def test_other_hyperelastic_models_and_planar_identities():
    from elastomers.hyperelastic import MooneyRivlin, Ogden, Yeoh

    p = np.array([5e4, 2e5, 5e5])
    flat = dict(fiber_turns=400)  # no clear span between turns: lambda_2 = 1 exactly
    nh = bending_angle(Design(material_model=NeoHookean(5e5), **flat), p)
    # Mooney-Rivlin with C01 = 0 is neo-Hookean with mu = 2 C10
    # (neo-Hookean's wall law is in closed form, the others' a quadrature tabulated to 2e-6: actuator_design.wall)
    mr = bending_angle(Design(material_model=MooneyRivlin(2.5e5, 0.0), **flat), p)
    assert np.allclose(mr, nh, rtol=3e-6)
    # Ogden (1972 convention) with one term, alpha = 2, is neo-Hookean with mu = mu1
    og = bending_angle(Design(material_model=Ogden([5e5], [2.0]), **flat), p)
    assert np.allclose(og, mr, rtol=1e-10) and np.allclose(og, nh, rtol=3e-6)
    # a Yeoh fit checked against direct root finding
    d = Design(material_model=Yeoh([1.7e5, -1e4, 2e3]))
    assert np.allclose(bending_angle(d, p, fem_correction=False), reference_angle(d, p), rtol=1e-4)


def test_softening_fit_ends_the_range_instead_of_giving_a_number():
    from elastomers.hyperelastic import Yeoh

    d = Design(material_model=Yeoh([2e5, -5e4, 0.0]))  # the held tube's stress peaks near stretch 1.4
    sol = solve(d, [5e4, 2e6])
    assert sol.status[0] == OK and sol.status[1] == OVERSTRETCH
    with pytest.raises(ModelError):
        bending_angle(d, 2e6)


def test_numpy_scalars_are_lengths_and_strings_are_parameter_errors():
    # numpy scalars (float32, int64) are real numbers: accepted and stored as float
    d = Design(length_m=np.float32(0.17), r_out_m=np.int64(1), r_in_m=0.5, material_model=NH)
    assert type(d.length_m) is float and d.length_m == pytest.approx(0.17) and d.r_out_m == 1.0
    for kw, name in (
        ({"fiber_turns": "240"}, "fiber_turns"),
        ({"cap_length_m": "1"}, "cap_length_m"),
        ({"length_m": "0.17"}, "length_m"),
        ({"r_in_m": True}, "r_in_m"),
    ):
        with pytest.raises(ParameterError) as ei:
            Design(**kw)
        assert ei.value.name == name


def test_theta_y_max_is_the_stationary_point_of_the_tip_height():
    from actuator_design.kinematics import THETA_Y_MAX

    t = THETA_Y_MAX
    assert math.tan(t / 2) == pytest.approx(t, rel=1e-12)  # t sin t = 1 - cos t
    assert t * math.sin(t) == pytest.approx(1 - math.cos(t), rel=1e-12)
    assert math.degrees(t) == pytest.approx(133.56, abs=0.01)


def test_docstring_small_angle_number():
    # bending's module docstring: PDMS (Shore A 37, Gent: mu = 0.5024 MPa), 5 kPa -> 2.65 deg by hand,
    # 1.84 times the Polygerinos-type 1.44 deg
    d = Design(material="PDMS")
    hand = math.degrees(5e3 * math.pi * d.r_out_m**3 * d.length_m / (d.model().mu0 * 5.56 * d.I_layer_m4))
    old = math.degrees(5e3 * d.Q_m3 * d.length_m / (4 * d.model().mu0 * d.I_layer_m4))
    assert round(hand, 2) == 2.65 and round(old, 2) == 1.44 and round(hand / old, 2) == 1.84
    assert bending_angle(d, 5e3, fem_correction=False) == pytest.approx(math.radians(hand), rel=1e-2)


def test_self_contact_begins_where_the_arc_closes():
    from actuator_design.kinematics import self_contact_pressure, tip_from_angle

    # theta = k p with k = 1 deg/kPa: the arc closes (360 deg) at 360 kPa, between samples 350 and 400
    p = np.arange(0.0, 601e3, 50e3)
    theta = np.radians(p / 1e3)
    assert self_contact_pressure(p, theta) == pytest.approx(360e3, rel=1e-12)
    assert self_contact_pressure(p[:7], theta[:7]) is None  # up to 300 kPa: never closes
    # at 2 pi the layer's tip is back at its base (the end faces meet)
    x, y = tip_from_angle(2 * np.pi, 0.17)
    assert abs(x) < 1e-12 and abs(y) < 1e-12
