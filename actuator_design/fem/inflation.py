"""The FEM of the exact inflation case (:mod:`.exact`): a quarter of a plane-strain neo-Hookean tube.

One element long in x with ``u_x = 0`` everywhere (plane strain), symmetry on y = 0 and z = 0, follower
pressure on the bore. :func:`bore_stretch_fem` returns the mean bore stretch at each pressure for the
element types of the tube's FEM:

- ``"linear"``: trilinear hexahedra, felupe's three-field body with element-constant p and J_bar
  (Q1/P0, the tube's default, :mod:`.model`);
- ``"quadratic"``: 20-node serendipity hexahedra (:func:`.mesh.quadratic`, midpoints on the circles),
  the same three-field body with element-constant p and J_bar (Q2s/P0, 27 Gauss points);
- ``"displacement"``: trilinear hexahedra without the mixed formulation (locks at K = 5000 mu).

The check is the exact pressure at the measured stretch (:func:`.exact.inflation_pressure`), so the error
is a pressure error at equal deformation; ``perf/bench_fem_quadratic.py`` measures it against CPU time.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.fem import material
from actuator_design.fem.mesh import annulus_mesh, quadratic
from actuator_design.fem.stepping import ramp
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import ParameterError

ELEMENTS = ("linear", "quadratic", "displacement")


def bore_stretch_fem(r_in_m, r_out_m, mu_Pa, pressures_Pa, n_r=8, n_phi=6, element="linear", tol=1e-9):
    """Mean bore stretch (a/A) of the FEM quarter tube at each pressure (increasing, > 0).

    Parameters
    ----------
    r_in_m, r_out_m : float
        Reference radii (m).
    mu_Pa : float
        Shear modulus of the neo-Hookean wall (Pa); K = :data:`.material.BULK_RATIO` mu.
    n_r, n_phi : int
        Elements through the wall and around the quarter circumference.
    element : str
        One of :data:`ELEMENTS` (module docstring).
    """
    import felupe as fem

    if element not in ELEMENTS:
        raise ParameterError("element", element, f"one of {', '.join(ELEMENTS)}")
    mesh = annulus_mesh(r_in_m, r_out_m, n_r, n_phi, [0.0, 0.5e-3], phi_max=math.pi / 2)
    if element == "quadratic":
        mesh = quadratic(mesh)
        region = fem.RegionQuadraticHexahedron(mesh)
    else:
        region = fem.RegionHexahedron(mesh)
    field = fem.FieldContainer([fem.Field(region, dim=3)])
    model = NeoHookean(mu_Pa)
    K = material.bulk_modulus(model)
    if element == "displacement":
        solid = fem.SolidBody(fem.NeoHooke(mu=mu_Pa, bulk=K), field)
    else:
        solid = fem.SolidBodyNearlyIncompressible(material.isochoric_umat(model), field, K)
    X = np.asarray(mesh.points)
    r = np.hypot(X[:, 1], X[:, 2])
    bore = np.abs(r - r_in_m) < 1e-9
    boundary = fem.RegionQuadraticHexahedronBoundary if element == "quadratic" else fem.RegionHexahedronBoundary
    fb = fem.FieldContainer([fem.Field(boundary(mesh, mask=bore), dim=3)])
    fb.link(field)
    load = fem.SolidBodyPressure(fb, pressure=0.0)
    bounds = {
        "plane": fem.Boundary(field[0], fx=lambda x: x == x, skip=(0, 1, 1)),
        "y0": fem.Boundary(field[0], mask=np.abs(X[:, 1]) < 1e-12, skip=(1, 0, 1)),
        "z0": fem.Boundary(field[0], mask=np.abs(X[:, 2]) < 1e-12, skip=(1, 1, 0)),
    }
    out = []

    def record(p, f, _):
        x = X + field[0].values
        out.append(float(np.mean(np.hypot(x[bore, 1], x[bore, 2]))) / r_in_m)

    ramp([solid, load], field, load, np.asarray(pressures_Pa, float), bounds, record, tol=tol)
    return np.asarray(out)
