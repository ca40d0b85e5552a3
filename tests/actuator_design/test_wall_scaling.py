"""The neo-Hookean shortcut of the wall law and the moment table (scaled from the unit modulus) equals the
direct integration: an equal-energy Mooney-Rivlin wall (C10 = mu/2, C01 = 0) is integrated directly."""

import numpy as np
import pytest

from actuator_design import bending, wall
from actuator_design.geometry import Design
from elastomers.hyperelastic import MooneyRivlin, NeoHookean


@pytest.mark.parametrize("mu", [0.42e6, 3.5e6])
def test_scaled_neo_hookean_law_equals_the_direct_integral(mu):
    lam = np.linspace(1.0, 2.5, 40)
    for lam2 in (1.0, 1.07):
        nh = wall.axial_stress(NeoHookean(mu), lam, np.full(lam.shape, lam2), 0.008, 0.005)
        mr = wall.axial_stress(MooneyRivlin(mu / 2, 0.0), lam, np.full(lam.shape, lam2), 0.008, 0.005)
        assert np.allclose(nh, mr, rtol=1e-10, atol=1e-6)
    # the small-strain slope of the held tube: mu (3 + rho^2)
    p = wall.axial_stress(NeoHookean(mu), np.array([1.0 + 1e-5]), np.array([1.0]), 0.008, 0.005)[0]
    assert p / 1e-5 == pytest.approx(mu * (3 + 1.6**2), rel=1e-3)


def test_scaled_moment_table_equals_the_direct_table():
    d = Design()
    nh = bending.moment_table(d, NeoHookean(0.5e6))
    mr = bending.moment_table(d, MooneyRivlin(0.25e6, 0.0))
    assert np.allclose(nh.core, mr.core, rtol=1e-10) and np.allclose(nh.skin, mr.skin, rtol=1e-10, atol=1e-12)
    assert np.array_equal(nh.n_valid, mr.n_valid)
    # and the bending angle through it
    a = bending.bending_angle(d, 200e3, NeoHookean(0.5e6))
    b = bending.bending_angle(d, 200e3, MooneyRivlin(0.25e6, 0.0))
    assert float(a) == pytest.approx(float(b), rel=1e-9)
