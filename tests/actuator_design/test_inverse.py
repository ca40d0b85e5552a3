"""Inverse design: targets' errors, materials' uncertainty, strength, space, the search and the CLI.

Small problems only (one or two materials, a short search); the long numbers are perf/bench_inverse.py's.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from actuator_design.bending import bending_angle
from actuator_design.evaluate import evaluate
from actuator_design.force import blocked_force
from actuator_design.geometry import FIBER_DIAMETER_M, Design, Segment
from actuator_design.inverse import robustness, search
from actuator_design.inverse.materials import Z95, MaterialOption, library_option, model_json_option
from actuator_design.inverse.request import request_from_options
from actuator_design.inverse.responses import score
from actuator_design.inverse.space import MIN_WALL_M, Space, variables_of
from actuator_design.inverse.strength import strength_margin, strength_report
from actuator_design.inverse.targets import (
    AngleTarget,
    PathTarget,
    Targets,
    TipTarget,
    read_path_csv,
    targets_from_toml,
)
from elastomers.hardness import bs903_E_Pa, gent_E_Pa, loglinear_E_Pa
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import DataFormatError, InputError


def test_target_errors_are_worked_by_hand():
    a = AngleTarget(300e3, math.radians(90.0))
    # 2 % of 90 deg is 1.8 deg: 91.8 deg sits exactly at the tolerance, 90.9 deg at half of it
    assert a.error(math.radians(91.8)) == pytest.approx(1.0)
    assert a.error(math.radians(90.9)) == pytest.approx(0.5)
    t = TipTarget(200e3, 0.10, 0.05, angle_rad=math.radians(60.0))
    # 3-4-5: 0.3 mm and 0.4 mm off is 0.5 mm, half the 1 mm tolerance; the pose's 1 deg off is half of 2 deg
    assert t.error(0.1003, 0.0504, math.radians(60.0)) == pytest.approx(0.5)
    assert t.error(0.10, 0.05, math.radians(61.0)) == pytest.approx(0.5)
    path = PathTarget([1e5, 2e5], [0.1, 0.09], [0.01, 0.03])
    # offsets 1 mm and 3 mm: RMS sqrt((1 + 9) / 2) = sqrt(5) mm
    assert path.error([0.101, 0.09], [0.01, 0.033]) == pytest.approx(math.sqrt(5.0))


def test_targets_refuse_what_cannot_be_asked():
    with pytest.raises(InputError, match="no target"):
        Targets()
    with pytest.raises(InputError, match="600 kPa"):
        Targets(angles=[AngleTarget(700e3, 1.0)])
    with pytest.raises(InputError, match="increasing"):
        PathTarget([2e5, 1e5], [0.1, 0.1], [0.0, 0.01])


def test_output_space_mapping_shifts_targets_by_hand():
    t = Targets(angles=[AngleTarget(1e5, 1.0)], tips=[TipTarget(1e5, 0.1, 0.05)])
    s = t.scaled(angle_factors=[1.25], tip_shift=[(0.002, -0.001)])
    # a FEM reading 1.25 x the model: the model must aim at 1/1.25 of the angle; a tip 2 mm ahead: 2 mm short
    assert s.angles[0].angle_rad == pytest.approx(0.8)
    assert (s.tips[0].x_m, s.tips[0].y_m) == pytest.approx((0.098, 0.051))


def test_cli_budget_defaults_follow_the_problems_kind():
    """Without --pop-size/--generations the run takes the search's budget for its kind: segments in series or
    a path get the larger one (the CLI's help says 60 x 80), a single uniform target the smaller."""
    from actuator_design.inverse import run

    assert run._int({}, "pop_size", 4) is None and run._int({}, "generations", 1) is None
    t = Targets(angles=[AngleTarget(1e5, 1.0)])
    nr = (library_option("NR"),)
    assert search.budget(t, Space(nr, segments=(1, 2))) == (search.POP_SIZE_LARGE, search.N_GEN_LARGE) == (60, 80)
    assert search.budget(t, Space(nr)) == (search.POP_SIZE, search.N_GEN) == (30, 30)
    assert search.budget(t, Space(nr), pop_size=8, n_gen=2) == (8, 2)


def test_strength_margin_by_hand_and_unknown_without_elongation():
    opt = MaterialOption("X", NeoHookean(1e5), None, None, "none", "", elongation_at_break=2.0)
    # 50 % strain against half of 200 %: margin 0.5 / 1.0 - 1 = -0.5 (within)
    assert strength_margin(1.5, opt, 0.5) == pytest.approx(-0.5)
    assert strength_margin(2.5, opt, 0.5) == pytest.approx(0.5)
    rep = strength_report(1.2, library_option("PDMS"), 0.5)
    assert rep["elongation_at_break_pct"] is None and rep["verdict"].startswith("unknown")
    assert strength_margin(1.2, library_option("PDMS"), 0.5) is None


def test_library_material_spread_is_the_three_shore_a_relations():
    opt = library_option("NR")
    mus = [f(45.0) / 3.0 for f in (gent_E_Pa, loglinear_E_Pa, bs903_E_Pa)]
    assert (opt.mu_low_Pa, opt.mu_high_Pa) == pytest.approx((min(mus), max(mus)))
    assert opt.mu0_Pa == pytest.approx(gent_E_Pa(45.0) / 3.0)
    f = opt.factors(4000, np.random.default_rng(3))
    lo, hi = math.log(min(mus) / opt.mu0_Pa), math.log(max(mus) / opt.mu0_Pa)
    assert np.log(f).min() >= lo and np.log(f).max() <= hi
    # log-uniform: the mean of ln f is the interval's middle, its variance (hi - lo)^2 / 12
    assert np.mean(np.log(f)) == pytest.approx(0.5 * (lo + hi), abs=0.02 * (hi - lo))
    assert np.var(np.log(f)) == pytest.approx((hi - lo) ** 2 / 12.0, rel=0.05)


def test_fit_interval_is_a_log_normal_of_the_95_percent_half_width(tmp_path):
    f = tmp_path / "m.json"
    f.write_text(json.dumps({"model": "neo-hookean", "params": {"mu": 4e5}, "mu_ci_Pa": [2e5, 8e5], "name": "fitted"}))
    opt = model_json_option(f)
    ln = np.log(opt.factors(20000, np.random.default_rng(1)))
    # ln 2 either side is the 95 % half width: sigma = ln 4 / (2 x 1.96) = 0.3537
    assert np.std(ln) == pytest.approx(math.log(4.0) / (2 * 1.959964), rel=0.02)
    assert Z95 == pytest.approx(1.959964, rel=1e-6)
    assert np.mean(ln) == pytest.approx(0.0, abs=0.01)
    f.write_text(json.dumps({"model": "neo-hookean", "params": {"mu": 4e5}, "mu_ci_Pa": [5e5, 8e5]}))
    with pytest.raises(DataFormatError, match="does not contain"):
        model_json_option(f)


def test_space_round_trip_and_fabrication_limits():
    space = Space((library_option("PDMS"),), segments=(1, 2))
    x = {
        "material": "PDMS",
        "wall": 6,
        "r_in": 10,
        "length": 0.15,
        "n_seg": 2,
        "kind_0": "extending",
        "turns_0": 40,
        "w_0": 0.5,
        "kind_1": "bending",
        "turns_1": 300,
        "w_1": 1.0,
    }
    d, _ = space.design(x)
    assert [s.kind for s in d.segments] == ["extending", "bending"]
    assert d.segments[0].length_m == pytest.approx(0.05) and d.wall_thickness_m == pytest.approx(3e-3)
    back = variables_of(d, "PDMS")
    assert space.design(back)[0].segments == d.segments
    # 300 turns over 100 mm at 0.45 mm a yarn: 135 mm of yarn side by side, 35 % too many
    assert space.fabrication_violation(d) == pytest.approx(300 * FIBER_DIAMETER_M / 0.1 - 1.0)
    with pytest.raises(InputError, match="fabrication limit"):
        Space((library_option("PDMS"),), wall_m=(1.0e-3, 3e-3))


def test_score_reads_the_reduced_model_at_the_target_pressures():
    d = Design(length_m=0.12, r_out_m=0.0075, r_in_m=0.0045, fiber_turns=100, material="NR")
    theta = float(bending_angle(d, 2e5))
    t = Targets(angles=[AngleTarget(2e5, theta * 1.01)], max_volume_m3=1e-5)
    sc = score(d, t)
    # 1 % short of the target is half the 2 % tolerance
    assert sc.errors[0] == pytest.approx(0.5 / 1.01, rel=1e-6)
    assert sc.volume_m3 == pytest.approx(float(evaluate(d, 2e5).volume_m3))
    assert sc.limits["volume"] == pytest.approx(sc.volume_m3 / 1e-5 - 1.0)


def test_search_meets_one_angle_with_a_force_limit_checked_independently():
    targets, space = request_from_options(
        target_angle_deg="90",
        at_kPa="300",
        min_force_N="1",
        max_volume_ml="5",
        materials="TPE",
        wall_mm="3.5:4",
        r_in_mm="4:4.5",
    )
    cands, _, stats = search.run(targets, space, pop_size=12, n_gen=6, n_candidates=2, seed=3)
    best = cands[0]
    assert best.score.met and stats["evaluations"] == 72
    d = best.design
    # the model's own functions, called directly, agree the design meets the targets and the limits
    assert math.degrees(float(bending_angle(d, 3e5))) == pytest.approx(90.0, rel=0.02)
    assert float(blocked_force(d, 3e5)) >= 1.0
    assert float(evaluate(d, 3e5).volume_m3) <= 5e-6
    assert d.wall_thickness_m >= MIN_WALL_M - 1e-12 and d.fiber_turns * d.fiber_diameter_m <= d.length_m


def test_probability_is_the_share_of_the_modulus_interval_that_meets_the_target():
    """A neo-Hookean tube's angle depends on p / mu only, so the target is met for modulus factors in
    [f1, f2] around 1 (found by root finding); under a log-uniform spread the probability is the share of
    ln f that interval covers."""
    from scipy.optimize import brentq

    opt = library_option("PDMS")
    d = Design(length_m=0.15, r_out_m=0.008, r_in_m=0.005, fiber_turns=120, material="PDMS")
    th = float(bending_angle(d, 1e5))
    t = Targets(angles=[AngleTarget(1e5, th, rel_tol=0.05)])

    def miss(f, side):
        return float(bending_angle(d, 1e5, model=NeoHookean(opt.mu0_Pa * f))) - th * (1 + side * 0.05)

    # a stiffer wall (f > 1) bends less: 5 % short at f2, 5 % over at f1
    f1, f2 = brentq(miss, 0.5, 1.0, args=(1,)), brentq(miss, 1.0, 2.0, args=(-1,))
    lo, hi = math.log(opt.mu_low_Pa / opt.mu0_Pa), math.log(opt.mu_high_Pa / opt.mu0_Pa)
    expected = (min(math.log(f2), hi) - max(math.log(f1), lo)) / (hi - lo)
    got = robustness.probabilities(d, opt, t, n=200, seed=5)
    assert got["all"] == pytest.approx(expected, abs=3 * math.sqrt(expected * (1 - expected) / 200) + 0.01)
    assert got["targets"][0]["probability"] == got["all"]
    # sample by sample: the same seeded factors, each tube's angle from bending_angle with mu0 f
    f = opt.factors(200, np.random.default_rng(5))
    met = [f1 <= fi <= f2 for fi in f]
    assert got["all"] == pytest.approx(np.mean(met), abs=1e-12)


def test_targets_file_and_path_csv(tmp_path):
    (tmp_path / "tip.csv").write_text("pressure_kPa,tip_x_mm,tip_y_mm\n100,140,20\n200,120,50\n")
    f = tmp_path / "t.toml"
    f.write_text(
        """
path_csv = "tip.csv"
max_volume_ml = 6
objective = "min-volume"
materials = ["NR"]
[[angle]]
pressure_kPa = 150
angle_deg = 45
[[tip]]
pressure_kPa = 200
x_mm = 120
y_mm = 50
angle_deg = 70
[min_force]
force_N = 0.5
pressure_kPa = 200
[strength]
fraction = 0.5
elongation_at_break_pct = { NR = 500 }
[space]
segments = [1, 2]
wall_mm = [2, 3]
"""
    )
    t, rest = targets_from_toml(f)
    assert t.angles[0].angle_rad == pytest.approx(math.radians(45))
    assert t.tips[0].angle_rad == pytest.approx(math.radians(70)) and t.tips[0].x_m == pytest.approx(0.12)
    assert list(t.path.y_m) == pytest.approx([0.02, 0.05]) and t.force.force_N == 0.5
    assert t.elongation_at_break == {"NR": 5.0} and t.operating_pressure_Pa == 2e5
    targets, space = request_from_options(targets_file=f)
    assert [m.name for m in space.materials] == ["NR"] and space.segments == (1, 2)
    assert space.materials[0].elongation_at_break == 5.0 and space.wall_m == pytest.approx((2e-3, 3e-3))
    (tmp_path / "bad.csv").write_text("pressure_kPa,tip_x_mm,tip_y_mm\n100,140,20\n200,x,50\n")
    with pytest.raises(DataFormatError, match=r"bad.csv:3, column 'tip_x_mm'"):
        read_path_csv(tmp_path / "bad.csv")
    f.write_text("[[angel]]\npressure_kPa = 1\n")
    with pytest.raises(DataFormatError, match="unknown key"):
        targets_from_toml(f)


def test_segmented_tip_pose_is_scored():
    d = Design.from_segments(
        [Segment(0.05, 60, "extending"), Segment(0.1, 150, "bending")], r_out_m=0.0085, r_in_m=0.005, material="NR"
    )
    r = evaluate(d, 2e5)
    t = Targets(tips=[TipTarget(2e5, float(r.tip_x_m), float(r.tip_y_m), float(r.tip_theta_rad))])
    assert score(d, t).errors[0] == pytest.approx(0.0, abs=1e-9)


def test_cli_bad_input_is_one_line(capsys):
    from hea.cli import main

    assert main(["design", "inverse", "--target-angle-deg", "90,80", "--at-kPa", "300", "--out", "x.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--at-kPa" in err[0]
    assert main(["design", "inverse", "--target-angle-deg", "90", "--at-kPa", "300", "--out", "x.csv"]) == 2
    capsys.readouterr()
    base = ["design", "inverse", "--target-angle-deg", "90", "--at-kPa", "300", "--out", "x.json"]
    assert main(base + ["--force-angle-deg", "20"]) == 2  # an angle without a force
    assert main(base + ["--min-force-N", "1", "--force-angle-deg", "200"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("--force-angle-deg" in e for e in err)


def test_bench_fits_give_a_material_beside_the_library_one(tmp_path):
    from actuator_design.inverse.materials import fit_options

    f = tmp_path / "fits.json"
    rows = [
        {
            "material": "TPE",
            "kind": "force",
            "mu_Pa": 1.1e6,
            "mu_ci_low_Pa": 0.9e6,
            "mu_ci_high_Pa": 1.3e6,
            "rel_std_error": 0.1,
        },
        {
            "material": "TPE",
            "kind": "bending",
            "mu_Pa": 1.0e6,
            "mu_ci_low_Pa": 0.95e6,
            "mu_ci_high_Pa": 1.05e6,
            "rel_std_error": 0.02,
        },
        {"material": "NR", "kind": "force", "mu_Pa": None, "mu_ci_low_Pa": None, "mu_ci_high_Pa": None},
    ]
    f.write_text(json.dumps({"fits": rows}))
    (opt,) = fit_options(f)
    # the narrowest fit is taken; a group without a fitted mu is left out
    assert opt.name == "TPE (bench fit)" and opt.library_name == "TPE" and opt.mu0_Pa == 1.0e6
    assert (opt.mu_low_Pa, opt.mu_high_Pa, opt.spread) == (0.95e6, 1.05e6, "log-normal 95 %")
    space = Space((library_option("TPE"), opt))
    assert (
        space.design({"material": "TPE (bench fit)", "wall": 6, "r_in": 10, "length": 0.1, "turns_0": 50})[0].material
        == "TPE"
    )


def test_a_modulus_sample_scales_the_moduli_and_keeps_the_shape():
    from actuator_design.inverse.materials import scaled
    from elastomers.hyperelastic import Ogden

    m = scaled(Ogden(mu=[1e5, 2e3], alpha=[2.0, -1.5]), 1.5)
    assert m.to_dict()["params"] == {"mu1": 1.5e5, "alpha1": 2.0, "mu2": 3e3, "alpha2": -1.5}
    # a nominal stress at any stretch scales by the same factor (the law is linear in the moduli)
    base = Ogden(mu=[1e5, 2e3], alpha=[2.0, -1.5])
    assert m.nominal_stress(1.7, "uniaxial") == pytest.approx(1.5 * base.nominal_stress(1.7, "uniaxial"))
