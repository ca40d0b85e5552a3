"""Cross-check against an independent implementation: felupe's Ogden (Abaqus convention, automatic
differentiation). Skipped where felupe is not installed."""

from __future__ import annotations

import numpy as np
import pytest

from elastomers.hyperelastic import Ogden

felupe = pytest.importorskip("felupe")
pytest.importorskip("tensortrax")


def test_ogden_stresses_match_felupe():
    ours = Ogden(mu=[0.63e6, 0.0012e6, -0.01e6], alpha=[1.3, 5.0, -2.0])
    muA, alpha = ours.to_abaqus()
    umat = felupe.Hyperelastic(felupe.ogden, mu=list(muA), alpha=list(alpha))
    lam = np.array([1.1, 1.5, 2.0, 3.0, 4.5])
    # felupe evaluates its stresses through automatic differentiation of W(C) with det(C)^(-1/3) and
    # eigenvalues; it agrees with the closed form to 8e-5 at equibiaxial stretch 4.5 (l3 = 0.05), ~1e-8 elsewhere
    view = felupe.ViewMaterialIncompressible(umat, ux=lam, ps=lam, bx=lam)
    np.testing.assert_allclose(view.uniaxial()[1], ours.nominal_stress(lam, "uniaxial"), rtol=2e-4)
    np.testing.assert_allclose(view.planar()[1], ours.nominal_stress(lam, "planar"), rtol=2e-4)
    np.testing.assert_allclose(view.biaxial()[1], ours.nominal_stress(lam, "equibiaxial"), rtol=2e-4)
