"""FEM verification against the exact large-strain inflation of a neo-Hookean tube (plane strain), and the
absence of volumetric locking in the mixed formulation (the displacement-only element locks)."""

import math

import numpy as np
import pytest

fem = pytest.importorskip("felupe")

from actuator_design.fem import exact  # noqa: E402
from actuator_design.fem.inflation import bore_stretch_fem  # noqa: E402
from actuator_design.fem.mesh import annulus_mesh  # noqa: E402

RI, RO, MU = 5e-3, 8e-3, 0.5e6


def test_exact_solution_hand_case():
    assert exact.inflation_pressure(1.2, 5.0, 8.0, 1.0) == pytest.approx(0.182463, abs=2e-6)
    assert exact.bore_stretch(0.182463 * MU, RI, RO, MU) == pytest.approx(1.2, abs=1e-5)


def _inflate(mixed=True, pressures=(0.1, 0.2, 0.3, 0.4), n_r=8, n_phi=6):
    """Quarter tube, one element long, u_x = 0 everywhere (plane strain); bore stretch at each p/mu."""
    p = np.asarray(pressures) * MU
    return p, bore_stretch_fem(RI, RO, MU, p, n_r, n_phi, element="linear" if mixed else "displacement")


def test_mixed_hexahedra_match_exact_inflation_within_1_percent():
    p, la = _inflate(mixed=True)
    assert la[-1] > 1.5  # large strain: the bore grows by more than half
    p_exact = exact.inflation_pressure(la, RI, RO, MU)
    assert np.max(np.abs(p_exact / p - 1.0)) < 0.01


def test_displacement_only_hexahedra_lock_at_the_same_bulk_modulus():
    p, la = _inflate(mixed=False)
    p_exact = exact.inflation_pressure(la, RI, RO, MU)
    # locking: the tube is far too stiff (it needs much more pressure than the exact law for its stretch)
    assert np.min(p / p_exact) > 1.5


def test_quadratic_hexahedra_match_exact_inflation_within_1_percent():
    p = np.array([0.2, 0.4]) * MU
    la = bore_stretch_fem(RI, RO, MU, p, n_r=2, n_phi=3, element="quadratic")
    assert la[-1] > 1.5
    err = np.abs(exact.inflation_pressure(la, RI, RO, MU) / p - 1.0)
    assert np.max(err) < 0.005  # measured 0.16 % (perf/bench_fem_quadratic.py); trilinear 2 x 3: 2.8 %
    lin = bore_stretch_fem(RI, RO, MU, p, n_r=2, n_phi=3, element="linear")
    assert np.max(np.abs(exact.inflation_pressure(lin, RI, RO, MU) / p - 1.0)) > 5 * np.max(err)


def test_quadratic_mesh_puts_hoop_midpoints_on_the_circles():
    from actuator_design.fem.mesh import quadratic

    q = quadratic(annulus_mesh(RI, RO, 2, 3, [0.0, 1e-3], phi_max=math.pi / 2))
    assert q.cell_type == "hexahedron20" and q.cells.shape == (6, 20)
    r = np.hypot(q.points[:, 1], q.points[:, 2])
    on = np.linspace(RI, RO, 5)  # corner radii and the radial edges' midpoints
    assert np.all(np.min(np.abs(r[:, None] - np.array(on)[None, :]), axis=1) < 1e-12)
    assert np.all(np.diff(q.points[:, 0]) >= 0)  # numbered along x
    with pytest.raises(Exception, match="element"):
        bore_stretch_fem(RI, RO, MU, [0.1 * MU], element="cubic")
