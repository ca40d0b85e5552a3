"""The neo-Hookean wall law in closed form (actuator_design.wall.neo_hookean_stress) equals the quadrature
of the same energy: an equal-energy Mooney-Rivlin wall (C10 = mu/2, C01 = 0) goes through the general path
(Gauss-Legendre over the wall, a central difference of the energy, a table in lambda)."""

import numpy as np
import pytest

from actuator_design import bending, wall
from actuator_design.geometry import Design
from elastomers.hyperelastic import MooneyRivlin, NeoHookean


@pytest.mark.parametrize("mu", [0.42e6, 3.5e6])
def test_closed_form_neo_hookean_law_equals_the_quadrature(mu):
    # on the table's own stretches the general path is quadrature and difference alone (1e-7 or better)
    on_grid = (1.0 + wall.LAM_SPAN * np.linspace(0.0, 1.0, wall.N_GRID) ** 2)[::61]
    between = np.linspace(1.0, 2.5, 40)  # between them it interpolates linearly (2e-6)
    for lam, rtol in ((on_grid, 1e-8), (between, 3e-6)):
        for lam2 in (1.0, 1.07, 1.3):
            nh = wall.axial_stress(NeoHookean(mu), lam, np.full(lam.shape, lam2), 0.008, 0.005)
            mr = wall.axial_stress(MooneyRivlin(mu / 2, 0.0), lam, np.full(lam.shape, lam2), 0.008, 0.005)
            np.testing.assert_allclose(nh, mr, rtol=rtol, atol=mu * 1e-9)
    # the small-strain slope of the held tube: mu (3 + rho^2)
    p = wall.axial_stress(NeoHookean(mu), np.array([1.0 + 1e-6]), np.array([1.0]), 0.008, 0.005)[0]
    assert p / 1e-6 == pytest.approx(mu * (3 + 1.6**2), rel=1e-5)
    # unstrained: no stress; beyond the tabulated range of the other models: NaN, as theirs
    assert wall.axial_stress(NeoHookean(mu), 1.0, 1.0, 0.008, 0.005) == 0.0
    assert np.isnan(wall.axial_stress(NeoHookean(mu), 1.0 + wall.LAM_SPAN + 0.1, 1.0, 0.008, 0.005))


def test_neo_hookean_moment_table_equals_the_quadratures():
    d = Design()
    nh = bending.moment_table(d, NeoHookean(0.5e6))
    mr = bending.moment_table(d, MooneyRivlin(0.25e6, 0.0))
    assert np.allclose(nh.core, mr.core, rtol=3e-6) and np.allclose(nh.skin, mr.skin, rtol=3e-6, atol=1e-12)
    assert np.array_equal(nh.n_valid, mr.n_valid)
    # and the bending angle through it
    a = bending.bending_angle(d, 200e3, NeoHookean(0.5e6))
    b = bending.bending_angle(d, 200e3, MooneyRivlin(0.25e6, 0.0))
    assert float(a) == pytest.approx(float(b), rel=3e-6)
