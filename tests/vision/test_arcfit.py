"""Circle fits: exact on exact data, unbiased (hyper, geometric) where Kasa is biased, lines included."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vision.arcfit import geometric_fit, hyper_fit, kasa_fit


def arc(cx, cy, R, a0, span, n=50):
    t = np.linspace(a0, a0 + span, n)
    return cx + R * np.cos(t), cy + R * np.sin(t)


@pytest.mark.parametrize("fit", [kasa_fit, hyper_fit, geometric_fit])
def test_exact_circle(fit):
    x, y = arc(5.0, -3.0, 100.0, 0.2, 0.5)
    c = fit(x, y)
    assert 1 / c.curvature == pytest.approx(100.0, rel=1e-9)
    assert c.centre == pytest.approx((5.0, -3.0), abs=1e-7)
    assert c.rms < 1e-9


@pytest.mark.parametrize("fit", [hyper_fit, geometric_fit])
def test_straight_line_has_zero_curvature(fit):
    x = np.linspace(0, 100, 40)
    c = fit(x, 0.3 * x + 2)
    assert c.curvature < 1e-12
    assert c.centre is None or np.hypot(*c.centre) > 1e9
    assert c.rms < 1e-9


def test_kasa_bias_on_short_noisy_arc_and_hyper_without():
    # Chernov's classic case: 0.5 rad of a R = 100 circle, noise sigma = 1. Kasa roughly doubles the
    # curvature here; the hyper and geometric fits stay within a few per cent on average.
    rng = np.random.default_rng(1)
    x, y = arc(0.0, 0.0, 100.0, 0.0, 0.5, 60)
    k = {f.__name__: [] for f in (kasa_fit, hyper_fit, geometric_fit)}
    for _ in range(200):
        xn, yn = x + rng.normal(0, 1, x.size), y + rng.normal(0, 1, y.size)
        for f in (kasa_fit, hyper_fit, geometric_fit):
            k[f.__name__].append(f(xn, yn).curvature * 100.0)
    assert np.mean(k["kasa_fit"]) > 1.5
    assert np.mean(k["hyper_fit"]) == pytest.approx(1.0, abs=0.04)
    assert np.mean(k["geometric_fit"]) == pytest.approx(1.0, abs=0.04)


@settings(max_examples=40, deadline=None)
@given(
    cx=st.floats(-500, 500),
    cy=st.floats(-500, 500),
    R=st.floats(20, 5000),
    a0=st.floats(0, 6.2),
    span=st.floats(0.3, 3.1),
)
def test_geometric_fit_recovers_any_arc(cx, cy, R, a0, span):
    x, y = arc(cx, cy, R, a0, span, 30)
    c = geometric_fit(x, y)
    assert c.curvature * R == pytest.approx(1.0, rel=1e-6)
    d = c.distance(x, y)
    assert np.max(np.abs(d)) < 1e-6 * R
