"""The statistics the bench reports, each against a case worked by hand (and one coverage check over seeds).

- hysteresis loop area when unloading lies *below* loading (a negative loop, e.g. a drifting load cell):
  the sign and the trapezoid are the module's definition, worked by hand below;
- the fitted modulus's 95 % interval: with three repeats whose gains are exactly -e, 0, +e and no other
  noise, the cluster-robust standard error of ln mu has a closed form (worked in
  :func:`_expected_se`), so its half-width is ``t_{0.975, 2}`` times it;
- coverage: over many seeds of a stated noise model the interval holds the generating modulus about 95 %
  of the time (a self-consistency check of the interval, not a validation of the model).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import t as student_t

from bench.analysis import hysteresis
from bench.fit import fit_group, shore_mu
from bench.protocol import step_sequence

GEOM = {"length_m": 0.17, "r_out_m": 0.008, "r_in_m": 0.005}


def test_loop_area_is_negative_when_unloading_lies_below_loading():
    # loading F = 1, 2, 3, 4 N at 0.5, 1, 1.5, 2 bar; unloading 0.5 (1.5 bar), 1.25 (1 bar), 0.75 (0.5 bar)
    # gaps (unload - load) at 0.5, 1, 1.5 bar: -0.25, -0.75, -2.5 N
    df = step_sequence(0.5e5, 2.0e5, 0.5e5, repeats=1, samples_per_step=1)
    df["force_N"] = [1, 2, 3, 4, 0.5, 1.25, 0.75]
    h = hysteresis(df, "force_N")
    # trapezoid, 5e4 Pa spacing: 5e4 * ((-0.25 - 0.75)/2 + (-0.75 - 2.5)/2) = -1.0625e5 N Pa
    assert h["loop_area"] == pytest.approx(-1.0625e5)
    assert h["max_gap"] == pytest.approx(2.5) and h["max_gap_pressure_Pa"] == pytest.approx(1.5e5)


def _points(angles_by_repeat, pressures):
    rows = []
    for r, angles in enumerate(angles_by_repeat, start=1):
        for k, (p, a) in enumerate(zip(pressures, angles), start=1):
            rows.append(
                {
                    "test_id": "t1",
                    "repeat": r,
                    "step": k,
                    "direction": "load",
                    "pressure_Pa": p,
                    "angle_rad": a,
                    "material": "PDMS",
                    "fiber_turns": 240,
                    "contact_angle_rad": 0.0,
                    **GEOM,
                }
            )
    return pd.DataFrame(rows)


def _model(pressures, mu):
    from actuator_design.bending import bending_angle
    from actuator_design.geometry import Design
    from elastomers.hyperelastic import NeoHookean

    d = Design(material="PDMS", fiber_turns=240, **GEOM)
    return np.asarray(bending_angle(d, pressures, model=NeoHookean(mu)), float)


def _expected_se(f, n, e):
    """se(ln mu) for three repeats with gains -e, 0, +e on the model's angles ``f``, worked by hand.

    With ``x = ln mu`` and the model's local elasticity ``n_i = -d ln f_i / d x`` the Jacobian is
    ``J_i = -n_i f_i``; the gains are symmetric, so the fit returns the generating x and the residuals are
    ``r_i = -g f_i``. Per repeat ``S_g = sum J_i r_i = g sum n_i f_i^2``; over G = 3 repeats
    ``sum S_g^2 = 2 e^2 (sum n f^2)^2``, ``sum J^2 = 3 sum n^2 f^2``, and the cluster-robust variance
    ``G/(G-1) sum S_g^2 / (sum J^2)^2`` gives ``se = e sum(n f^2) / (sqrt(3) sum(n^2 f^2))``.
    """
    return e * float(np.sum(n * f**2)) / (math.sqrt(3.0) * float(np.sum(n**2 * f**2)))


@pytest.mark.parametrize("top_kPa", [5.0, 200.0])  # near-linear (theta ~ p/mu) and the large-angle range
def test_interval_half_width_hand_worked(top_kPa):
    mu = shore_mu("PDMS")
    p = np.linspace(top_kPa / 5, top_kPa, 5) * 1e3
    f = _model(p, mu)
    h = 1e-4
    n = -(np.log(_model(p, mu * math.exp(h))) - np.log(_model(p, mu * math.exp(-h)))) / (2 * h)
    e = 0.02
    fit = fit_group(_points([f * (1 - e), f, f * (1 + e)], p), "bending")
    assert fit.mu_Pa == pytest.approx(mu, rel=5e-4)
    se = _expected_se(f, n, e)
    assert fit.rel_se == pytest.approx(se, rel=2e-3)
    lo, hi = fit.ci_Pa
    assert math.log(hi / lo) / 2 == pytest.approx(float(student_t.ppf(0.975, 2)) * se, rel=2e-3)


def test_interval_covers_the_generating_modulus_over_seeds():
    # noise model (stated): each repeat's angles scaled by a gain 1 + N(0, 3 %), each plateau plus N(0, 5 mrad);
    # 3 repeats of 4 steps, 25-200 kPa; the generating mu is 1.3 x the Shore-A estimate
    mu = 1.3 * shore_mu("PDMS")
    p = np.array([50e3, 100e3, 150e3, 200e3])
    f = _model(p, mu)
    seeds = 60
    hits = 0
    for s in range(seeds):
        rng = np.random.default_rng(1000 + s)
        angles = [f * (1 + rng.normal(0, 0.03)) + rng.normal(0, 0.005, f.size) for _ in range(3)]
        lo, hi = fit_group(_points(angles, p), "bending").ci_Pa
        hits += lo <= mu <= hi
    # 95 % nominal: with 60 seeds fewer than 52 hits has probability below 3 % (binomial)
    assert hits >= 52
