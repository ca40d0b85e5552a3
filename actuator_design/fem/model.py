"""The finite-element model of one design: wall, fibers, pressure and supports, assembled as felupe items.

- Wall: ``felupe.SolidBodyNearlyIncompressible`` (three-field u, p, J_bar; :mod:`.material`) on
  trilinear hexahedra (:mod:`.mesh`), or on 20-node hexahedra with ``element="quadratic"`` (element-
  constant p and J_bar: Q2 serendipity / P0; ``perf/bench_fem_quadratic.py`` measures it).
- Cap: the same material law :data:`CAP_STIFFNESS` times stiffer, a second body on the cap's cells.
  **Assumption**: the paper's caps (a 1.5 mm VHB4910 tape over the commercial tubes, a 15 mm NR plug) held
  5 bar; a 1.5 mm disc of the wall's own elastomer over the 10 mm bore balloons unstably near
  p/mu0 = 0.5 in this FEM (PDMS at 250 kPa, measured), which would end every ramp at the cap, not at the
  tube. A stiff plug is the closure the experiments imply; it carries the pressure force to the end section.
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

#: cap modulus over the wall's (module docstring)
CAP_STIFFNESS = 100.0


@dataclass
class FemModel:
    design: object
    tmesh: object
    field: object
    solid: object
    pressure: object
    items: list
    solids: list  # the wall, and the cap if there is one (their element states are checkpointed together)
    blocked: bool
    half: bool
    model: object
    #: the supports as felupe Boundaries (with the stop when blocked), and without the stop (a blocked
    #: model's free stage before contact; the same supports otherwise)
    bounds: dict
    free_bounds: dict

    def set_pressure(self, p_Pa: float) -> None:
        self.pressure.update(float(p_Pa))

    def hold_stop(self) -> None:
        """Switch the stop on where the tip is now: it holds the tip point's current u_y."""
        self.bounds["stop"].value = float(self.field[0].values[self.tmesh.tip_point, 1])

    @property
    def stop_dof(self) -> int:
        """Global index of the held degree of freedom (u_y of the cap's end-face centre)."""
        return 3 * int(self.tmesh.tip_point) + 1


def build(
    design, mesh="default", half=True, blocked=False, model=None, fiber_modulus_Pa=None, element="linear"
) -> FemModel:
    """felupe items of ``design`` (module docstring); ``model`` overrides ``design.model()``,
    ``fiber_modulus_Pa`` the yarn's Young's modulus (default Technora's, :mod:`.fibers`); ``element``
    ``"quadratic"`` uses 20-node hexahedra (:func:`.mesh.quadratic`; the same three-field body, element-
    constant p and J_bar, 27 Gauss points) instead of trilinear ones (ignored when ``mesh`` is a built
    :class:`~.mesh.TubeMesh`, which knows its element)."""
    import felupe as fem

    model = design.model() if model is None else model
    tm = mesh if hasattr(mesh, "mesh") else tube_mesh(design, mesh, half=half, element=element)
    points = np.asarray(tm.mesh.points)
    cells = np.asarray(tm.mesh.cells)
    ctype = tm.mesh.cell_type
    if ctype == "hexahedron20":
        region, boundary = fem.RegionQuadraticHexahedron, fem.RegionQuadraticHexahedronBoundary
    else:
        region, boundary = fem.RegionHexahedron, fem.RegionHexahedronBoundary
    # the unknowns live on the whole mesh (felupe fixes points no cell of a field's region uses, so the
    # wall's and the cap's own regions only assemble their bodies, on fields linked to this one)
    field = fem.FieldContainer([fem.Field(region(tm.mesh), dim=3)])
    wall_field = fem.FieldContainer([fem.Field(region(fem.Mesh(points, cells[~tm.cap_cells], ctype)), dim=3)])
    wall_field.link(field)
    solid = fem.SolidBodyNearlyIncompressible(
        material.isochoric_umat(model), wall_field, bulk=material.bulk_modulus(model)
    )
    solids = [solid]
    if tm.cap_cells.any():
        cap_region = region(fem.Mesh(points, cells[tm.cap_cells], ctype))
        cap_field = fem.FieldContainer([fem.Field(cap_region, dim=3)])
        cap_field.link(field)
        # a stiff plug needs no incompressibility: a displacement-based neo-Hookean body (nu = 0.45)
        mu_cap = CAP_STIFFNESS * float(model.mu0)
        solids.append(fem.SolidBody(fem.NeoHooke(mu=mu_cap, bulk=10.0 * mu_cap), cap_field))
    rb = boundary(tm.mesh, mask=tm.bore_mask)
    fb = fem.FieldContainer([fem.Field(rb, dim=3)])
    fb.link(field)
    pressure = fem.SolidBodyPressure(fb, pressure=0.0)
    fk = {} if fiber_modulus_Pa is None else {"modulus_Pa": float(fiber_modulus_Pa)}
    items = [solid, pressure, *solids[1:], *fibers.truss_bodies(tm, field, design.fiber_diameter_m, half=half, **fk)]
    n = tm.n_points
    bounds = {"base": fem.Boundary(field[0], mask=np.isin(np.arange(n), tm.base))}
    if half:
        bounds["symmetry"] = fem.Boundary(field[0], mask=np.isin(np.arange(n), tm.symmetry), skip=(1, 1, 0))
    free_bounds = dict(bounds)
    if blocked:
        bounds["stop"] = fem.Boundary(field[0], mask=np.arange(n) == tm.tip_point, skip=(1, 0, 1))
    return FemModel(design, tm, field, solid, pressure, items, solids, blocked, half, model, bounds, free_bounds)
