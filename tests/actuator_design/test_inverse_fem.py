"""The inverse design's FEM check: reading the FEM's responses, the model's error, the output space mapping,
and one end-to-end run on a minimal FEM mesh (the coarse-mesh numbers are perf/bench_inverse.py's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.designfile import load_design
from actuator_design.inverse import verify
from actuator_design.inverse.materials import library_option
from actuator_design.inverse.responses import Score
from actuator_design.inverse.run import run_request
from actuator_design.inverse.targets import AngleTarget, ForceLimit, Targets, TipTarget

#: a minimal FEM mesh: one element through the wall, 8 around the half circumference, 10 mm rows
MESH = (1, 8, 0.01, 1)


def _doc():
    pts = [
        {"pressure_kPa": 0.0, "angle_deg": 0.0, "tip_x_mm": 100.0, "tip_y_mm": 0.0, "volume_added_m3": 0.0},
        {
            "pressure_kPa": 200.0,
            "angle_deg": 60.0,
            "tip_x_mm": 82.7,
            "tip_y_mm": 47.7,
            "volume_added_m3": 2e-6,
            "wall_stretch_far_side_max": 1.4,
            "blocked_force_N": 1.5,
        },
    ]
    return {"points": pts, "complete": True}


def test_fem_responses_scores_and_model_error_by_hand():
    t = Targets(
        angles=[AngleTarget(2e5, math.radians(61.2))],
        tips=[TipTarget(2e5, 0.0827, 0.0480)],
        force=ForceLimit(1.2, 2e5),
        max_volume_m3=2.5e-6,
    )
    fr = verify.fem_responses(_doc(), t)
    assert fr["angle_rad"] == [pytest.approx(math.radians(60.0))] and fr["force_N"] == 1.5
    sc = verify.fem_score(fr, t, library_option("NR"))
    # 60 against 61.2 deg: 1.2 deg off, the 2 % tolerance of 61.2 deg is 1.224 deg
    assert sc["errors"][0] == pytest.approx(1.2 / 1.224)
    assert sc["errors"][1] == pytest.approx(0.3)  # 0.3 mm off a 1 mm tolerance
    assert sc["limits"]["force"] == pytest.approx(1 - 1.5 / 1.2) and sc["limits"]["volume"] == pytest.approx(-0.2)
    assert sc["met"] and sc["limits"]["strength"] is None  # NR's elongation at break is not in the table
    model = Score(
        errors=None,
        limits={},
        mismatch=0.0,
        force_N=1.2,
        volume_m3=2.2e-6,
        max_stretch=1.3,
        responses={"angle_rad": [math.radians(63.0)], "tip_m": [[0.0830, 0.0481, 1.1]]},
    )
    me = verify.model_error(model, fr, t)
    assert me["angle_rel"][0] == pytest.approx(0.05) and me["force_rel"] == pytest.approx(-0.2)
    assert me["volume_rel"] == pytest.approx(0.1) and me["tip_mm"][0] == pytest.approx(0.5)
    kw = verify.corrections(model, fr, t)
    assert kw["angle_factors"][0] == pytest.approx(60 / 63) and kw["force_factor"] == pytest.approx(1.25)
    assert kw["tip_shift"][0] == pytest.approx((-0.0003, -0.0004))


def test_a_ramp_that_stops_short_is_not_met():
    t = Targets(angles=[AngleTarget(3e5, 1.0)])
    fr = verify.fem_responses({**_doc(), "complete": False}, t)
    assert fr["angle_rad"] == [None]
    assert not verify.fem_score(fr, t, library_option("NR"))["met"]
    assert verify.corrections(None, fr, t) is None


def test_output_space_mapping_meets_the_target_by_the_fem(tmp_path):
    """The reduced model is off the FEM on a section it was not calibrated for; one round of output space
    mapping aims it so that the FEM meets the angle within the 2 % tolerance."""
    opts = {
        "target_angle_deg": "18",
        "at_kPa": "100",
        "materials": "NR",
        "wall_mm": "3:3",
        "r_in_mm": "4.5:4.5",
        "length_mm": "60:90",
        "turns": "60:120",
        "pop_size": 8,
        "generations": 3,
        "samples": 8,
        "fem_check": 1,
        "fem_rounds": 2,
    }
    out = tmp_path / "design.json"
    doc = run_request({**opts, "fem_mesh": MESH}, out, executor="serial", cache_dir=tmp_path / "cache")
    ch = doc["chosen"]
    assert ch["fem"]["met"] and doc["chosen_fem_confirmed"]
    assert abs(ch["fem"]["errors"][0]) <= 1.0
    fem_angle = math.degrees(ch["fem"]["responses"]["angle_rad"][0])
    assert fem_angle == pytest.approx(18.0, rel=0.02)
    # the model's error against the FEM is stated for the chosen design
    assert ch["fem"]["model_error"]["angle_rel"][0] is not None
    assert doc["fem_rounds"][0]["checked"] == 1
    df = load_design(out)
    assert df.doc["choice"]["rule"] == "inverse" and df.design.material == "NR"
    assert len(list((tmp_path / "cache").glob("*.json"))) == len(doc["fem_rounds"])


def _angle_targets(*angles):
    return Targets(angles=[AngleTarget(1e5 * (i + 1), a) for i, a in enumerate(angles)])


def test_broyden_mapping_meets_an_affine_fem_in_two_rounds_by_hand():
    """Model m(x) = x, 'FEM' f(x) = 1.2 x + 0.1, target 1 rad. Round 1 (S_0 = f/m = 1.3 at x = 1): aim
    1/1.3 = 0.76923, f = 1.02308; the secant update gives S_1 = df/dm = 1.2 exactly, so round 2 aims at
    0.76923 + (1 - 1.02308)/1.2 = 0.75, where f = 1 exactly. The plain multiplicative correction (c = f/m at
    the last design) would aim at 0.76923/1.02308 = 0.75188: f = 1.00226, still off."""
    from actuator_design.inverse.mapping import Mapping

    def fem(x):
        return 1.2 * x + 0.1

    t = _angle_targets(1.0)
    mp = Mapping(t)
    mp.observe([1.0], [fem(1.0)])
    a1 = mp.aim()[0]
    assert a1 == pytest.approx(1 / 1.3)
    s1, kw = mp.scaled_targets()
    assert s1.angles[0].angle_rad == pytest.approx(a1) and kw["angle_factors"][0] == pytest.approx(1.3)
    mp.observe([a1], [fem(a1)])
    assert mp.S[0, 0] == pytest.approx(1.2) and mp.updates == 1
    a2 = mp.aim()[0]
    assert a2 == pytest.approx(0.75) and fem(a2) == pytest.approx(1.0)
    assert fem(a1 / fem(a1)) == pytest.approx(1.002255639, rel=1e-9)  # the plain correction's miss


def test_broyden_update_keeps_the_secant_condition_and_shifts_tips():
    """Two angles and a tip: after an update S dm = df (Broyden's secant condition), and a tip's aim is
    the target less the FEM-minus-model shift in the first round."""
    from actuator_design.inverse.mapping import Mapping, target_vector

    t = Targets(angles=[AngleTarget(1e5, 0.5), AngleTarget(2e5, 1.0)], tips=[TipTarget(2e5, 0.08, 0.05)])
    assert target_vector(t) == pytest.approx([0.5, 1.0, 0.08, 0.05])
    mp = Mapping(t)
    m0, f0 = np.array([0.6, 1.1, 0.081, 0.048]), np.array([0.55, 0.9, 0.082, 0.049])
    mp.observe(m0, f0)
    s, kw = mp.scaled_targets({"force_factor": 1.1})
    assert kw["angle_factors"] == pytest.approx([0.55 / 0.6, 0.9 / 1.1]) and kw["force_factor"] == 1.1
    assert kw["tip_shift"][0] == pytest.approx((0.001, 0.001))
    assert (s.tips[0].x_m, s.tips[0].y_m) == pytest.approx((0.079, 0.049))
    m1, f1 = np.array([0.55, 1.2, 0.079, 0.050]), np.array([0.51, 1.02, 0.0805, 0.0505])
    mp.observe(m1, f1)
    assert mp.S @ (m1 - m0) == pytest.approx(f1 - f0, abs=1e-12)


def test_mapping_without_response_targets_and_with_a_straight_model():
    """Only limits (no angle, tip or path): nothing to aim, the limits' factors pass through; a model angle
    of 0 starts additive (no factor from a division by zero)."""
    from actuator_design.inverse.mapping import Mapping

    t = Targets(force=ForceLimit(1.0, 2e5))
    mp = Mapping(t)
    mp.observe([], [])
    mp.observe([], [])
    assert mp.S.shape == (0, 0) and mp.updates == 0
    mp = Mapping(_angle_targets(0.5))
    mp.observe([0.0], [0.1])
    assert mp.S[0, 0] == 1.0 and mp.aim()[0] == pytest.approx(0.4)


def test_a_stalled_mapping_restarts_from_the_next_checked_design(monkeypatch):
    """The rounds' control, with a scripted FEM: from A (closest) the worst error goes 2.0 -> 1.2 -> 1.19,
    above 0.97 x 1.2, so the mapping has stalled and restarts from B; B's first round meets the target."""
    from types import SimpleNamespace

    from actuator_design.inverse import answer

    t = _angle_targets(1.0)

    def cand(name, model_angle, fem_angle, err):
        fr = {"angle_rad": [fem_angle], "tip_m": [], "path_m": None, "force_N": None, "volume_m3": None}
        sc = SimpleNamespace(responses={"angle_rad": [model_angle]}, force_N=None, volume_m3=None)
        fem = {"responses": fr, "errors": [err], "met": err <= 1.0}
        return SimpleNamespace(name=name, score=sc, fem=fem, design=None, option=SimpleNamespace(name="NR"), x={})

    script = iter([("A1", 1.2), ("A2", 1.19), ("B1", 0.5)])

    def refine(shifted, space, start, seed, base):
        return cand(None, 1.0, 1.0, 9.0)

    def check(cs, *a, **k):
        for c in cs:
            c.name, err = next(script)
            c.fem = cand(c.name, 1.0, 1.0 + 0.02 * err, err).fem

    monkeypatch.setattr(answer, "_refine", refine)
    monkeypatch.setattr(answer, "variables_of", lambda d, m: {})
    monkeypatch.setattr(answer.robustness, "probabilities", lambda *a, **k: {})
    monkeypatch.setattr(answer.verify, "check", check)
    problem = SimpleNamespace(score_of=lambda x: (None, None, cand(None, 1.0, 1.0, 9.0).score))
    rounds = []
    queue = [cand("A", 1.1, 1.04, 2.0), cand("B", 0.9, 1.05, 2.5)]
    out = answer._map(queue, (t, None, problem, "tiny", None, None, 1, 8), 6, rounds, lambda k: None)
    assert [c.name for c in out] == ["B1", "A2", "A1"] and out[0].fem["met"]
    assert [r.get("next") is not None for r in rounds] == [False, True, False]
