"""Hexahedral half-model mesh of the tube, its cap, and where the fibers sit.

Frame (as :mod:`actuator_design.meshes`): x along the straight tube's axis from the clamped base, y toward
the bending side, z out of the bending plane; metres. The strain-limiting fiber lies on the outer wall at
(x, r_o, 0). The bending plane z = 0 is a plane of mirror symmetry, so only z >= 0 is meshed (polar angle
phi from +y toward +z, 0..pi): half the elements of the full tube for the same answer (tested against the
full model).

Cross-section: ``n_r`` elements through the wall, ``n_phi`` around the half circumference. The cap (length
``design.cap_length_m``; a stiff plug in the model, :mod:`.model`) closes the bore at x = L: the bore disc is
felupe's O-grid ``felupe.mesh.Circle`` (two quarter sections), the wall annulus continues over the cap, both
extruded in x. Axial nodes are placed where the hoop turns are (:func:`ring_rows`), so every ring is a row of
nodes.

Hoop turns (:func:`ring_rows`): turn k of N sits at ``x_k = (k - 1/2) L / N`` (centred in its pitch).
When the pitch L/N is at least the mesh's axial size h, every turn is a discrete ring with
``ceil(pitch / h)`` elements between neighbours (ballooning between turns is resolved). **Dense-winding
limit**: when the pitch is below h, the turns are lumped onto uniformly spaced node rows (spacing
``L / round(L/h)``), each carrying the axial stiffness of the turns it stands for. This is exact as the
clear span between rows goes to zero against the shell decay length ``1/beta = (a^2 t^2 / (3 (1 -
nu^2)))^(1/4)`` (3.6 mm for the paper's tube): the linear bulge between rings scales as ``(beta h)^4`` (mean
growth ``~ (beta h)^4 / 720`` of the free shell's), below 1e-4 of it at h = 2 mm.

Segments (:class:`actuator_design.geometry.Segment`): each segment's rows are placed by :func:`ring_rows`
over its own length and turns, and every segment boundary is a node row (rows that fall on one boundary
from both sides are merged, their turns added). The strain-limiting layer's chords run only over the
bending segments (:attr:`TubeMesh.layer_fiber`); the layer line itself (the tip frame's reference line)
runs over the whole tube.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import InputError, ParameterError

#: mesh presets: (elements through the wall, around the half circumference, axial size h in m, cap layers)
PRESETS = {
    "tiny": (1, 8, 8e-3, 1),
    "coarse": (2, 8, 4e-3, 1),
    "default": (2, 12, 2e-3, 2),
    "fine": (3, 16, 1.5e-3, 3),
}


@dataclass
class TubeMesh:
    """The felupe mesh and the point sets the model needs (indices into ``mesh.points``)."""

    mesh: object  # felupe.Mesh, hexahedron cells
    base: np.ndarray  # points at x = 0 (clamped)
    symmetry: np.ndarray  # points at z = 0 (mirror plane)
    layer: np.ndarray  # outer-wall points on the symmetry plane, phi = 0, x in [0, L], sorted by x
    far_side: np.ndarray  # outer-wall points at phi = pi, x in [0, L], sorted by x
    side: np.ndarray  # outer-wall points at phi = pi/2, x in [0, L], sorted by x
    end_face: np.ndarray  # wall points at x = L (the tube's end section, where the cap starts)
    tip_point: int  # cap end-face centre (L + cap, 0, 0)
    bore_mask: np.ndarray  # bool per point: on the bore surface or the cap's inner face
    cap_cells: np.ndarray  # bool per cell: the cap (centroid beyond x = L)
    bore_faces: np.ndarray  # (n, 4) boundary quads of the cavity, normals pointing into the wall
    outer_faces: np.ndarray  # (n, 4) boundary quads of the outer surface (tube and cap), normals outward
    rings: list = field(default_factory=list)  # (x_m, turns represented, point indices around the ring)
    ring_x: np.ndarray = None  # axial positions of the ring rows (m)
    turns_per_row: np.ndarray = None
    lumped: bool = False  # True in the dense-winding limit
    resolution: str = "default"
    n_r: int = 2
    n_phi: int = 12
    h_m: float = 2e-3
    element: str = "linear"  # or "quadratic" (20-node hexahedra)
    #: per chord of ``layer`` (len(layer) - 1): True where the axial fibre runs (bending segments)
    layer_fiber: np.ndarray = None

    @property
    def n_points(self) -> int:
        return int(self.mesh.npoints)

    @property
    def n_cells(self) -> int:
        return int(self.mesh.ncells)


def _resolution(resolution):
    if isinstance(resolution, str):
        if resolution not in PRESETS:
            raise ParameterError("mesh", resolution, f"one of {', '.join(PRESETS)} or (n_r, n_phi, h_m, n_cap)")
        return PRESETS[resolution]
    try:
        n_r, n_phi, h, n_cap = resolution
    except (TypeError, ValueError):
        raise ParameterError("mesh", resolution, "a preset name or (n_r, n_phi, h_m, n_cap)") from None
    if int(n_phi) % 4 or int(n_phi) < 4 or int(n_r) < 1 or not (float(h) > 0) or int(n_cap) < 1:
        raise ParameterError("mesh", resolution, "n_r >= 1, n_phi a multiple of 4, h_m > 0, n_cap >= 1")
    return int(n_r), int(n_phi), float(h), int(n_cap)


def ring_rows(length_m, fiber_turns, h_m):
    """Axial node coordinates and the ring rows on them.

    Returns ``(x_nodes, ring_x, turns_per_row, lumped)``: all axial node coordinates from 0 to L
    (increasing), the positions of the rows that carry rings, how many turns each row stands for (they
    sum to N) and whether the dense-winding limit is used (module docstring).
    """
    L, N = float(length_m), int(fiber_turns)
    if N == 0:
        n = max(int(round(L / h_m)), 2)
        return np.linspace(0.0, L, n + 1), np.zeros(0), np.zeros(0), False
    pitch = L / N
    if pitch >= h_m:
        m = max(int(math.ceil(pitch / h_m - 1e-9)), 2)
        m_half = max(int(math.ceil(m / 2)), 1)
        ring_x = (np.arange(N) + 0.5) * pitch
        parts = [np.linspace(0.0, ring_x[0], m_half + 1)]
        for k in range(N - 1):
            parts.append(np.linspace(ring_x[k], ring_x[k + 1], m + 1)[1:])
        parts.append(np.linspace(ring_x[-1], L, m_half + 1)[1:])
        return np.concatenate(parts), ring_x, np.ones(N), False
    n = max(int(round(L / h_m)), 2)
    x = np.linspace(0.0, L, n + 1)
    # rows at the element mid-planes would leave nodes without a ring; the rows are the interior nodes
    # and both ends carry half a row's share (trapezoidal lumping of a uniform winding)
    w = np.ones(n + 1)
    w[0] = w[-1] = 0.5
    turns = N * w / w.sum()
    return x, x.copy(), turns, True


def segment_rows(design, h_m, quadratic=False):
    """:func:`ring_rows` over each of ``design.segments``, joined: ``(x_nodes, ring_x, turns_per_row,
    lumped)`` of the whole tube (module docstring). ``quadratic``: in a lumped segment the mid-side rows
    carry rings too, with Simpson's weights (consistent lumping of a uniform line load on a quadratic edge,
    1/6, 4/6, 1/6); a mid-side row left free would balloon like a tube with turns only every h."""
    xs, rx, rt, lumped, x0 = [np.zeros(1)], [], [], False, 0.0
    for seg in design.segments:
        x, ring_x, turns, lump = ring_rows(seg.length_m, seg.fiber_turns, h_m)
        if quadratic and lump:
            mid = 0.5 * (x[:-1] + x[1:])
            ring_x = np.sort(np.concatenate([x, mid]))
            w = np.full(ring_x.size, 2.0)
            w[1::2] = 4.0
            w[0] = w[-1] = 1.0
            turns = seg.fiber_turns * w / w.sum()
        xs.append(x[1:] + x0)
        rx.append(ring_x + x0)
        rt.append(turns)
        lumped = lumped or lump
        x0 += seg.length_m
    xs = np.concatenate(xs)
    xs[-1] = design.length_m
    ring_x, turns = np.concatenate(rx), np.concatenate(rt)
    if ring_x.size:
        # a row on a boundary between two lumped segments comes from both: one row with both shares
        key = np.round(ring_x, 12)
        u, inv = np.unique(key, return_inverse=True)
        ring_x = np.array([ring_x[inv == k][0] for k in range(u.size)])
        turns = np.bincount(inv, weights=turns)
    return xs, ring_x, turns, lumped


def _ring_section(r_in, r_out, n_r, n_phi, phi_max=math.pi):
    """2-D quads of the annulus sector 0 <= phi <= phi_max in the (y, z) plane (counter-clockwise)."""
    r = np.linspace(r_in, r_out, n_r + 1)
    phi = np.linspace(0.0, phi_max, n_phi + 1)
    R, P = np.meshgrid(r, phi, indexing="ij")  # (n_r+1, n_phi+1)
    pts = np.column_stack([(R * np.cos(P)).ravel(), (R * np.sin(P)).ravel()])
    idx = np.arange(pts.shape[0]).reshape(n_r + 1, n_phi + 1)
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[:-1, 1:].ravel()
    return pts, np.column_stack([a, b, c, d])


def annulus_mesh(r_in_m, r_out_m, n_r, n_phi, xs_m, phi_max=math.pi):
    """felupe hexahedral mesh of a tube sector: radii r_in..r_out (n_r elements), polar angle 0..phi_max
    from +y toward +z (n_phi elements), axial nodes ``xs_m``. Used for the exact inflation check."""
    import felupe as fem

    pts2, quads = _ring_section(r_in_m, r_out_m, n_r, n_phi, phi_max)
    pts, cells = _extrude(pts2, quads, np.asarray(xs_m, float))
    return fem.Mesh(pts, cells, "hexahedron")


def _extrude(pts2, quads, xs):
    """Hexahedra of a 2-D quad section extruded through the axial coordinates ``xs``."""
    n2 = pts2.shape[0]
    pts = np.concatenate([np.column_stack([np.full(n2, x), pts2]) for x in xs])
    cells = []
    for k in range(len(xs) - 1):
        lo, hi = k * n2, (k + 1) * n2
        cells.append(np.column_stack([quads + lo, quads + hi]))
    return pts, np.concatenate(cells)


def _disc_section(r_in, n_phi):
    """felupe's O-grid of the half bore disc (radius r_i), ``n_phi`` arc segments, in (y, z)."""
    import felupe as fem

    disc = fem.mesh.Circle(radius=r_in, centerpoint=(0.0, 0.0), n=n_phi // 4 + 1, sections=(0, 90))
    pts, quads = np.asarray(disc.points, float), np.asarray(disc.cells)
    # make every quad counter-clockwise in (y, z)
    a, b, d = pts[quads[:, 0]], pts[quads[:, 1]], pts[quads[:, 3]]
    cross = (b[:, 0] - a[:, 0]) * (d[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (d[:, 0] - a[:, 0])
    quads = np.where((cross < 0)[:, None], quads[:, ::-1], quads)
    return pts, quads


#: peak bytes a cell costs in a FEM run (tracemalloc over :func:`actuator_design.fem.simulate.simulate`):
#: per quadrature point (8 for a trilinear hexahedron, 27 for a 20-node one) the three-field solid keeps the
#: deformation gradient, the stress and the 81-term elasticity tensor (about 100 float64), and the cell's
#: stiffness block (24 x 24, or 60 x 60 values) is assembled with its row and column indices (3 numbers of
#: 8 B a value) and einsum's temporaries of the same size again; the banded factor of the natural ordering
#: adds a few kB a cell. Trilinear: 8 x 100 x 8 + 2 x 576 x 3 x 8 = 34 kB, measured 49-68 kB (72 to 2196
#: cells); 20-node: 27 x 100 x 8 + 2 x 3600 x 3 x 8 = 194 kB, measured 280 kB (the factor's band is wider)
CELL_BYTES = {"linear": 55e3, "quadratic": 280e3}
#: what a process's first FEM run allocates whatever its size (felupe's and tensortrax's caches), measured
#: about 30 MB; a later run in the same process reuses them
FEM_FIXED_BYTES = 32 * 2**20
#: most cells of one FEM mesh: a 0.9 m tube at the fine preset (a 2 m one has 64 000; the default tube
#: 2 200), where one load step takes minutes (:data:`CELL_STEP_SECONDS`)
MAX_FEM_CELLS = 30_000


def mesh_counts(design, resolution="default", element="linear") -> tuple[int, int]:
    """``(points, cells)`` :func:`tube_mesh` would make for ``design``, counted without building it: the
    section's nodes on every axial row (:func:`segment_rows`), the cap's rows with the bore disc, and for
    20-node elements a mid-side node on every edge (2.6 a corner node: three edges each, fewer on faces)."""
    n_r, n_phi, h, n_cap = _resolution(resolution)
    xs = segment_rows(design, h, quadratic=element == "quadratic")[0]
    n2, q2 = (n_r + 1) * (n_phi + 1), n_r * n_phi
    # the half bore disc's O-grid (felupe's Circle, two quarter sections): 3 (n_phi/4)^2 cells a quarter
    k = n_phi // 4
    disc_cells = 6 * k * k
    disc_points = (2 * k + 1) * (k + 1) + k * (k + 1) - (n_phi + 1)  # its rim is the wall's bore row
    cap = design.cap_length_m > 0
    points = xs.size * n2 + (n_cap * n2 + (n_cap + 1) * disc_points if cap else 0)
    cells = (xs.size - 1) * q2 + (n_cap * (q2 + disc_cells) if cap else 0)
    if element == "quadratic":
        points = round(points * 3.6)  # a corner node shares 3 edges, fewer on the faces: 3.55-3.77 counted
    return int(points), int(cells)


def fem_bytes(design, resolution="default", element="linear", n_states: int = 0) -> float:
    """Peak memory (bytes) of one FEM run of ``design``: ``FEM_FIXED_BYTES + cells x CELL_BYTES[element]``,
    plus ``n_states`` kept displacement fields (points x 3 float64 each, for the XDMF export); tested against
    tracemalloc's peak of small runs within a factor 2."""
    points, cells = mesh_counts(design, resolution, element)
    return FEM_FIXED_BYTES + cells * CELL_BYTES.get(element, CELL_BYTES["quadratic"]) + n_states * points * 24.0


#: seconds a cell costs a load step (the Newton iterations of one output pressure), trilinear: measured
#: 6-7 ms on 2 cores at load 3 (default tube, 2196 cells, 0 -> 50 kPa: 15 s besides 3 s of set-up); a
#: 20-node cell about 6 times that (perf/RESULTS.md, the quadratic elements)
CELL_STEP_SECONDS = {"linear": 6.5e-3, "quadratic": 40e-3}


def fem_seconds(design, resolution="default", element="linear", n_steps: int = 1) -> float:
    """About how long (s) ``n_steps`` load steps of ``design``'s FEM take: cells x :data:`CELL_STEP_SECONDS`
    a step (an order of magnitude for refusals; speed itself is measured in ``perf/``)."""
    return mesh_counts(design, resolution, element)[1] * CELL_STEP_SECONDS.get(element, 40e-3) * float(n_steps)


def check_fem_size(design, resolution, element, n_states: int, option: str, runs_at_once: int = 1) -> None:
    """Refuse a mesh of more than :data:`MAX_FEM_CELLS` cells, or FEM runs (``runs_at_once`` side by side,
    a sweep's workers) this machine cannot hold, before any is built; messages name ``option``."""
    from hea_core.sizes import check_fits, format_bytes

    points, cells = mesh_counts(design, resolution, element)
    need = fem_bytes(design, resolution, element, n_states) * runs_at_once
    what = f"a {element} mesh of {cells} cells ({points} points, preset {resolution})" + (
        f" in {runs_at_once} runs at once" if runs_at_once > 1 else ""
    )
    if cells > MAX_FEM_CELLS:
        raise InputError(f"{option}: {what}; at most {MAX_FEM_CELLS} cells (it would need about {format_bytes(need)})")
    check_fits(need, what, option)


#: the six faces of a VTK hexahedron, each counter-clockwise seen from outside the cell
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])


def boundary_faces(points, cells):
    """Quads on the boundary of a hexahedral mesh (faces used by one cell), normals pointing out of it.

    Returns ``(faces (n, 4), outward)``; ``outward`` is True where the node order's right-hand normal points
    away from the owning cell (all are, for positively oriented cells; checked against the cell centroid).
    """
    f = cells[:, HEX_FACES].reshape(-1, 4)
    key = np.sort(f, axis=1)
    _, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = count[inv.ravel()] == 1
    faces = f[once]
    owner = np.repeat(np.arange(len(cells)), 6)[once]
    P = points[faces]
    n = np.cross(P[:, 2] - P[:, 0], P[:, 3] - P[:, 1])
    out = np.einsum("ij,ij->i", n, P.mean(axis=1) - points[cells[owner]].mean(axis=1)) > 0
    faces = np.where(out[:, None], faces, faces[:, ::-1])
    return faces, out


def tube_mesh(design, resolution="default", half=True, element="linear") -> TubeMesh:
    """The hexahedral mesh of ``design`` (tube, cap) with its point sets (module docstring).

    Parameters
    ----------
    design : Design
    resolution : str or tuple
        ``"tiny"``, ``"coarse"``, ``"default"``, ``"fine"`` (:data:`PRESETS`) or ``(n_r, n_phi, h_m, n_cap)``.
    half : bool
        Mesh only z >= 0 (the default); False meshes the full tube (for the symmetry test).
    element : str
        ``"linear"`` (trilinear hexahedra, the default) or ``"quadratic"`` (20-node hexahedra on the same
        corners, :func:`quadratic`). The point sets then include the mid-side nodes, so a ring row's
        chords (:mod:`.fibers`) run through its corner and mid-side nodes, two chords an element edge;
        the cavity faces for the volume stay the corner quads (a faceted cavity, as for linear elements).
        In the dense-winding limit the mid-side node rows carry rings too (Simpson's weights).
    """
    import felupe as fem

    n_r, n_phi, h, n_cap = _resolution(resolution)
    L, ro, ri, c = design.length_m, design.r_out_m, design.r_in_m, float(design.cap_length_m)
    xs, ring_x, turns, lumped = segment_rows(design, h, quadratic=element == "quadratic")
    ring2, rq = _ring_section(ri, ro, n_r, n_phi)
    pts_t, cells_t = _extrude(ring2, rq, xs)
    parts = [(pts_t, cells_t)]
    if c > 0:
        disc2, dq = _disc_section(ri, n_phi)
        xc = L + np.linspace(0.0, c, n_cap + 1)
        parts.append(_extrude(ring2, rq, xc))
        parts.append(_extrude(disc2, dq, xc))
    if not half:
        parts = parts + [(p * np.array([1.0, 1.0, -1.0]), q[:, [0, 3, 2, 1, 4, 7, 6, 5]]) for p, q in parts]
    offset, P, C = 0, [], []
    for p, q in parts:
        P.append(p)
        C.append(q + offset)
        offset += p.shape[0]
    mesh = fem.Mesh(np.concatenate(P), np.concatenate(C), "hexahedron")
    mesh = mesh.merge_duplicate_points(decimals=9)
    mesh = mesh.sweep(decimals=9)  # drop points no cell uses (the O-grid's internal duplicates)
    if element == "quadratic":
        mesh = quadratic(mesh)
    elif element != "linear":
        raise ParameterError("element", element, "linear or quadratic")
    X = np.asarray(mesh.points)
    x, y, z = X[:, 0], X[:, 1], X[:, 2]
    r = np.hypot(y, z)
    tol = 1e-9 + 1e-6 * ro
    on_outer = np.abs(r - ro) < tol
    in_tube = x <= L + tol

    def line(phi):
        m = on_outer & in_tube & (np.abs(y - ro * math.cos(phi)) < tol) & (np.abs(z - ro * math.sin(phi)) < tol)
        i = np.flatnonzero(m)
        return i[np.argsort(x[i])]

    bore = ((np.abs(r - ri) < tol) & in_tube) | ((np.abs(x - L) < tol) & (r <= ri + tol))
    rings = []
    for xr, nt in zip(ring_x, turns):
        i = np.flatnonzero(on_outer & (np.abs(x - xr) < tol))
        ang = np.arctan2(z[i], y[i])
        rings.append((float(xr), float(nt), i[np.argsort(ang)]))
    tip = np.flatnonzero((np.abs(x - (L + c)) < tol) & (r < tol))
    layer = line(0.0)
    mids = 0.5 * (x[layer[:-1]] + x[layer[1:]])
    layer_fiber = np.zeros(mids.size, bool)
    x0 = 0.0
    for seg in design.segments:
        if seg.bending:
            layer_fiber |= (mids > x0) & (mids < x0 + seg.length_m)
        x0 += seg.length_m
    faces, outward = boundary_faces(X, np.asarray(mesh.cells)[:, :8])
    on_sym = np.all(np.abs(z[faces]) < tol, axis=1)
    on_base = np.all(np.abs(x[faces]) < tol, axis=1)
    is_bore = np.all(bore[faces], axis=1)
    return TubeMesh(
        mesh=mesh,
        base=np.flatnonzero(np.abs(x) < tol),
        symmetry=np.flatnonzero(np.abs(z) < tol),
        layer=layer,
        far_side=line(math.pi),
        side=line(math.pi / 2),
        end_face=np.flatnonzero((np.abs(x - L) < tol) & (r >= ri - tol)),
        tip_point=int(tip[0]) if tip.size else -1,
        bore_mask=bore,
        cap_cells=X[np.asarray(mesh.cells)[:, :8]].mean(axis=1)[:, 0] > L,
        bore_faces=faces[is_bore & ~on_sym & ~on_base][:, ::-1],
        outer_faces=faces[~is_bore & ~on_sym & ~on_base],
        rings=rings,
        ring_x=np.asarray(ring_x, float),
        turns_per_row=np.asarray(turns, float),
        lumped=lumped,
        resolution=resolution if isinstance(resolution, str) else "custom",
        n_r=n_r,
        n_phi=n_phi,
        h_m=h,
        element=element,
        layer_fiber=layer_fiber,
    )


#: VTK hexahedron20: the corner pair of each edge-midpoint node 8..19
HEX20_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]])


def quadratic(mesh):
    """The 20-node (serendipity) quadratic version of a trilinear hexahedral felupe mesh.

    Every edge gets its midpoint (``felupe.Mesh.add_midpoints_edges``); an edge whose two corners lie on
    the same circle about the x axis (a hoop edge of the wall, the bore or the outer surface) gets it on
    that circle, so the quadratic elements follow the tube's curved surfaces instead of the trilinear
    facets. The points are then renumbered along x (stable), which keeps the stiffness matrix banded for
    the natural-ordering solver of :mod:`.stepping` (felupe appends the midpoints after the corners).
    """
    import felupe as fem

    m = mesh.add_midpoints_edges()
    P = np.array(m.points, float)
    C = np.asarray(m.cells)
    a, b = C[:, HEX20_EDGES[:, 0]].ravel(), C[:, HEX20_EDGES[:, 1]].ravel()
    mid = C[:, 8:20].ravel()
    ra, rb = np.hypot(P[a, 1], P[a, 2]), np.hypot(P[b, 1], P[b, 2])
    # relative 1e-6: the tube mesh is merged at 1e-9 m, so equal radii agree to ~1e-9 m, not to round-off
    hoop = (np.abs(ra - rb) < 1e-6 * max(float(ra.max()), 1e-300)) & (ra > 0)
    mid, a, b, r = mid[hoop], a[hoop], b[hoop], ra[hoop]
    s = P[a, 1:] + P[b, 1:]  # the bisector of the two corners' directions
    n = np.linalg.norm(s, axis=1)
    ok = n > 1e-12 * r
    P[mid[ok], 1:] = s[ok] * (r[ok] / n[ok])[:, None]
    order = np.argsort(P[:, 0], kind="stable")
    new = np.empty_like(order)
    new[order] = np.arange(order.size)
    return fem.Mesh(P[order], new[C], "hexahedron20")
