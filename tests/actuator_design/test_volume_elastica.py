"""p(V), compliance, the payload elastica and the payload limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.bending import bending_angle
from actuator_design.elastica import buckling_payload_kg, shape
from actuator_design.geometry import Design
from actuator_design.kinematics import tip_from_angle
from actuator_design.volume import compliance, pv_table, volume_added
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError

NH = NeoHookean(0.5e6)


def test_volume_is_pi_ro3_theta_with_perfect_turns():
    # the outer section (radius r_o, centroid r_o from the layer) sweeps the arc, the wall keeps its volume
    d = Design(material_model=NH, fiber_turns=400)  # no clear span: lambda_2 = 1 exactly
    p = np.array([5e4, 2e5])
    th = bending_angle(d, p, fem_correction=False)
    # plus the yarn's stretch eps_L = delta/(1 - delta) kappa I / (A_w r_o) times pi r_o^2 L
    from actuator_design.bending import layer_strain

    eps = layer_strain(d, th / d.length_m)
    assert np.allclose(
        volume_added(d, p, fem_correction=False), math.pi * 0.008**3 * th + math.pi * 0.008**2 * 0.17 * eps, rtol=1e-12
    )


def test_pressure_work_equals_moment_work():
    # int p dV = int (M_p + M_q) dtheta + int p pi r_o^2 L deps_L (virtual work; M_p + M_q = p pi r_o^3, the
    # yarn's stretch eps_L lengthens the outer section), trapezoid on the same pressures
    from actuator_design.bending import layer_strain

    d = Design(material_model=NH, fiber_turns=400)
    p = np.linspace(0, 3e5, 301)
    th = bending_angle(d, p, fem_correction=False)
    W_p = np.trapezoid(p, volume_added(d, p, fem_correction=False))
    W_m = np.trapezoid(p * math.pi * 0.008**3, th)
    W_l = np.trapezoid(p * math.pi * 0.008**2 * 0.17, layer_strain(d, th / 0.17))
    assert W_p == pytest.approx(W_m + W_l, rel=1e-9)
    assert W_l < 0.02 * W_m


def test_fem_correction_scales_the_volume():
    from actuator_design import calibration
    from actuator_design.bending import solve

    d = Design(material_model=NH, fiber_turns=240)
    p = np.array([5e4, 2e5])
    cor, cf = solve(d, p), solve(d, p, fem_correction=False)
    _, cv = calibration.factors(240, p / 0.5e6)
    assert cor.calibrated
    # dV at the corrected curvature, times c_V
    from actuator_design.bending import layer_strain
    from actuator_design.kinematics import added_bore_volume

    eps = layer_strain(d, cor.kappa_1_per_m)
    assert np.allclose(cor.volume_m3, added_bore_volume(0.008, 0.17, cor.kappa_1_per_m, cor.lam2, eps) * cv, rtol=1e-12)
    assert not np.allclose(cor.volume_m3, cf.volume_m3, rtol=1e-3)


def test_pv_table_increasing_from_zero():
    p, v = pv_table(Design(material_model=NH), 3e5, 31)
    assert p[0] == 0 and v[0] == 0
    assert np.all(np.diff(p) > 0) and np.all(np.diff(v) > 0)


def test_ballooning_adds_volume():
    sparse = Design(material_model=NH, fiber_turns=20)
    dense = Design(material_model=NH, fiber_turns=20, winding_stiffening=True)
    th = bending_angle(sparse, 1e5, fem_correction=False)
    assert volume_added(sparse, 1e5, fem_correction=False) > math.pi * 0.008**3 * th
    # the extra volume is the module formula's lambda_2 terms, with lambda_2 = 1 + g p worked by hand from the
    # free-shell growth w0 / p = a^2 (1 - nu/2) / (E t) (a = 6.5 mm, t = 3 mm, E = 3 mu) and the span factor
    from actuator_design.bending import solve
    from actuator_design.turns import balloon_factors

    a, t, E, p = 6.5e-3, 3e-3, 1.5e6, 1e5
    fm, _ = balloon_factors(0.17, 0.008, 0.005, 20, 4.5e-4)
    lam2 = 1.0 + a * a * 0.75 / (E * t) / a * float(fm) * p
    assert float(solve(sparse, p).lam2) == pytest.approx(lam2, rel=1e-12)
    # the skin assumption changes bending, not ballooning
    assert float(solve(dense, p).lam2) == pytest.approx(lam2, rel=1e-12)
    # dV = pi r_o^2 L [lambda_2^2 (1 + eps_L + kappa lambda_2 r_o) - 1] (actuator_design.volume)
    from actuator_design.bending import layer_strain

    eps = float(layer_strain(sparse, th / 0.17))
    extra = math.pi * 0.008**2 * 0.17 * ((lam2**2 - 1) + lam2**2 * eps + th / 0.17 * 0.008 * (lam2**3 - 1))
    assert volume_added(sparse, p, fem_correction=False) - math.pi * 0.008**3 * th == pytest.approx(extra, rel=1e-9)


def test_compliance_hand_estimate():
    # perfect turns, linear closed form: C = p / (pi r_o^3 theta) = mu (3 + rho^2) I / ((pi r_o^3)^2 L)
    # = 0.5e6 * 5.56 * 1.056753e-8 / ((1.6085e-6)^2 * 0.17) = 6.68e10 Pa/m^3 at small p
    from actuator_design.bending import layer_compliance

    d = Design(material_model=NH, fiber_turns=400)
    hand = 0.5e6 * 5.56 * d.I_layer_m4 / ((math.pi * 0.008**3) ** 2 * d.length_m)
    assert hand == pytest.approx(6.679e10, rel=1e-3)
    # the yarn's stretch: theta (1 - delta), plus the layer's lengthening delta I/(A_w r_o^2) of the volume
    delta = layer_compliance(d)
    factor = (1 - delta) + delta * d.I_layer_m4 / (d.wall_area_m2 * 0.008**2)
    assert compliance(d, 1e3, fem_correction=False) == pytest.approx(hand / factor, rel=3e-3)
    # neo-Hookean planar tension softens: the secant compliance falls with pressure, tangent below secant
    assert compliance(d, 2e5) < compliance(d, 1e3)
    assert compliance(d, 2e5, "tangent") < compliance(d, 2e5)
    with pytest.raises(InputError):
        compliance(d, 2e5, "chord")


def test_elastica_without_load_is_constant_curvature():
    d = Design(material_model=NH)
    sh = shape(d, 2e5, 0.0, self_weight=False)
    th = bending_angle(d, 2e5)
    x, y = tip_from_angle(th, d.length_m)
    assert sh.angle_rad == pytest.approx(th, rel=2e-4)
    assert sh.tip_x_m == pytest.approx(x, rel=2e-4)
    assert sh.tip_y_m == pytest.approx(y, rel=2e-4)
    assert np.allclose(sh.kappa, th / d.length_m, rtol=2e-4)


def test_payload_lowers_the_tip_and_gravity_direction_matters():
    d = Design(material_model=NH)
    free = shape(d, 1.5e5, 0.0)
    loaded = shape(d, 1.5e5, 0.01)
    assert loaded.tip_y_m < free.tip_y_m
    helped = shape(d, 1.5e5, 0.01, gravity=(0.0, 1.0))
    assert helped.tip_y_m > free.tip_y_m
    # gravity along the tube (hanging straight down) does not bend the unpressurised tube
    hang = shape(d, 0.0, 0.01, gravity=(1.0, 0.0))
    assert abs(hang.tip_y_m) < 1e-12 and hang.tip_x_m == pytest.approx(d.length_m)


def test_small_droop_matches_linear_cantilever():
    # unpressurised, self weight off, tip load P: y_tip = -P L^3 / (3 B_x), B_x = mu (3 + rho^2) I_layer
    # (the held tube's modulus; the FEM factor at p = 0 scales the curvature, so it is applied too)
    from actuator_design.bending import curvature_factor

    d = Design(material_model=NH)
    m = 1e-4
    sh = shape(d, 0.0, m, self_weight=False)
    ck, _ = curvature_factor(d, 240, 0.0)
    Bx = 0.5e6 * 5.56 * d.I_layer_m4 / float(ck)
    assert sh.tip_y_m == pytest.approx(-m * 9.80665 * d.length_m**3 / (3 * Bx), rel=2e-3)


def test_buckling_payload_worked_value():
    # Timoshenko & Gere tip-load value with the pre-buckling correction, minus self weight and cap
    d = Design(material_model=NH)
    ro, ri, L = 0.008, 0.005, 0.17
    Ic = math.pi / 4 * (ro**4 - ri**4)
    B, C, Bx = 4 * 0.5e6 * Ic, 0.5e6 * 2 * Ic, 4 * 0.5e6 * d.I_layer_m4
    corr = 1 / math.sqrt((1 - B / Bx) * (1 - C / Bx))
    Pcr = 4.013 * math.sqrt(B * C) / L**2 * corr
    qLcr = 12.85 * math.sqrt(B * C) / L**2 * corr
    qL = d.linear_weight_density_kg_per_m * L * 9.80665
    expect = (Pcr * (1 - qL / qLcr) - d.cap_mass_kg * 9.80665) / 9.80665
    assert buckling_payload_kg(d) == pytest.approx(expect, rel=1e-12)
    assert 0.03 < expect < 0.08  # tens of grams, the paper's order (30 g)


def test_vectorised_shapes_equal_single_shapes_and_lift_limit():
    from actuator_design.elastica import lift_payload_kg, shapes

    d = Design(material_model=NH)
    p = np.array([0.0, 1e5, 3e5])
    many, ok = shapes(d, p, 0.02)
    assert ok.all()
    for sh, pi in zip(many, p):
        one = shape(d, pi, 0.02)
        assert sh.tip_y_m == pytest.approx(one.tip_y_m, rel=1e-9, abs=1e-12)
    # the lift limit is where the loaded tip comes back to the base height
    m = lift_payload_kg(d, 1e5)
    assert 0 < m < 0.5
    assert shape(d, 1e5, m).tip_y_m >= 0 > shape(d, 1e5, m + 0.5 / 16**3 + 1e-6).tip_y_m


def test_payloads_solved_together_equal_each_alone():
    """payload_shapes shares one wall table per pressure between payloads (and rows at one pressure share
    it too): the shapes equal those of separate solves."""
    from actuator_design.elastica import payload_shapes, shapes

    d = Design(material_model=NH)
    p = np.array([0.0, 0.5e5, 1e5, 2e5, 2e5])  # a repeated pressure: its rows share a table
    together = payload_shapes(d, p, [0.0, 0.01, 0.05])
    assert len(together) == 3
    for (got, ok), m in zip(together, (0.0, 0.01, 0.05)):
        alone, ok1 = shapes(d, p, m)
        assert np.array_equal(ok, ok1) and ok.all()
        for a, b in zip(got, alone):
            assert a.payload_kg == m
            np.testing.assert_allclose([a.tip_x_m, a.tip_y_m, a.angle_rad], [b.tip_x_m, b.tip_y_m, b.angle_rad],
                                       rtol=1e-9, atol=1e-12)  # fmt: skip
    # the heavier payload lowers the tip at every pressure above zero
    assert all(h.tip_y_m < l.tip_y_m for h, l in zip(together[2][0][1:], together[0][0][1:]))


def test_bad_arguments_are_input_errors_not_bare_or_silent():
    from actuator_design.elastica import lift_payload_kg

    d = Design(material_model=NH)
    for bad in ("abc", None, float("nan"), -1.0):
        with pytest.raises(InputError, match="pressure"):
            compliance(d, bad)
        with pytest.raises(InputError, match="p_max"):
            pv_table(d, bad)
    for n in (0, 1, 2.5):
        with pytest.raises(InputError, match="n must be"):
            pv_table(d, 1e5, n)
    with pytest.raises(InputError, match="m_max"):  # used to return a negative payload
        lift_payload_kg(d, 1e5, m_max=-1.0)
