"""What the FEM reports, measured on the deformed mesh (positions ``x = X + u``, metres).

- Tip angle: rotation of the tube's end section x = L (where the cap starts) in the bending plane: the
  normal of the least-squares plane through its points (smallest singular vector), as an angle from +x
  toward +y, unwrapped past 180 deg by the layer's tangent (the summed turning of its chords).
- Tip position and centreline: of the strain-limiting layer, in the frame of ``design.json`` (origin at
  the layer's base, x along the straight tube, y toward the bending side), and of the tube's axis (the
  mid-point of the layer and the far side's outer line, same frame).
- Enclosed volume: the cavity's boundary (bore and cap inner face) triangulated, ``V = (1/6) sum
  x_0 . (x_1 x x_2)`` over triangles oriented out of the cavity (divergence theorem); the base plane and
  the symmetry plane pass through the origin and add nothing. Doubled for the half model. Reported as
  ``dV = V(p) - V(0)`` on the same mesh, so the polygonal section's chord error cancels.
- Wall stretch: axial stretch of the far side's outer line (mean over the active length, and the largest
  chord), the wall fibre that stretches most.
- Hoop stretch and bulge between turns: the out-of-plane coordinate z of the outer line at phi = 90 deg is
  the deformed local radius there (planar bending does not move points in z), so ``z / r_o`` is the
  hoop stretch along the tube. Bulge = the largest rise of the outer wall between two neighbouring ring
  rows above the mean of the two rows, as a fraction of r_o.
"""

from __future__ import annotations

import math

import numpy as np


def positions(fm, u=None):
    X = np.asarray(fm.tmesh.mesh.points)
    return X + (fm.field[0].values if u is None else u)


def tip_angle(fm, x) -> float:
    """End-section rotation (rad), unwrapped by the layer's tangent (module docstring)."""
    tm = fm.tmesh
    P = x[tm.end_face]
    if fm.half:  # the plane of the whole section: add the mirror image of the half (z = 0 points once)
        off = np.abs(np.asarray(tm.mesh.points)[tm.end_face, 2]) > 1e-12
        P = np.vstack([P, P[off] * np.array([1.0, 1.0, -1.0])])
    c = P - P.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    n = vt[-1]
    lay = x[tm.layer]
    t = np.diff(lay[:, :2], axis=0)
    turning = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
    ref = float(turning[-1])
    a = math.atan2(n[1], n[0])
    # the plane's normal has no sign: take the direction (a or a + pi, plus whole turns) nearest the layer's
    cands = np.array([a, a + math.pi]) + 2 * math.pi * np.round((ref - np.array([a, a + math.pi])) / (2 * math.pi))
    return float(cands[np.argmin(np.abs(cands - ref))])


def layer_frame(fm, x):
    """(s (m), layer xy (n, 2), axis xy (n, 2)) along the tube in the design.json tip frame."""
    tm = fm.tmesh
    ro = fm.design.r_out_m
    s = np.asarray(tm.mesh.points)[tm.layer, 0]
    lay = x[tm.layer][:, :2] - np.array([0.0, ro])
    far = x[tm.far_side][:, :2] - np.array([0.0, ro])
    n = min(len(lay), len(far))
    axis = 0.5 * (lay[:n] + far[:n])
    return s, lay, axis


def cavity_volume(fm, x) -> float:
    """Volume enclosed by the bore and the cap (m^3), full tube (module docstring)."""
    return _closed_volume(x, fm.tmesh.bore_faces) * (2.0 if fm.half else 1.0)


def outer_volume(fm, x) -> float:
    """Volume enclosed by the outer surface, base plane and symmetry plane (m^3), full tube."""
    return _closed_volume(x, fm.tmesh.outer_faces) * (2.0 if fm.half else 1.0)


def _closed_volume(x, faces) -> float:
    a, b, c, d = (x[faces[:, k]] for k in range(4))
    v = np.einsum("ij,ij->i", a, np.cross(b, c)) + np.einsum("ij,ij->i", a, np.cross(c, d))
    return float(v.sum() / 6.0)


def solid_volume(fm) -> float:
    """Deformed volume of the wall and cap, sum of det F dV (m^3), full tube."""
    v = 0.0
    for body in fm.solids:
        body.field.link(fm.field)
        F = body.field.extract()[0]
        J = np.linalg.det(np.moveaxis(F, (0, 1), (-2, -1)))
        v += float(np.sum(J * body.field.region.dV))
    return v * (2.0 if fm.half else 1.0)


def wall_stretch(fm, x):
    """(mean, largest chord) axial stretch of the far side's outer line (-)."""
    tm = fm.tmesh
    X = np.asarray(tm.mesh.points)[tm.far_side]
    P = x[tm.far_side]
    L0 = np.linalg.norm(np.diff(X, axis=0), axis=1)
    L1 = np.linalg.norm(np.diff(P, axis=0), axis=1)
    return float(L1.sum() / L0.sum()), float(np.max(L1 / L0))


def hoop_and_bulge(fm, x):
    """(mean hoop stretch, hoop stretch at the ring rows (mean), bulge between rows / r_o)."""
    tm = fm.tmesh
    ro = fm.design.r_out_m
    Xs = np.asarray(tm.mesh.points)[tm.side, 0]
    lam = x[tm.side, 2] / ro
    mean = float(np.trapezoid(lam, Xs) / (Xs[-1] - Xs[0]))
    if tm.ring_x.size == 0:
        return mean, None, None
    at_rows = np.interp(tm.ring_x, Xs, lam)
    bulge = 0.0
    for k in range(tm.ring_x.size - 1):
        m = (Xs > tm.ring_x[k]) & (Xs < tm.ring_x[k + 1])
        if m.any():
            bulge = max(bulge, float(np.max(lam[m]) - 0.5 * (at_rows[k] + at_rows[k + 1])))
    return mean, float(np.mean(at_rows)), bulge


def residual(fm) -> np.ndarray:
    """The assembled residual (internal minus external nodal force, N, half model if ``fm.half``) in the
    current state, one entry per dof: zero at free dofs in equilibrium, the supports' reactions negated."""
    r = 0.0
    for item in fm.items:
        item.field.link(fm.field)
        v = item.assemble.vector(field=item.field)
        m = item.assemble.multiplier
        r = r + (v.toarray().ravel() if hasattr(v, "toarray") else np.asarray(v).ravel()) * (1.0 if m is None else m)
    return r


def stop_reaction_N(fm) -> float:
    """Force the point stop exerts on the tip along -y (N), full tube: the blocked force."""
    # the residual is what the support must take: the stop's reaction is its negative
    return float(-residual(fm)[fm.stop_dof]) * (2.0 if fm.half else 1.0)


def stored_energy(fm) -> float:
    """Elastic energy stored in the wall, cap and fibers (J), full tube: the work the fluid has done.

    ``int [W_iso(F) + K/2 (J_bar - 1)^2] dV`` over the wall (the isochoric energy of the material model,
    the three-field body's volumetric energy on its element J_bar) plus ``EA/2 (l/L - 1)^2 L`` over the
    yarn chords. Needs the isochoric energy function (``umat.function``; felupe's neo-Hookean has it).
    """
    field = fm.field
    e = 0.0
    for body in fm.solids:
        body.field.link(field)
        F = body.field.extract()
        W = body.umat.function([F[0], None])[0]
        e += float(np.sum(W * body.field.region.dV))
        if hasattr(body, "bulk"):  # the three-field body keeps its volumetric energy on J_bar
            V = np.sum(body.field.region.dV, axis=0)
            e += float(np.sum(0.5 * body.bulk * (body.results.state.J - 1.0) ** 2 * V))
    X = np.asarray(fm.tmesh.mesh.points)
    x = X + field[0].values
    for item in fm.items:
        if not hasattr(item, "area"):  # the trusses
            continue
        c = np.asarray(item.field.region.mesh.cells)
        L0 = np.linalg.norm(X[c[:, 1]] - X[c[:, 0]], axis=1)
        L1 = np.linalg.norm(x[c[:, 1]] - x[c[:, 0]], axis=1)
        e += float(np.sum(0.5 * item.area * (L1 / L0 - 1.0) ** 2 * L0))
    return e * (2.0 if fm.half else 1.0)
