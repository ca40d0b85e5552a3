"""Segments in series under loads: the elastica (payload, self-weight) and the force on a stop at a contact
angle. Hand cases (a linear cantilever, the contact's arm and pressure worked step by step) and the
self-consistency of the piecewise laws with the free responses of :func:`actuator_design.evaluate.evaluate`
(which the segmented FEM set checks) and with the uniform tube."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.bending import curvature_factor
from actuator_design.elastica import lift_payload_kg, shape, shapes, stop_force
from actuator_design.evaluate import evaluate
from actuator_design.extension import extend
from actuator_design.force import blocked_force
from actuator_design.geometry import Design, Segment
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
    """The elastica of two equal bending segments (same pitch) is the uniform tube's; their stop force is
    the uniform tube's point stop (:func:`stop_force`), not its held-arc balance."""
    u = Design(material_model=NH)
    d = _seg((0.085, 120, "bending"), (0.085, 120, "bending"))
    p = np.array([0.5e5, 1e5, 2e5])
    for a, b in zip(shapes(d, p, 0.02)[0], shapes(u, p, 0.02)[0]):
        assert (a.tip_x_m, a.tip_y_m, a.angle_rad) == pytest.approx((b.tip_x_m, b.tip_y_m, b.angle_rad), rel=1e-9)
    assert lift_payload_kg(d, 1e5) == pytest.approx(lift_payload_kg(u, 1e5), rel=1e-9)
    pp = np.array([0.0, 1e5, 2e5])
    F, ok = stop_force(u, pp)
    assert ok.all() and F[0] == 0.0
    np.testing.assert_allclose(blocked_force(d, pp, 0.0), F, rtol=1e-9)


def test_point_stop_is_three_halves_of_the_balance_in_the_linear_range():
    """Exact small-deflection result: a uniform pressure curvature k_p = M / B held at the tip by a point
    force: ``y = k_p L^2 / 2 - F L^3 / (3 B) = 0`` gives ``F = 3/2 M / L``, 3/2 of the held-arc balance."""
    u = Design(material_model=NH)
    p = np.array([1e3, 2e3])
    F, ok = stop_force(u, p)
    assert ok.all()
    np.testing.assert_allclose(F / blocked_force(u, p, 0.0), 1.5, rtol=3e-3)


def test_extend_bend_stop_force_is_the_two_stiffness_cantilever():
    """Small-deflection hand case for an extending base (a, B_e) and a bending tip segment (b, B_b): the free
    tip height y_f = k_p b^2 / 2 is pushed back to 0 by F through the compliance
    ``C = (L^3 - b^3) / (3 B_e) + b^3 / (3 B_b)`` (tip load on a beam of two stiffnesses), so F = y_f / C.
    B_b = mu0 (3 + rho^2) I_layer / c_kappa, the held wall's stiffness about the layer (as the uniform
    cantilever of test_volume_elastica), B_e = 4 mu0 pi/4 (r_o^4 - r_i^4)."""
    d = EXT_BEND
    p = 2e3
    yf = float(evaluate(d, p, force=False).tip_y_m)
    n_eq = 120 * 0.17 / 0.085
    ck, _ = curvature_factor(Design(material_model=NH), n_eq, p, NH)
    B_b = 0.5e6 * (3 + (0.008 / 0.005) ** 2) * d.I_layer_m4 / float(ck)
    B_e = 4 * 0.5e6 * math.pi / 4 * (0.008**4 - 0.005**4)
    L, b = 0.17, 0.085
    C = (L**3 - b**3) / (3 * B_e) + b**3 / (3 * B_b)
    F, ok = stop_force(d, [p])
    assert ok[0] and F[0] == pytest.approx(yf / C, rel=0.03)
    assert float(evaluate(d, p).blocked_force_N) == pytest.approx(F[0], rel=1e-12)


def test_contact_force_holds_the_tip_at_its_contact_height():
    """Self-consistency of the contact: zero up to the contact pressure, then the force that, as a tip load
    on the elastica at that pressure, puts the tip back at the height the free tube had at contact. (The
    extend-then-bend tube: under the same tip load the bend-then-extend tube has a curled equilibrium
    besides the held one, and a single solve may pick either; the stop follows the held one along its ramp.)"""
    d = EXT_BEND
    theta, p = 0.6, 3e5
    p_c, rc = _contact(d, theta)
    assert 0 < p_c < p
    assert blocked_force(d, 0.95 * p_c, theta) == 0.0
    F = blocked_force(d, p, theta)
    sh = shape(d, p, F / G, self_weight=False)
    assert sh.tip_y_m == pytest.approx(float(rc.tip_y_m), abs=2e-6)
    # pushing harder than the straight stop is not needed: held at an angle it takes less
    assert 0 < F < blocked_force(d, p, 0.0)


def test_held_tube_that_snaps_is_refused():
    """Two equal bending segments (the paper's NR tube) held at 0.5 rad: the held arch leaves its branch
    between 300 and 400 kPa (the elastica's next equilibrium is a curl); no force is made up there."""
    from hea_core.errors import ModelError

    d = Design.from_segments([Segment(0.085, 120), Segment(0.085, 120)], material="NR")
    assert blocked_force(d, 3e5, 0.5) > 0
    with pytest.raises(ModelError, match="snaps"):
        blocked_force(d, [3e5, 4e5], 0.5)


def _contact(d, theta):
    """Contact pressure by bisection on the free tip angle, and evaluate's responses there."""
    lo, hi = 0.0, 6e5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if evaluate(d, mid, force=False).tip_theta_rad < theta else (lo, mid)
    return 0.5 * (lo + hi), evaluate(d, 0.5 * (lo + hi), force=False)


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
