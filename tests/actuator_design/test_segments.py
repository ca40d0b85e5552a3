"""Segmented tubes: the Segment API, the extension law, piecewise kinematics and the series evaluation."""

import math

import numpy as np
import pytest

from actuator_design import extension, junction
from actuator_design.bending import solve
from actuator_design.evaluate import evaluate
from actuator_design.extension import extend
from actuator_design.geometry import Design, Segment, design_from_dict
from actuator_design.kinematics import pose_from_segments, tip_from_angle
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError

P = np.array([0.0, 5e4, 2e5, 4e5])


def test_uniform_design_is_one_bending_segment():
    d = Design()
    assert d.segments == (Segment(0.17, 240, "bending"),)
    assert d.uniform and d.replace(fiber_turns=60).segments == (Segment(0.17, 60, "bending"),)
    assert Design.from_segments([Segment(0.17, 240)]) == d


def test_segment_checks_name_the_field():
    with pytest.raises(InputError, match="segment kind"):
        Segment(0.1, 10, "twisting")
    with pytest.raises(InputError, match="length_m"):
        Design(segments=(Segment(0.1, 240),))
    with pytest.raises(InputError, match="segments"):
        Design.from_segments([Segment(0.03, 10)] * 5)
    seg = Design.from_segments([Segment(0.1, 100, "extending"), Segment(0.07, 70)])
    with pytest.raises(InputError, match="fiber_turns"):
        seg.replace(fiber_turns=3)
    assert seg.length_m == pytest.approx(0.17) and seg.fiber_turns == 170 and not seg.uniform
    assert design_from_dict(seg.to_dict()) == seg


def test_evaluate_of_a_uniform_tube_is_the_bending_solve():
    d = Design()
    r, s = evaluate(d, P), solve(d, P)
    np.testing.assert_allclose(r.angle_rad, s.angle_rad, rtol=1e-12)
    np.testing.assert_allclose(r.blocked_force_N, s.blocked_force_straight_N, rtol=1e-12)
    np.testing.assert_allclose(r.volume_m3, s.volume_m3, rtol=1e-12)
    x, y = tip_from_angle(s.angle_rad, d.length_m)
    np.testing.assert_allclose([r.tip_x_m, r.tip_y_m], [x, y], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(r.water_volume_m3, d.bore_volume_m3 + s.volume_m3)


def test_extension_small_strain_hand_worked():
    """lambda - 1 = p r_o^2 / (mu (3 + rho^2)(r_o^2 - r_i^2)): 2.94 % for the paper's tube, mu 0.502 MPa at
    50 kPa, worked by hand (6.4e-5 / 3.9e-5 = 1.641, 3 + 1.6^2 = 5.56); at 1 kPa the linear law holds."""
    d = Design(material_model=NeoHookean(0.502e6))
    lin = 5e4 * 0.008**2 / (0.502e6 * (3 + 1.6**2) * (0.008**2 - 0.005**2))
    assert lin == pytest.approx(0.02940, rel=1e-3)
    # dense turns (no ballooning): at 1 kPa the stretch is the linear one to 1e-3
    e = extend(d, 0.1, 10_000, 1e3, NeoHookean(0.502e6))
    assert float(e.stretch) - 1 == pytest.approx(lin / 50, rel=2e-3)


def test_end_zone_of_a_bonded_end_hand_worked():
    """l_e^2 = I / (2 (3 + rho^2)(r_o^2 - r_i^2)), I = r_o^4 ln rho - r_o^2 (r_o^2 - r_i^2) + (r_o^4 - r_i^4)/4:
    the paper's section (mm) I = 4096 x 0.4700036 - 64 x 39 + 3471 / 4 = 296.885, denominator 2 x 5.56 x 39 =
    433.68, l_e = 0.8274 mm; the thin-wall limit is t / sqrt(12). A segment held at both ends lengthens by
    (lambda - 1)(L - 2 l_e) and fills pi r_o^2 of that (dense turns: lambda_2 = 1)."""
    assert extension.end_zone_length(0.008, 0.005) == pytest.approx(0.82739e-3, rel=1e-4)
    assert extension.end_zone_length(0.1, 0.0999) == pytest.approx(1e-4 / math.sqrt(12.0), rel=2e-3)
    d = Design(material_model=NeoHookean(0.502e6))
    free = extend(d, 0.1, 10_000, 5e4)
    held = extend(d, 0.1, 10_000, 5e4, bonded_ends=2)
    le = 0.82739e-3
    assert float(held.stretch) == float(free.stretch)
    assert (float(held.mean_stretch) - 1) * 0.1 == pytest.approx((float(free.stretch) - 1) * (0.1 - 2 * le), rel=1e-4)
    assert float(held.volume_m3) == pytest.approx(
        math.pi * 0.008**2 * (float(free.stretch) - 1) * (0.1 - 2 * le), rel=2e-4
    )
    # one bonded end: half the loss; the clamp and the cap hold a lone segment at both ends
    one = extend(d, 0.1, 10_000, 5e4, bonded_ends=1)
    assert float(one.mean_stretch) - 1 == pytest.approx(0.5 * (float(free.mean_stretch) + float(held.mean_stretch)) - 1)
    lone = Design.from_segments([Segment(0.1, 2000, "extending")], material_model=NeoHookean(0.502e6))
    r = evaluate(lone, 5e4)
    both = extend(lone, 0.1, 2000, 5e4, bonded_ends=2)
    assert float(r.tip_x_m) == pytest.approx(0.1 * float(both.mean_stretch), rel=1e-12)
    assert float(r.volume_m3) == pytest.approx(float(both.volume_m3), rel=1e-12)


def test_pose_from_segments():
    # one arc is tip_from_angle; two straight pieces add; two half arcs make the whole arc
    x, y, th = pose_from_segments([0.17], [1.2])
    assert (x, y) == pytest.approx(tip_from_angle(1.2, 0.17)) and th == 1.2
    assert pose_from_segments([0.1, 0.05], [0.0, 0.0]) == pytest.approx((0.15, 0.0, 0.0))
    assert pose_from_segments([0.085, 0.085], [0.6, 0.6]) == pytest.approx((*tip_from_angle(1.2, 0.17), 1.2))
    # a quarter circle then a straight piece: (R, R) then R along +y
    R = 0.1
    assert pose_from_segments([math.pi / 2 * R, R], [math.pi / 2, 0.0]) == pytest.approx((R, 2 * R, math.pi / 2))


def test_extend_then_bend():
    d = Design.from_segments([Segment(0.085, 120, "extending"), Segment(0.085, 120, "bending")])
    r = evaluate(d, P)
    assert r.ok.all() and r.calibrated
    assert np.all(np.diff(r.segment_stretch[0]) > 0) and np.all(r.segment_stretch[1] == 1)
    # the bending half takes the uniform tube's curvature (same pitch), over its length less the end zone of
    # its free fibre end beside the extending half (actuator_design.junction)
    full = solve(Design(), P)
    np.testing.assert_allclose(r.segment_curvature_1_per_m[1], full.kappa_1_per_m, rtol=1e-12)
    lost = junction.end_loss(P / Design().model().mu0, True, False) * 0.008
    np.testing.assert_allclose(r.angle_rad, full.kappa_1_per_m * (0.085 - lost), rtol=1e-12)
    assert np.all(lost[1:] > 0.002) and np.all(lost < 0.012)
    # blocked force: the elastica's point stop at y = 0 (actuator_design.elastica.stop_force): the soft
    # extending base yields, so it is far below the bending half's held-arc balance (2 x the uniform tube's)
    from actuator_design.elastica import stop_force

    np.testing.assert_allclose(r.blocked_force_N, stop_force(d, P)[0], rtol=1e-12)
    assert np.all(r.blocked_force_N[1:] < 0.1 * 2 * full.blocked_force_straight_N[1:])


def test_largest_stretch_is_the_far_fibre_or_the_extension():
    """Dense turns (no ballooning): the far fibre's 1 + 2 kappa lambda_2 r_o on a bending segment (the paper's
    tube at 200 kPa: kappa = 2.459 rad / 0.17 m, so 1.231), the axial stretch on an extending one."""
    d = Design()
    r, s = evaluate(d, 2e5), solve(d, 2e5)
    assert float(r.max_stretch) == pytest.approx(1 + 2 * 0.008 * float(s.lam2) * float(s.angle_rad) / 0.17, rel=1e-12)
    assert float(r.max_stretch) == pytest.approx(1.231, abs=1e-3)
    ext = Design.from_segments([Segment(0.17, 240, "extending")])
    e = evaluate(ext, 2e5)
    # the stretch away from the bonded ends, not the segment's mean (which the end zones lower)
    assert float(e.max_stretch) == pytest.approx(float(extend(ext, 0.17, 240, 2e5).stretch), rel=1e-12)
    assert float(e.max_stretch) > float(e.segment_stretch[0])
    assert float(e.angle_rad) == 0 and float(e.blocked_force_N) == 0
