"""Triangle meshes (trimesh) of the actuator, its fibers, its bent shape and a two-part casting mould.

Frame: x along the straight tube's axis from its base, y toward the bending side, z out of the bending
plane (right-handed); units metres in memory. The strain-limiting fiber lies on the outer wall at y = +r_o
(the inside of the bend); the base frame of :mod:`actuator_design.kinematics` has its origin at the layer's
base point (0, r_o, 0) of this frame.

Files (:func:`export`): STL, OBJ and PLY are written in **millimetres**, the unit slicers and CAD assume for
these unit-less formats (a file in metres prints 1000x too small), and say so in their header; GLB stays in
metres, the unit glTF 2.0 prescribes.

Segments (:class:`actuator_design.geometry.Segment`): the hoop yarn is one helix per segment with its own
pitch, the strain-limiting fiber runs over the bending segments only, and :func:`segment_shape` gives the
bent shape of a segmented tube (piecewise constant curvature plus extension, from
:func:`actuator_design.evaluate.evaluate`) for :func:`bend`. The wall and the mould are the same for any
segments (one section over the whole length).

Parts (each a closed, consistently wound surface, built here from structured grids; no boolean engine):

- :func:`tube_mesh`: the wall solid: outer cylinder r_o over L plus the cap, bore r_i over L (blind, open at
  the base port), base annulus, bore end, cap end.
- :func:`bore_mesh`: the bore as a closed cylinder (the fluid).
- :func:`helix_mesh`: the N hoop turns, a circle of diameter d_f swept along the helix of radius
  r_o + d_f/2 and pitch L/N; :func:`layer_mesh`: the strain-limiting fiber along the outer wall.
- :func:`bend`: the bent configuration: every point at axial position s and distance d = r_o - y from the
  layer goes to ``P(s) + d n(s)`` on the layer's centreline (constant curvature or an elastica shape),
  ``n = (sin phi, -cos phi)``; the wall thins radially, ``r' = sqrt(r_i^2 + (r^2 - r_i^2)/lambda_1)``
  with ``lambda_1 = 1 + kappa d``, so each wall element keeps its volume (incompressible); the cap moves
  rigidly with the tip.
- :func:`mould_meshes`: two half-shells split on the bending plane z = 0, each a block with a half-cylinder
  cavity of radius r_o over L (open at both ends; the paper's caps are made separately), and a core rod of
  radius r_i extending ``margin`` beyond both ends.

Checks (:func:`check_meshes`): watertight, bore volume = pi r_i^2 L within 1 %, bent wall volume equal
to the straight one within 1 %.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hea_core.errors import InputError

SIDES = 96
AXIAL_PER_M = 1000  # axial rings per metre of tube (1 mm): bent faces stay close to the arc
#: points of the hoop yarn's helix per turn, and sides of its swept circle (:func:`helix_mesh`)
HELIX_PER_TURN, HELIX_SIDES = 24, 8
#: sides of the strain-limiting fiber's swept circle (:func:`layer_mesh`)
LAYER_SIDES = 12
#: peak bytes a vertex of the parts costs in ``hea design mesh`` (build, bend, check, export, read back). A
#: vertex and its two triangles are 72 B (3 float64, 2 x 3 int64); about 25 such copies are alive at the
#: peak: the parts straight, bent and scaled for export (3), trimesh's caches of each (face normals, sorted
#: and unique edges: about 6), and the file read back, whose STL stores each triangle's three corners apart
#: (3 copies) before trimesh merges them (the merge's keys and sort: about 13). tracemalloc measured 1770 B
#: a vertex at 0.44 million vertices (PDMS, 2000 turns, bent)
VERTEX_BYTES = 25 * 72

#: most vertices of one ``hea design mesh``: a 1 m tube of 10 000 turns (the paper's tube has 0.1 million)
MAX_VERTICES = 2.5e6


def check_mesh_size(design, option: str) -> None:
    """Refuse meshes of more than :data:`MAX_VERTICES`, or more than this machine can hold, before any is
    built; the message names ``option`` and what the meshes would need."""
    from hea_core.sizes import check_fits, format_bytes

    n = mesh_vertices(design.length_m, sum(sg.fiber_turns for sg in design.segments), design.cap_length_m)
    need = n * VERTEX_BYTES
    what = f"the meshes of a {design.length_m * 1e3:g} mm tube with {design.fiber_turns} turns ({n:.3g} vertices)"
    if n > MAX_VERTICES:
        raise InputError(
            f"{option}: {what}; at most {MAX_VERTICES:.3g} vertices (they would need about {format_bytes(need)})"
        )
    check_fits(need, what, option)


def mesh_vertices(length_m: float, fiber_turns: float, cap_length_m: float = 0.0) -> float:
    """Vertices of the parts of a tube of ``length_m`` with ``fiber_turns`` (counted as the builders
    below make them: rings of :data:`SIDES` every 1/:data:`AXIAL_PER_M`, the helix's
    :data:`HELIX_PER_TURN` x :data:`HELIX_SIDES` a turn, the layer's and the bore's rings). A float: the
    count of a refused request (1e9 turns) need not fit an integer array."""
    rings = max(round(length_m * AXIAL_PER_M), 8) + 1
    cap_rings = math.ceil(cap_length_m * AXIAL_PER_M) if cap_length_m > 0 else 0
    tube = (2 * rings + cap_rings) * SIDES + 2
    bore = rings * SIDES + 2
    layer = rings * LAYER_SIDES + 2
    helix = (float(fiber_turns) * HELIX_PER_TURN + 1) * HELIX_SIDES + 2 if fiber_turns else 0.0
    return float(tube + bore + layer + helix)


def mesh_bytes(length_m: float, fiber_turns: float, cap_length_m: float = 0.0) -> float:
    """Peak memory (bytes) of ``hea design mesh`` for such a tube: :func:`mesh_vertices` x
    :data:`VERTEX_BYTES` (tested against tracemalloc's peak of a small tube within a factor 2)."""
    return mesh_vertices(length_m, fiber_turns, cap_length_m) * VERTEX_BYTES


def design_mesh_bytes(design) -> float:
    """:func:`mesh_bytes` of a :class:`~actuator_design.geometry.Design` (its segments' turns summed)."""
    return mesh_bytes(design.length_m, sum(sg.fiber_turns for sg in design.segments), design.cap_length_m)


def _trimesh(vertices, faces):
    import trimesh

    return trimesh.Trimesh(vertices=vertices, faces=faces, process=True, validate=False)


def _strip(a0, b0, n, closed=True):
    """Triangles joining ring a (start a0) to ring b (start b0), n vertices each, wound a->a+1->b."""
    i = np.arange(n if closed else n - 1)
    j = (i + 1) % n if closed else i + 1
    t1 = np.stack([a0 + i, a0 + j, b0 + i], axis=1)
    t2 = np.stack([a0 + j, b0 + j, b0 + i], axis=1)
    return np.concatenate([t1, t2])


def _fan(centre, r0, n, reverse=False):
    i = np.arange(n)
    j = (i + 1) % n
    f = np.stack([np.full(n, centre), r0 + i, r0 + j], axis=1)
    return f[:, [0, 2, 1]] if reverse else f


def _rings(xs, radius, n):
    a = 2.0 * np.pi * np.arange(n) / n
    X = np.repeat(xs, n)
    Y = np.tile(radius * np.cos(a), xs.size)
    Z = np.tile(radius * np.sin(a), xs.size)
    return np.stack([X, Y, Z], axis=1)


def tube_mesh(design, sides: int = SIDES):
    """The wall solid with its cap and blind bore (trimesh.Trimesh)."""
    L, c = design.length_m, design.cap_length_m
    ka = max(int(round(L * AXIAL_PER_M)), 8)
    xs = np.linspace(0.0, L, ka + 1)
    kc = max(int(math.ceil(c * AXIAL_PER_M)), 1) if c > 0 else 0
    xc = np.linspace(L, L + c, kc + 1)[1:] if kc else np.empty(0)
    n = sides
    outer = _rings(np.concatenate([xs, xc]), design.r_out_m, n)
    inner = _rings(xs, design.r_in_m, n)
    no = outer.shape[0] // n
    io = outer.shape[0]
    v = np.concatenate([outer, inner, [[L, 0.0, 0.0], [L + c, 0.0, 0.0]]])
    c_bore, c_cap = v.shape[0] - 2, v.shape[0] - 1
    faces = [_strip(k * n, (k + 1) * n, n) for k in range(no - 1)]
    faces += [_strip(io + (k + 1) * n, io + k * n, n) for k in range(ka)]  # bore wall faces the bore
    faces.append(_annulus(io, 0, n))  # base annulus, facing -x
    if c > 0:
        faces.append(_fan(c_bore, io + ka * n, n, reverse=True))  # bore end, facing into the bore (-x)
        faces.append(_fan(c_cap, (no - 1) * n, n))  # cap end, facing +x
    else:  # no cap: the bore runs through; close the tip wall with an annulus facing +x
        faces.append(_annulus(io + ka * n, (no - 1) * n, n)[:, [0, 2, 1]])
    return _trimesh(v, np.concatenate(faces))


def _annulus(inner0, outer0, n):
    """Base annulus between an inner and an outer ring, facing -x."""
    i = np.arange(n)
    j = (i + 1) % n
    t1 = np.stack([inner0 + i, inner0 + j, outer0 + i], axis=1)
    t2 = np.stack([inner0 + j, outer0 + j, outer0 + i], axis=1)
    return np.concatenate([t1, t2])


def _closed_tube(points, radius, sides):
    """A circle of ``radius`` swept along a polyline ``points`` (k, 3), ends capped (watertight)."""
    p = np.asarray(points, float)
    t = np.gradient(p, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    ref = np.array([0.0, 0.0, 1.0]) if abs(t[0, 2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    n1 = np.empty_like(p)
    v = ref - ref.dot(t[0]) * t[0]
    n1[0] = v / np.linalg.norm(v)
    for k in range(1, len(p)):  # parallel transport: no twist of the rings along the path
        v = n1[k - 1] - n1[k - 1].dot(t[k]) * t[k]
        n1[k] = v / np.linalg.norm(v)
    n2 = np.cross(t, n1)
    a = 2.0 * np.pi * np.arange(sides) / sides
    ring = (
        radius * (np.cos(a)[None, :, None] * n1[:, None, :] + np.sin(a)[None, :, None] * n2[:, None, :]) + p[:, None, :]
    ).reshape(-1, 3)
    k = len(p)
    verts = np.concatenate([ring, p[[0, -1]]])
    faces = [_strip(i * sides, (i + 1) * sides, sides) for i in range(k - 1)]
    faces.append(_fan(k * sides, 0, sides, reverse=True))
    faces.append(_fan(k * sides + 1, (k - 1) * sides, sides))
    # (n1, n2, t) is right-handed, so the strips face outward and the end fans face -t and +t
    return _trimesh(verts, np.concatenate(faces))


def _spans(design, bending=None):
    """(x0, x1, turns) of the segments (only the bending ones, or only the extending, when asked), with
    neighbouring bending segments joined when ``bending`` is True (the fiber runs on)."""
    out, x0 = [], 0.0
    for seg in design.segments:
        x1 = x0 + seg.length_m
        if bending is None or seg.bending == bending:
            if bending and out and abs(out[-1][1] - x0) < 1e-12:
                out[-1] = (out[-1][0], x1, out[-1][2] + seg.fiber_turns)
            else:
                out.append((x0, x1, seg.fiber_turns))
        x0 = x1
    return out


def _joined(meshes):
    import trimesh

    meshes = [m for m in meshes if m is not None]
    if not meshes:
        return None
    return meshes[0] if len(meshes) == 1 else trimesh.util.concatenate(meshes)


def helix_mesh(design, per_turn: int = HELIX_PER_TURN, sides: int = HELIX_SIDES):
    """The hoop turns as swept yarns, one helix per segment with turns (trimesh.Trimesh), or None for none."""
    r = design.r_out_m + design.fiber_diameter_m / 2.0
    df = design.fiber_diameter_m
    parts = []
    for x0, x1, n in _spans(design):
        if n == 0:
            continue
        u = np.linspace(0.0, 1.0, n * per_turn + 1)
        ang = 2.0 * np.pi * n * u
        x = x0 + df / 2.0 + u * (x1 - x0 - df)
        pts = np.stack([x, r * np.cos(ang), r * np.sin(ang)], axis=1)
        parts.append(_closed_tube(pts, df / 2.0 * 0.98, sides))
    return _joined(parts)


def layer_mesh(design, sides: int = LAYER_SIDES):
    """The strain-limiting fiber along the outer wall at y = +r_o over the bending segments (trimesh.Trimesh),
    or None for a tube without one."""
    parts = []
    for x0, x1, _n in _spans(design, bending=True):
        k = max(int(round((x1 - x0) * AXIAL_PER_M)), 8)
        x = np.linspace(x0, x1, k + 1)
        y = np.full_like(x, design.r_out_m + design.fiber_diameter_m / 2.0)
        parts.append(_closed_tube(np.stack([x, y, np.zeros_like(x)], axis=1), design.fiber_diameter_m / 2.0, sides))
    return _joined(parts)


def bore_mesh(design, sides: int = SIDES):
    """The bore (fluid) as a closed cylinder r_i x L (trimesh.Trimesh)."""
    k = max(int(round(design.length_m * AXIAL_PER_M)), 8)
    x = np.linspace(0.0, design.length_m, k + 1)
    return _closed_tube(np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1), design.r_in_m, sides)


def _centreline_arc(theta, L, n=2001):
    s = np.linspace(0.0, L, n)
    kap = theta / L
    phi = kap * s
    if abs(theta) < 1e-9:
        x, y = s, np.zeros_like(s)
    else:
        x, y = np.sin(phi) / kap, (1.0 - np.cos(phi)) / kap
    return s, x, y, phi, np.full_like(s, kap)


class SegmentShape:
    """The layer line of a segmented tube at one pressure, on the reference coordinate s (0..L): current
    position (x, y), tangent angle phi, curvature kappa (1/m of current length) and axial stretch of the
    line; the duck type of :class:`actuator_design.elastica.Shape` that :func:`bend` reads."""

    def __init__(self, s, x, y, phi, kappa, stretch, angle_rad):
        self.s, self.x, self.y, self.phi, self.kappa, self.stretch = s, x, y, phi, kappa, stretch
        self.angle_rad = angle_rad
        self.tip_x_m, self.tip_y_m = float(x[-1]), float(y[-1])


def segment_shape(design, pressure_Pa, model=None, per_m: int = 2000) -> SegmentShape:
    """The free shape of ``design`` (any segments) at ``pressure_Pa`` (Pa): each bending segment an arc of
    its angle, each extending segment a straight piece stretched by its lambda
    (:func:`actuator_design.evaluate.evaluate`; raises ModelError outside the model)."""
    from actuator_design.bending import STATUS_NAMES
    from actuator_design.evaluate import evaluate
    from hea_core.errors import ModelError

    r = evaluate(design, float(pressure_Pa), model=model, force=False)
    if not bool(r.ok):
        raise ModelError(
            f"{design.material} at {float(pressure_Pa):g} Pa: {STATUS_NAMES[int(r.status)]}, outside the model"
        )
    ss, xs, ys, ph, ks, ls = [], [], [], [], [], []
    x0 = px = py = th = 0.0
    for i, seg in enumerate(design.segments):
        n = max(int(round(seg.length_m * per_m)), 8)
        u = np.linspace(0.0, 1.0, n + 1)[(1 if i else 0) :]
        lam = float(r.segment_stretch[i])
        t = float(r.segment_angle_rad[i])
        Lc = lam * seg.length_m
        a = th + t * u
        if abs(t) < 1e-9:
            x, y = px + Lc * u * math.cos(th), py + Lc * u * math.sin(th)
        else:
            R = Lc / t
            x, y = px + R * (np.sin(a) - math.sin(th)), py - R * (np.cos(a) - math.cos(th))
        ss.append(x0 + seg.length_m * u)
        xs.append(np.broadcast_to(x, u.shape))
        ys.append(np.broadcast_to(y, u.shape))
        ph.append(a)
        ks.append(np.full(u.shape, t / Lc))
        ls.append(np.full(u.shape, lam))
        x0, px, py, th = x0 + seg.length_m, float(np.ravel(x)[-1]), float(np.ravel(y)[-1]), th + t
    cat = np.concatenate
    return SegmentShape(cat(ss), cat(xs), cat(ys), cat(ph), cat(ks), cat(ls), float(r.angle_rad))


def bent_by(design, pressure_Pa=None, payload_kg=None, model=None):
    """``(theta, shape)`` for :func:`bend` of the free shape at ``pressure_Pa`` (Pa): a uniform tube's angle
    (:func:`actuator_design.bending.bending_angle`) or its elastica with ``payload_kg`` (kg), a segmented
    tube's :func:`segment_shape`; ``(None, None)`` for no pressure (straight)."""
    if pressure_Pa is None or float(pressure_Pa) <= 0:
        if payload_kg is None:
            return None, None
    if payload_kg is not None:
        if not design.uniform:
            raise InputError("the payload elastica is of the uniform tube; a segmented design takes no payload")
        from actuator_design.elastica import shape

        return None, shape(design, float(pressure_Pa or 0.0), float(payload_kg), model=model)
    if design.uniform:
        from actuator_design.bending import bending_angle

        return float(bending_angle(design, float(pressure_Pa), model=model)), None
    return None, segment_shape(design, pressure_Pa, model=model)


def bend(mesh, design, theta=None, shape=None):
    """A copy of ``mesh`` (straight, frame of this module) bent to angle ``theta`` (rad) or a shape of its
    layer line (an elastica :class:`~actuator_design.elastica.Shape` or a :class:`SegmentShape`), with
    radial thinning of the wall (by the fibre's axial stretch ``lambda_s (1 + kappa d)``)."""
    if (theta is None) == (shape is None):
        raise InputError("give exactly one of theta or shape", column="theta")
    L, ro, ri = design.length_m, design.r_out_m, design.r_in_m
    if theta is not None and not design.uniform:
        raise InputError("a segmented tube bends by its shape (segment_shape), not by one angle", column="theta")
    stretch = None
    if shape is not None:
        s, px, py, phi, kap = shape.s, shape.x, shape.y, shape.phi, shape.kappa
        stretch = getattr(shape, "stretch", None)
    else:
        s, px, py, phi, kap = _centreline_arc(float(theta), L)
    v = np.array(mesh.vertices, float)
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    sa = np.clip(x, 0.0, L)
    k_at = np.interp(sa, s, kap)
    r = np.hypot(y, z)
    d_ref = ro - y
    lam_s = 1.0 if stretch is None else np.interp(sa, s, stretch)
    lam1 = np.maximum(lam_s * (1.0 + k_at * d_ref), 1e-6)
    in_wall = (r <= ro + 1e-12) & (r >= ri - 1e-12) & (x <= L)
    beyond = r > ro + 1e-12
    r_outer_new = np.sqrt(ri**2 + (ro**2 - ri**2) / lam1)
    r_new = np.where(in_wall, np.sqrt(ri**2 + (np.clip(r, ri, ro) ** 2 - ri**2) / lam1), r)
    r_new = np.where(beyond & (x <= L), r_outer_new + (r - ro), r_new)
    scale = np.where(r > 0, r_new / np.where(r > 0, r, 1.0), 1.0)
    y2, z2 = y * scale, z * scale
    d = ro - y2
    ph = np.interp(sa, s, phi)
    Px = np.interp(sa, s, px)
    Py = np.interp(sa, s, py) + ro  # layer base point is (0, r_o) in this frame
    extra = np.maximum(x - L, 0.0) + np.minimum(x, 0.0)  # rigid continuation beyond the ends
    nx, ny = np.sin(ph), -np.cos(ph)
    tx, ty = np.cos(ph), np.sin(ph)
    out = np.stack([Px + d * nx + extra * tx, Py + d * ny + extra * ty, z2], axis=1)
    m = mesh.copy()
    m.vertices = out
    return m


def mould_meshes(design, wall_m: float = 0.006, margin_m: float = 0.01, sides: int = SIDES):
    """``{"mould_top", "mould_bottom", "core"}``: the two half-shells (z >= 0 and z <= 0) and the core."""
    ro, L = design.r_out_m, design.length_m
    W = ro + wall_m
    H = ro + wall_m
    corners = [math.atan2(H, W), math.atan2(H, -W)]
    half = sides // 2
    phi = np.unique(np.concatenate([np.linspace(0.0, np.pi, half + 1), corners]))
    inner = np.stack([ro * np.cos(phi), ro * np.sin(phi)], axis=1)
    c, s = np.cos(phi), np.sin(phi)
    with np.errstate(divide="ignore", invalid="ignore"):
        tw = np.where(np.abs(c) > 1e-15, W / np.abs(c), np.inf)
        th = np.where(s > 1e-15, H / s, np.inf)
    t = np.minimum(tw, th)
    outer = np.stack([t * c, t * s], axis=1)
    top = _prism(inner, outer, 0.0, L)
    bottom = top.copy()
    bottom.vertices = bottom.vertices * np.array([1.0, 1.0, -1.0])
    bottom.invert()
    k = max(int(round((L + 2 * margin_m) * AXIAL_PER_M / 10)), 2)
    x = np.linspace(-margin_m, L + margin_m, k + 1)
    core = _closed_tube(np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1), design.r_in_m, sides)
    return {"mould_top": top, "mould_bottom": bottom, "core": core}


def _prism(inner, outer, x0, x1):
    """Extrude the quad strip between polylines ``inner`` and ``outer`` (m+1 points each, (y, z), the
    region lying in z >= 0 and star-shaped about the origin) along x from x0 to x1."""
    m1 = inner.shape[0]

    def lift(pts, x):
        return np.column_stack([np.full(len(pts), x), pts[:, 0], pts[:, 1]])

    v = np.concatenate([lift(inner, x0), lift(outer, x0), lift(inner, x1), lift(outer, x1)])
    I0, O0, I1, O1 = 0, m1, 2 * m1, 3 * m1
    j = np.arange(m1 - 1)
    mid_yz = 0.5 * (inner[:-1] + inner[1:])

    def oriented(f, want):
        """Flip the triangles of ``f`` whose normal points against ``want`` (per triangle, (k, 3))."""
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        nrm = np.cross(b - a, c - a)
        flip = np.einsum("ij,ij->i", nrm, want) < 0
        f = f.copy()
        f[flip] = f[flip][:, [0, 2, 1]]
        return f

    def quads(a, b, c, d):
        return np.concatenate([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)])

    faces = []
    ex = np.array([1.0, 0.0, 0.0])
    faces.append(oriented(quads(I0 + j, I0 + j + 1, O0 + j + 1, O0 + j), np.tile(-ex, (2 * (m1 - 1), 1))))
    faces.append(oriented(quads(I1 + j, I1 + j + 1, O1 + j + 1, O1 + j), np.tile(ex, (2 * (m1 - 1), 1))))
    radial = np.column_stack([np.zeros(m1 - 1), mid_yz])
    faces.append(oriented(quads(I0 + j, I0 + j + 1, I1 + j + 1, I1 + j), np.tile(-radial, (2, 1))))
    mid_out = 0.5 * (outer[:-1] + outer[1:])
    faces.append(
        oriented(
            quads(O0 + j, O0 + j + 1, O1 + j + 1, O1 + j), np.tile(np.column_stack([np.zeros(m1 - 1), mid_out]), (2, 1))
        )
    )
    down = np.array([[0.0, 0.0, -1.0]] * 2)
    for k in (0, m1 - 1):
        faces.append(
            oriented(quads(np.array([I0 + k]), np.array([O0 + k]), np.array([O1 + k]), np.array([I1 + k])), down)
        )
    return _trimesh(v, np.concatenate(faces))


def actuator_meshes(design, theta=None, shape=None):
    """``{"tube", "hoop_fiber", "layer_fiber"}`` straight, or bent by ``theta`` / ``shape``."""
    parts = {"tube": tube_mesh(design), "hoop_fiber": helix_mesh(design), "layer_fiber": layer_mesh(design)}
    parts = {k: v for k, v in parts.items() if v is not None}
    if theta is not None or shape is not None:
        parts = {k: bend(v, design, theta, shape) for k, v in parts.items()}
    return parts


def check_meshes(design, theta=None, shape=None) -> dict:
    """The mesh checks with their numbers: watertightness, bore volume, bent wall volume (bent by
    ``theta`` or an elastica ``shape`` when given)."""
    tube = tube_mesh(design)
    bore = bore_mesh(design)
    out = {
        "tube_watertight": bool(tube.is_watertight),
        "bore_watertight": bool(bore.is_watertight),
        "bore_volume_m3": float(bore.volume),
        "bore_volume_exact_m3": design.bore_volume_m3,
    }
    out["bore_volume_rel_error"] = out["bore_volume_m3"] / design.bore_volume_m3 - 1.0
    wall_exact = math.pi * design.r_out_m**2 * (design.length_m + design.cap_length_m) - design.bore_volume_m3
    out["wall_volume_m3"] = float(tube.volume)
    out["wall_volume_rel_error"] = out["wall_volume_m3"] / wall_exact - 1.0
    bent_by = theta is not None or shape is not None
    if bent_by:
        bent = bend(tube, design, theta, shape)
        out["bent_watertight"] = bool(bent.is_watertight)
        out["bent_wall_volume_m3"] = float(bent.volume)
        out["bent_wall_volume_change"] = out["bent_wall_volume_m3"] / out["wall_volume_m3"] - 1.0
    out["ok"] = bool(
        out["tube_watertight"]
        and out["bore_watertight"]
        and abs(out["bore_volume_rel_error"]) < 0.01
        and (not bent_by or (out["bent_watertight"] and abs(out["bent_wall_volume_change"]) < 0.01))
    )
    return out


EXPORT_TYPES = ("stl", "obj", "ply", "glb")
#: the length unit of each file format as written: millimetres for the unit-less print formats (what
#: slicers assume), metres for glTF (its specification's unit)
FILE_UNITS = {"stl": "mm", "obj": "mm", "ply": "mm", "glb": "m"}
_SCALE = {"mm": 1e3, "m": 1.0}


def _header(name: str, unit: str) -> str:
    return f"hea-toolkit actuator_design.meshes {name}, units: {unit}"


def _encode(m, ext: str, name: str) -> bytes:
    """One mesh in a print format, scaled to its unit (:data:`FILE_UNITS`), the unit in its header."""
    import trimesh

    unit = FILE_UNITS[ext]
    m = m.copy()
    m.apply_scale(_SCALE[unit])
    head = _header(name, unit)
    if ext == "stl":
        data = trimesh.exchange.stl.export_stl(m)
        # the 80-byte header of binary STL; not starting with "solid" (readers would take it for ASCII STL)
        return head.encode("ascii")[:80].ljust(80, b" ") + data[80:]
    if ext == "obj":
        return trimesh.exchange.obj.export_obj(m, header=head).encode()
    data = trimesh.exchange.ply.export_ply(m)
    fmt_end = data.index(b"\n", data.index(b"format")) + 1
    return data[:fmt_end] + f"comment {head}\n".encode("ascii") + data[fmt_end:]


def export(parts: dict, path) -> list[Path]:
    """Write ``parts`` (name -> closed mesh, metres in memory); returns the files written, ``path`` first.

    STL, OBJ and PLY in millimetres, GLB in metres (:data:`FILE_UNITS`, module docstring); the unit is in each
    print file's header. GLB: one scene, each part a separate named node. STL, OBJ, PLY hold one body a
    file, so each file is one watertight solid: the first part (the tube) goes to ``path``, every other part
    to ``<stem>_<name><suffix>`` beside it. (Concatenated into one file, the bodies touch, and a reader that
    merges coincident vertices finds edges shared by four faces; a boolean union is no better here, since
    the fibres lie tangent to the wall and the union's sliver edges collapse in 32-bit STL.) Each file is
    written to a temporary file and renamed (nothing half-written).
    """
    import trimesh

    from hea_core.atomic import write_bytes

    path = Path(path)
    ext = path.suffix.lower().lstrip(".")
    if ext not in EXPORT_TYPES:
        raise InputError(f"unknown mesh format {path.suffix!r}; expected one of .{', .'.join(EXPORT_TYPES)}", file=path)
    if ext == "glb":
        scene = trimesh.Scene()
        for name, m in parts.items():
            scene.add_geometry(m, node_name=name, geom_name=name)
        return [write_bytes(path, scene.export(file_type="glb"))]
    written = []
    for i, (name, m) in enumerate(parts.items()):
        target = path if i == 0 else path.with_name(f"{path.stem}_{name}{path.suffix}")
        written.append(write_bytes(target, _encode(m, ext, name)))
    return written


def reload_checks(paths) -> dict:
    """Read back each written mesh file and report what is on disk: ``{file: {"bodies": n, "watertight":
    bool, "unit": "mm" | "m", "extents_m": [dx, dy, dz], "volume_m3": float}}`` (read in the file's unit,
    :data:`FILE_UNITS`, and converted to SI; a GLB: every node of its scene)."""
    import trimesh

    out = {}
    for p in map(Path, paths):
        loaded = trimesh.load(p, force=None)
        geoms = list(loaded.geometry.values()) if isinstance(loaded, trimesh.Scene) else [loaded]
        unit = FILE_UNITS.get(p.suffix.lower().lstrip("."), "m")
        k = 1.0 / _SCALE[unit]
        out[str(p)] = {
            "bodies": len(geoms),
            "watertight": bool(geoms) and all(g.is_watertight and g.is_winding_consistent for g in geoms),
            "unit": unit,
            "extents_m": [float(e) * k for e in loaded.extents],
            "volume_m3": float(sum(g.volume for g in geoms)) * k**3,
        }
    return out
