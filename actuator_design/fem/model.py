"""The finite-element model of one design: wall, fibers, pressure and supports, assembled as felupe items.

- Wall: ``felupe.SolidBodyNearlyIncompressible`` (three-field u, p, J_bar; :mod:`.material`) on
  trilinear hexahedra (:mod:`.mesh`).
- Fibers: ``felupe.TrussBody`` rings and layer (:mod:`.fibers`).
- Load: ``felupe.SolidBodyPressure`` on the bore and the cap's inner face, a follower load (it acts on the
  deformed surface, normal to it, and its load stiffness enters the tangent).
- Supports: the base section x = 0 clamped (all three displacements zero; the paper's tube is held at its
  port), ``u_z = 0`` on the symmetry plane z = 0 of the half model. For the blocked force, the cap's
  end-face centre is also held at ``u_y = 0`` (a point stop, free to rotate, as a load cell on the tip)
  and its reaction is the force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.fem import fibers, material
from actuator_design.fem.mesh import tube_mesh


@dataclass
class FemModel:
    design: object
    tmesh: object
    field: object
    solid: object
    pressure: object
    items: list
    dof0: np.ndarray
    dof1: np.ndarray
    blocked: bool
    half: bool
    model: object

    def set_pressure(self, p_Pa: float) -> None:
        self.pressure.update(float(p_Pa))

    @property
    def stop_dof(self) -> int:
        """Global index of the held degree of freedom (u_y of the cap's end-face centre)."""
        return 3 * int(self.tmesh.tip_point) + 1


def build(design, mesh="default", half=True, blocked=False, model=None) -> FemModel:
    """felupe items of ``design`` (module docstring); ``model`` overrides ``design.model()``."""
    import felupe as fem

    model = design.model() if model is None else model
    tm = mesh if hasattr(mesh, "mesh") else tube_mesh(design, mesh, half=half)
    region = fem.RegionHexahedron(tm.mesh)
    field = fem.FieldContainer([fem.Field(region, dim=3)])
    solid = fem.SolidBodyNearlyIncompressible(material.isochoric_umat(model), field, bulk=material.bulk_modulus(model))
    rb = fem.RegionHexahedronBoundary(tm.mesh, mask=tm.bore_mask)
    fb = fem.FieldContainer([fem.Field(rb, dim=3)])
    fb.link(field)
    pressure = fem.SolidBodyPressure(fb, pressure=0.0)
    items = [solid, pressure, *fibers.truss_bodies(tm, field, design.fiber_diameter_m, half=half)]
    n = tm.n_points
    bounds = {"base": fem.Boundary(field[0], mask=np.isin(np.arange(n), tm.base))}
    if half:
        bounds["symmetry"] = fem.Boundary(field[0], mask=np.isin(np.arange(n), tm.symmetry), skip=(1, 1, 0))
    if blocked:
        bounds["stop"] = fem.Boundary(field[0], mask=np.arange(n) == tm.tip_point, skip=(1, 0, 1))
    dof0, dof1 = fem.dof.partition(field, bounds)
    return FemModel(design, tm, field, solid, pressure, items, dof0, dof1, blocked, half, model)
