"""Segments in series under loads: the elastica (payload, self-weight) and the force on a stop at a contact
angle. Hand cases (a linear cantilever, the contact's arm and pressure worked step by step) and the
self-consistency of the piecewise laws with the free responses of :func:`actuator_design.evaluate.evaluate`
(which the segmented FEM set checks) and with the uniform tube."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.bending import curvature_factor, pressure_moment, wall_moment, wall_pressure_moment
from actuator_design.elastica import lift_payload_kg, shape, shapes
from actuator_design.evaluate import evaluate
from actuator_design.extension import extend
from actuator_design.force import blocked_force
from actuator_design.geometry import Design, Segment
from actuator_design.turns import hoop_compliance
from elastomers.hyperelastic import NeoHookean

NH = NeoHookean(0.5e6)
G = 9.80665


def _seg(*parts):
    return Design.from_segments([Segment(L, n, k) for L, n, k in parts], material_model=NH)


EXT_BEND = _seg((0.085, 120, "extending"), (0.085, 120, "bending"))
BEND_EXT = _seg((0.085, 120, "bending"), (0.085, 120, "extending"))
THREE = _seg((0.06, 80, "bending"), (0.05, 60, "extending"), (0.06, 100, "bending"))


@pytest.mark.parametrize("d", [EXT_BEND, BEND_EXT, THREE], ids=["ext-bend", "bend-ext", "bend-ext-bend"])
def test_unloaded_elastica_is_the_piecewise_arc_of_evaluate(d):
    """Self-consistency: without loads each bending segment is its arc (end zones included), each extending
    one a straight piece of its stretched length, as evaluate's pose."""
    p = np.array([0.0, 1e5, 2e5, 3e5])
    got, ok = shapes(d, p, 0.0, self_weight=False)
    r = evaluate(d, p)
    assert ok.all()
    for j in range(p.size):
        assert got[j].tip_x_m == pytest.approx(r.tip_x_m[j], abs=2e-5)
        assert got[j].tip_y_m == pytest.approx(r.tip_y_m[j], abs=2e-5)
        assert got[j].angle_rad == pytest.approx(r.tip_theta_rad[j], abs=1e-4)
        assert got[j].s[-1] == pytest.approx(np.sum(r.segment_length_m[:, j]), rel=1e-12)


def test_extending_tube_is_a_linear_cantilever():
    """Exact small-deflection solution: a tip load P and the weight W = q L spread over the current length L,
    ``y_tip = -(P L^3 / 3 + W L^3 / 8) / B_e`` with ``B_e = 4 mu0 pi/4 (r_o^4 - r_i^4)`` (the hoop-wound wall
    about its centroid), L the stretched length at pressure; two extending segments are one."""
    one = _seg((0.17, 240, "extending"))
    B = 4 * 0.5e6 * math.pi / 4 * (0.008**4 - 0.005**4)
    m = 2e-3
    for p in (0.0, 1e5):
        lam = float(extend(one, 0.17, 240, p, NH, bonded_ends=2).mean_stretch)
        L = 0.17 * lam
        assert shape(one, p, m, self_weight=False).tip_y_m == pytest.approx(-m * G * L**3 / (3 * B), rel=3e-3)
    # the weight term on a stiff wall (small deflection): 20 MPa, unpressurised
    stiff = NeoHookean(20e6)
    one = Design.from_segments([Segment(0.17, 240, "extending")], material_model=stiff)
    two = Design.from_segments([Segment(0.1, 140, "extending"), Segment(0.07, 100, "extending")], material_model=stiff)
    W = one.linear_weight_density_kg_per_m * 0.17 * G
    P = (m + one.cap_mass_kg) * G
    expect = -(P * 0.17**3 / 3 + W * 0.17**3 / 8) / (B * 40)
    assert shape(one, 0.0, m).tip_y_m == pytest.approx(expect, rel=3e-3)
    assert shape(two, 0.0, m).tip_y_m == pytest.approx(expect, rel=3e-3)
    # stretched by pressure (p / mu0 = 0.2): the same weight over the longer tube
    L = 0.17 * float(extend(one, 0.17, 240, 4e6, stiff, bonded_ends=2).mean_stretch)
    assert L > 0.18
    expect = -(P * L**3 / 3 + W * L**3 / 8) / (B * 40)
    assert shape(one, 4e6, m).tip_y_m == pytest.approx(expect, rel=3e-3)


def test_two_equal_bending_segments_are_the_uniform_tube():
    u = Design(material_model=NH)
    d = _seg((0.085, 120, "bending"), (0.085, 120, "bending"))
    p = np.array([0.5e5, 1e5, 2e5])
    for a, b in zip(shapes(d, p, 0.02)[0], shapes(u, p, 0.02)[0]):
        assert (a.tip_x_m, a.tip_y_m, a.angle_rad) == pytest.approx((b.tip_x_m, b.tip_y_m, b.angle_rad), rel=1e-9)
    pp = np.array([0.0, 1e5, 2e5, 4e5])
    for th in (0.0, 0.5, 1.0, 2.0):
        np.testing.assert_allclose(blocked_force(d, pp, th), blocked_force(u, pp, th), rtol=1e-9, atol=1e-12)
    assert lift_payload_kg(d, 1e5) == pytest.approx(lift_payload_kg(u, 1e5), rel=1e-9)


def _net_by_hand(d, seg, p, kappa):
    """M_p + M_q - M_w(kappa / c_kappa) of segment ``seg``'s pitch on the whole tube, written out."""
    n_eq = seg.fiber_turns * d.length_m / seg.length_m
    u = Design(material_model=NH, fiber_turns=round(n_eq)) if float(n_eq).is_integer() else None
    g_mean, _ = hoop_compliance(d.length_m, d.r_out_m, d.r_in_m, n_eq, d.fiber_diameter_m, NH.mu0)
    l2 = 1.0 + float(g_mean) * p
    ck, _ = curvature_factor(u, n_eq, p, NH)
    Mp = p * u.Q_m3 * l2**3 + p * u.wall_area_m2 * u.r_out_m * l2**3
    assert Mp == pytest.approx(float(pressure_moment(u, p, l2) + wall_pressure_moment(u, p, l2)), rel=1e-12)
    return Mp - float(wall_moment(u, kappa / float(ck), l2, NH))


def _contact(d, theta):
    """Contact pressure by bisection on the free tip angle, and evaluate's responses there."""
    lo, hi = 0.0, 6e5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if evaluate(d, mid).tip_theta_rad < theta else (lo, mid)
    return 0.5 * (lo + hi), evaluate(d, 0.5 * (lo + hi))


@pytest.mark.parametrize("which", ["ext-bend", "bend-ext"])
def test_contact_force_of_segments_worked_by_hand(which):
    """The stop at the tip pushes along -y; held from the contact pressure p_c on, the tube keeps its shape
    at contact (each bending segment its curvature there, extending ones their stretch at p) and the force
    balances the moment left at the first bending segment's base over its arm along x:
    ext-bend ``a = L_2 sin(t)/t``; bend-ext ``a = L_1 sin(t)/t + lambda L_2 cos(t)``, t the contact angle."""
    d = EXT_BEND if which == "ext-bend" else BEND_EXT
    theta, p = 0.6, 3e5
    p_c, rc = _contact(d, theta)
    j = 1 if which == "ext-bend" else 0
    kappa = float(rc.segment_curvature_1_per_m[j])
    r = evaluate(d, p)
    if which == "ext-bend":
        arm = 0.085 * math.sin(theta) / theta
    else:
        arm = 0.085 * math.sin(theta) / theta + float(r.segment_length_m[1]) * math.cos(theta)
    F = _net_by_hand(d, d.segments[j], p, kappa) / arm
    assert 0 < p_c < p
    assert blocked_force(d, p, theta) == pytest.approx(F, rel=2e-3)
    # below the contact pressure the stop is not touched; held straight it is evaluate's blocked force
    assert blocked_force(d, 0.9 * p_c, theta) == 0.0
    assert blocked_force(d, p, 0.0) == pytest.approx(float(r.blocked_force_N), rel=1e-9)


def test_payload_and_contact_targets_score_segmented_designs():
    """The inverse design's payload and contact-force limits on a segmented tube are the elastica's and the
    contact balance's."""
    from actuator_design.inverse.responses import PAYLOAD_SCALE_M, score
    from actuator_design.inverse.targets import AngleTarget, ForceLimit, PayloadLimit, Targets

    d = EXT_BEND
    t = Targets(angles=[AngleTarget(2e5, 1.0)], force=ForceLimit(0.5, 3e5, 0.6), payload=PayloadLimit(0.01, 0.02, 2e5))
    sc = score(d, t)
    y = shape(d, 2e5, 0.01).tip_y_m
    assert sc.limits["payload"] == pytest.approx((0.02 - y) / PAYLOAD_SCALE_M, rel=1e-9)
    assert sc.force_N == pytest.approx(blocked_force(d, 3e5, 0.6), rel=1e-12)
