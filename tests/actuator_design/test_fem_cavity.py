"""The FEM's cavity is closed: a regression test of the mesh and of the pressure load it carries.

A gap anywhere in the cavity (a cap rim whose nodes are not the wall's, a face left out of the pressure
boundary) would let the follower pressure push the tube as a whole: the load on a closed surface has zero
resultant. The half model's cavity is closed by two lids the pressure does not act on, the clamped base
section (x = 0) and the symmetry plane (z = 0), so the pressure's resultant on the bore and cap must equal
minus the pressure on those lids (hand-worked from the divergence theorem, ``sum p n dA = 0`` over a closed
surface):

- along y: zero (neither lid has a y normal), to round-off;
- along x: ``p A_base`` toward the cap, ``A_base`` the undeformed half bore section (the base is clamped);
- along z: ``p A_sym`` toward +z (the symmetry cut's outward normal is -z), ``A_sym`` the deformed cavity
  section in the plane z = 0 (shoelace over its outline).
"""

import numpy as np
import pytest

pytest.importorskip("felupe")

from actuator_design.fem import measures
from actuator_design.fem.mesh import boundary_faces, tube_mesh
from actuator_design.fem.simulate import simulate
from actuator_design.geometry import Design
from elastomers.hyperelastic import NeoHookean

P_TEST = 50e3


def _tube():
    return Design(material_model=NeoHookean(0.5e6), fiber_turns=240)


def _edges(faces):
    e = np.concatenate([faces[:, [k, (k + 1) % 4]] for k in range(4)])
    return np.sort(e, axis=1)


@pytest.mark.parametrize("resolution", ["tiny", "coarse"])
def test_cavity_surface_is_watertight_and_the_cap_rim_is_shared(resolution):
    tm = tube_mesh(_tube(), resolution)
    X = np.asarray(tm.mesh.points)
    # no two points coincide: the cap's rim nodes are the wall's own (a duplicated rim would be a crack)
    assert np.unique(np.round(X, 9), axis=0).shape[0] == X.shape[0]
    cells = np.asarray(tm.mesh.cells)[:, :8]
    cap_nodes = np.unique(cells[tm.cap_cells])
    wall_nodes = np.unique(cells[~tm.cap_cells])
    L = tm.mesh.points[:, 0][tm.layer].max()
    r = np.hypot(X[:, 1], X[:, 2])
    # the cap's face on the tube's end section from the bore (r = r_in, the cavity's rim) outward
    rim = cap_nodes[(np.abs(X[cap_nodes, 0] - L) < 1e-9) & (r[cap_nodes] >= 0.005 - 1e-9)]
    assert rim.size > 0 and np.isin(rim, wall_nodes).all()
    assert np.any(np.abs(r[rim] - 0.005) < 1e-9)  # the bore's rim itself is among them
    # every edge of the cavity's faces is shared by two of them, except on the two lids (x = 0, z = 0)
    edges, count = np.unique(_edges(tm.bore_faces), axis=0, return_counts=True)
    on_lid = np.all(np.abs(X[edges, 0]) < 1e-12, axis=1) | np.all(np.abs(X[edges, 2]) < 1e-12, axis=1)
    assert np.all(count[~on_lid] == 2)
    assert np.all(count[on_lid] == 1)
    # the cavity faces are exactly the mesh's boundary faces on the pressure mask (none left out)
    faces, _ = boundary_faces(X, cells)
    masked = faces[np.all(tm.bore_mask[faces], axis=1)]
    assert {tuple(sorted(f)) for f in masked} == {tuple(sorted(f)) for f in tm.bore_faces}


def _symmetry_section_area(tm, x):
    """Deformed area of the cavity's outline in z = 0 (shoelace), m^2."""
    X = np.asarray(tm.mesh.points)
    z0 = np.abs(X[:, 2]) < 1e-12
    outline = np.flatnonzero(z0 & tm.bore_mask)
    # order the outline by angle about its centroid in the undeformed configuration (a convex rectangle)
    c = X[outline, :2].mean(axis=0)
    order = np.argsort(np.arctan2(X[outline, 1] - c[1], (X[outline, 0] - c[0]) / 10.0))
    P = x[outline[order], :2]
    return 0.5 * abs(float(np.dot(P[:, 0], np.roll(P[:, 1], -1)) - np.dot(P[:, 1], np.roll(P[:, 0], -1))))


def test_pressure_resultant_on_the_deformed_cavity_balances_the_lids():
    r = simulate(_tube(), [0.0, 25e3, P_TEST], mesh="tiny", keep_model=True)
    fm = r.model
    assert r.angle_rad[-1] > np.radians(10)  # a real deformation, not the reference state
    fm.pressure.field.link(fm.field)
    f = fm.pressure.assemble.vector(field=fm.pressure.field)
    f = (f.toarray() if hasattr(f, "toarray") else np.asarray(f)).ravel().reshape(-1, 3)
    force = f.sum(axis=0) * (fm.pressure.assemble.multiplier or 1.0)
    tm = fm.tmesh
    X = np.asarray(tm.mesh.points)
    x = measures.positions(fm)
    scale = P_TEST * np.pi * 0.005**2  # the pressure on a bore section, N
    # the base lid: the half section's polygon, undeformed (clamped); the section's points in x = 0 on the bore
    base = np.flatnonzero((np.abs(X[:, 0]) < 1e-12) & tm.bore_mask)
    ang = np.arctan2(X[base, 2], X[base, 1])
    b = X[base[np.argsort(ang)]][:, 1:]
    a_base = 0.5 * abs(float(np.dot(b[:, 0], np.roll(b[:, 1], -1)) - np.dot(b[:, 1], np.roll(b[:, 0], -1))))
    a_sym = _symmetry_section_area(tm, x)
    # felupe's assembled load has the sign of an internal force (r = f_int - f_ext): its negative is the load
    load = -force
    assert abs(load[1]) < 1e-9 * scale
    assert load[0] == pytest.approx(P_TEST * a_base, rel=1e-9)
    assert abs(load[2]) == pytest.approx(P_TEST * a_sym, rel=1e-6)
