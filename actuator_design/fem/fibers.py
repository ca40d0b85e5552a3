"""The aramid fibers as felupe truss bodies: hoop rings at the turns and the axial strain-limiting layer.

Yarn (Technora T-240, the assumption of :mod:`actuator_design.geometry`): Young's modulus
``E_f = 70 GPa`` (Teijin), load-bearing area ``A = phi_pack pi d_f^2 / 4`` (packing 0.75, d_f = 0.45 mm:
A = 0.119 mm^2), so ``EA = 8.35 kN``. Linear elastic in the Biot strain, geometrically exact
(``felupe.TrussBody``: ``N = E A (l/L - 1)`` along the deformed chord, with the geometric stiffness
``N / l``).

- Hoop rings: chords between neighbouring outer-wall nodes of a ring row (the whole ring of the half
  model is in z >= 0, so every chord carries the full EA times the turns the row stands for). The hoop
  force of a turn at 200 kPa is about ``p r_i pitch`` = 0.7 N (strain 1e-4): the rings are stiff, and they
  bend freely (a yarn has no bending stiffness), so a section may ovalise but not grow in circumference.
- Strain-limiting layer: chords along the outer-wall line on the symmetry plane (phi = 0) over the
  bending segments' length (``TubeMesh.layer_fiber``; an extending segment has none); in the half model it
  carries half the yarn (EA/2), its mirror image the other half.
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.geometry import FIBER_MODULUS_PA, FIBER_PACKING


def yarn_axial_stiffness_N(fiber_diameter_m: float, modulus_Pa: float = FIBER_MODULUS_PA) -> float:
    """EA of one Technora yarn (N): ``E_f phi_pack pi d_f^2 / 4`` (module docstring)."""
    return modulus_Pa * FIBER_PACKING * math.pi * fiber_diameter_m**2 / 4.0


def ring_chords(tmesh, half=True):
    """(cells (n, 2), turns per chord (n,)) of all ring rows of a :class:`~actuator_design.fem.mesh.TubeMesh`."""
    cells, weight = [], []
    for _x, turns, idx in tmesh.rings:
        if idx.size < 2:
            continue
        pairs = np.column_stack([idx[:-1], idx[1:]])
        if not half:  # the full ring is closed
            pairs = np.vstack([pairs, [idx[-1], idx[0]]])
        cells.append(pairs)
        weight.append(np.full(len(pairs), turns))
    if not cells:
        return np.zeros((0, 2), int), np.zeros(0)
    return np.concatenate(cells), np.concatenate(weight)


def truss_bodies(tmesh, field, fiber_diameter_m, half=True, layer=True, modulus_Pa=FIBER_MODULUS_PA):
    """felupe ``TrussBody`` items for the rings and the layer, sharing the displacement of ``field``.

    ``modulus_Pa`` overrides the yarn's Young's modulus (the p/mu0 invariance test scales it with the wall).
    """
    import felupe as fem

    ea = yarn_axial_stiffness_N(fiber_diameter_m, modulus_Pa)
    items = []
    points = np.asarray(tmesh.mesh.points)
    cells, turns = ring_chords(tmesh, half)
    groups = []
    if len(cells):
        groups.append((cells, ea * turns))
    if layer and tmesh.layer.size >= 2 and (tmesh.layer_fiber is None or tmesh.layer_fiber.any()):
        lc = np.column_stack([tmesh.layer[:-1], tmesh.layer[1:]])
        if tmesh.layer_fiber is not None:
            lc = lc[tmesh.layer_fiber]
        groups.append((lc, np.full(len(lc), ea * (0.5 if half else 1.0))))
    for c, ea_cells in groups:
        m = fem.Mesh(points, c, "line")
        region = fem.RegionTruss(m)
        f = fem.FieldContainer([fem.Field(region, dim=3)])
        f.link(field)
        # felupe's truss: N = S(E11) * area with S = E (stretch - 1); E = 1 and area = EA carry the stiffness
        items.append(fem.TrussBody(fem.LinearElastic1D(E=1.0), f, area=ea_cells))
    return items
