"""Shape under a tip payload and self-weight: the planar elastica of the pressurised tube, and payload limits.

Planar elastica (Antman 2005, *Nonlinear Problems of Elasticity*, ch. 4, Kirchhoff rod with dead loads;
the actuation enters as the uniform pressure moment M_p = p Q lambda_2^3 of :mod:`actuator_design.bending`,
with the wall-compression moment M_q = p A_w r_o lambda_2^3 beside it and the FEM factor c_kappa on the
curvature).
Arc length s from the clamped base, tangent angle phi(s), in the base frame (x along the straight tube,
y toward the bending side); gravity g (unit vector ``gravity``, default -y: the tube bends up against it).
With m(s) the moment about r(s) of all loads on the part beyond s (counter-clockwise positive)::

    M_w(kappa) = M_p + M_q + m(s)              (section balance; M_w the wall moment, any material model)
    m'(s)  = -(t x G(s)),  t = (cos phi, sin phi),  G(s) = g (m_tip + rho_l (L - s))
    x' = cos phi,  y' = sin phi,  phi' = kappa,  phi(0) = x(0) = y(0) = 0,  m(L) = 0

rho_l is the mass per length of the water-filled tube (wall from ``elastomers.library`` density, water
998.2 kg/m^3, fiber), m_tip the cap plus the payload. Solved by shooting on m(0) (fixed-step RK4, 100
steps, vectorised over candidate values and over (pressure, payload) rows, then bracket refinement and a
secant step). With no load this is the constant-curvature arc exactly (test); negative curvature (the
wall compressed on the far side) is allowed down to a stretch of 0.5.

**Segments in series** (:class:`actuator_design.geometry.Segment`): the same balance along an arc made of
the segments, base to tip, with m, phi, x and y continuous across each junction. A bending segment i has the
law above at its own pitch on the whole tube (turns ``N_i L / L_i``, as :func:`actuator_design.evaluate.
evaluate`), its curvature scaled by ``1 - dL_i / L_i`` for the fibre's end zones (:func:`actuator_design.
junction.lost_length`), so the unloaded arc has evaluate's angle over its length L_i. An extending segment
(no axial fibre) has no pressure moment (the pressure's resultant is on its axis) and the linear law::

    kappa = m / B_e,   B_e = 4 mu0 pi/4 (r_o^4 - r_i^4)

the hoop-wound wall bent about its centroid with the plane-strain modulus 4 mu0 (the hoop turns hold the
hoop strain; the lateral stiffness of the buckling criterion below), valid while ``|kappa| r_o <= 0.5``
(outside: no equilibrium reported). Internal pressure does not enter B_e: with closed ends the pressure's end
load balances the wall's tension, so the effective axial force is zero (the effective-tension argument of
Sparks 1984, "The influence of tension, pressure and weight on pipe and riser deformations and
stresses", J. Energy Resour. Technol. 106). Its current length is ``lambda_i L_i`` of
:func:`actuator_design.extension.extend` (evaluate's), and its mass is spread over that length. Each segment
takes about its share of the 100 RK4 steps (at least :data:`MIN_SEGMENT_STEPS`). Unloaded, the shape is
evaluate's piecewise arc (test); an extending tube under a small tip load and its weight is the linear
cantilever (test).

Payload limits (:func:`payload_limit`), two criteria, both reported:

1. Plane stability (the paper: over the limit the tube "starts twisting around itself"): lateral-torsional
   buckling of a cantilever with a tip load at the centroid and its own weight, Timoshenko & Gere 1961,
   *Theory of Elastic Stability*, 2nd ed., section 6.3: ``P_cr = 4.013 sqrt(B C) / L^2`` and
   ``(q L)_cr = 12.85 sqrt(B C) / L^2``, combined linearly (a Dunkerley-type interaction, an
   approximation), ``P / P_cr + q L / (q L)_cr = 1``; with the classical factor for pre-buckling in-plane
   deflection ``1 / sqrt((1 - B/B_x)(1 - C/B_x))`` (Trahair 1993, *Flexural-Torsional Buckling of
   Structures*, ch. 6, cited from memory for its form; it raises the load by 24 % here). Lateral
   stiffness ``B = 4 mu0 I_c`` (the hoop turns make the wall planar: 4 mu), torsion
   ``C = mu0 pi/2 (r_o^4 - r_i^4)``, in-plane ``B_x = 4 mu0 I_layer``. It is a straight-beam result applied
   to the unpressurised tube.
2. Lift: the largest tip mass for which the tip at the given pressure is still at or above the base
   height (y >= 0 for gravity -y), from the elastica.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actuator_design import turns as _turns_model
from actuator_design.bending import (
    BALLOONING,
    LAMBDA_MAX,
    OVERSTRETCH,
    curvature_factor,
    pressure_moment,
    wall_moment,
    wall_pressure_moment,
)
from actuator_design.elastica_kernel import march
from actuator_design.free_segments import free_segments
from actuator_design.junction import lost_length
from actuator_design.section import wall_nodes
from hea_core import paper
from hea_core.errors import InputError, ModelError

G_ACCEL = paper.G_STANDARD
N_STEPS = 100
LAMBDA_MIN = 0.5
#: RK4 steps of the shortest segment in series; the far fibre's strain limit of the extending law
MIN_SEGMENT_STEPS = 12
KAPPA_R_MAX = 0.5


@dataclass
class Shape:
    """Equilibrium shape: arc length s (m), x, y (m), tangent angle phi (rad), curvature (1/m)."""

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    kappa: np.ndarray
    pressure_Pa: float
    payload_kg: float

    @property
    def tip_x_m(self) -> float:
        return float(self.x[-1])

    @property
    def tip_y_m(self) -> float:
        return float(self.y[-1])

    @property
    def angle_rad(self) -> float:
        return float(self.phi[-1])


class _RowTables:
    """Monotone tables kappa(M), one row per pressure, inverted for all rows with one searchsorted: each
    row is shifted by its index times a width larger than any row's range, so the flattened table is
    globally sorted."""

    def __init__(self, K, M):
        self.K, self.M = K, M
        n_p, n_k = M.shape
        mono = np.maximum.accumulate(M, axis=1)
        # a model that stops stiffening ends its range where the moment first stops rising
        rising = np.concatenate([np.ones((n_p, 1), bool), np.diff(M, axis=1) > 0], axis=1)
        first_flat = np.where(rising.all(axis=1), n_k, np.argmin(rising, axis=1))
        self.top = M[np.arange(n_p), np.maximum(first_flat - 1, 0)]
        self.lo = M[:, :1]
        span = mono - self.lo
        self.width = float(span.max()) * 1.01 + 1e-30
        eps = self.width * 1e-15 * np.arange(n_k)
        self.rel = span + eps  # M - M_lo, strictly increasing per row (the compiled march's table)
        self.flat = (self.rel + np.arange(n_p)[:, None] * self.width).ravel()
        self.n_k = n_k
        self.rows = np.arange(n_p)[:, None]

    def take(self, idx):
        return _RowTables(self.K[idx], self.M[idx])

    def kappa(self, Mq):
        q = np.clip(Mq - self.lo, 0.0, None)
        q = np.minimum(q, self.flat.reshape(-1, self.n_k)[:, -1:] - self.rows * self.width)
        qf = q + self.rows * self.width
        idx = np.searchsorted(self.flat, qf.ravel()).reshape(qf.shape)
        idx = np.clip(idx, self.rows * self.n_k + 1, self.rows * self.n_k + self.n_k - 1)
        f0, f1 = self.flat[idx - 1], self.flat[idx]
        Kf = self.K.ravel()
        w = np.where(f1 > f0, (qf - f0) / np.where(f1 > f0, f1 - f0, 1.0), 0.0)
        return Kf[idx - 1] + w * (Kf[idx] - Kf[idx - 1])


def _tables(design, model, p, fiber_turns=None, fem_correction=True):
    """Row tables kappa(M) of the wall at each pressure (hoop stretch from ballooning) and M_p (column).

    The wall quadrature runs once per distinct pressure (rows at one pressure with several payloads, as
    :func:`lift_payload_kg` and :func:`payload_shapes` ask, share it)."""
    p_u, row = np.unique(p, return_inverse=True)
    if p_u.size < p.size:
        tab_u, Mp_u = _tables(design, model, p_u, fiber_turns, fem_correction)
        return _RowTables(tab_u.K[row], tab_u.M[row]), Mp_u[row]
    n = design.fiber_turns if fiber_turns is None else fiber_turns
    g_mean, _ = _turns_model.hoop_compliance(
        design.length_m, design.r_out_m, design.r_in_m, n, design.fiber_diameter_m, model.mu0
    )
    l2 = (1.0 + float(g_mean) * p)[:, None]
    # strain grid e = 2 r_o kappa lambda_2, quadratic spacing on both sides of 0 (small loads, small angles)
    e = np.concatenate(
        [
            (LAMBDA_MIN - 1.0) * np.linspace(1.0, 0.0, 200, endpoint=False) ** 2,
            (LAMBDA_MAX - 1.0) * np.linspace(0.0, 1.0, 500) ** 2,
        ]
    )
    K = e[None, :] / (2.0 * design.r_out_m * l2)
    nodes = wall_nodes(design.r_out_m, design.r_in_m, design.fiber_diameter_m)
    M = wall_moment(design, K, l2, model, nodes)
    Mp = pressure_moment(design, p[:, None], l2) + wall_pressure_moment(design, p[:, None], l2)
    # the corrected section law kappa = (1 - delta) c_FEM kappa_wall (actuator_design.bending.curvature_factor)
    ck, _ = curvature_factor(design, n, p, model, fem_correction)
    K = K * ck[:, None]
    return _RowTables(K, M), Mp


class _Linear:
    """Linear law of an extending segment: ``kappa = M / B_e`` inside ``|kappa| r_o <= KAPPA_R_MAX``."""

    def __init__(self, B, n_p, r_o):
        self.B, self.r_o = B, r_o
        self.top = np.full(n_p, B * KAPPA_R_MAX / r_o)
        self.lo = -self.top[:, None]

    def take(self, idx):
        return _Linear(self.B, len(idx), self.r_o)

    def kappa(self, Mq):
        return Mq / self.B


@dataclass
class _Piece:
    """One segment on the elastica's arc: its law kappa(M_p + m), pressure moment M_p (n_p, 1; 0 for an
    extending segment), current length (n_p, 1, m), RK4 steps, mass per current length (n_p, 1, kg/m) and
    the tube's mass beyond its distal end (n_p, 1, kg; the tip mass apart)."""

    law: object
    Mp: np.ndarray
    length: np.ndarray
    n: int
    rho: np.ndarray
    beyond: np.ndarray


def extending_stiffness(design, model) -> float:
    """Bending stiffness ``B_e = 4 mu0 pi/4 (r_o^4 - r_i^4)`` (N m^2) of an extending segment (module
    docstring): the hoop-wound wall about its centroid, plane-strain modulus 4 mu0."""
    return 4.0 * model.mu0 * math.pi / 4.0 * (design.r_out_m**4 - design.r_in_m**4)


def _pieces(design, model, p, self_weight, fem_correction=True):
    """The design's segments as :class:`_Piece` rows at pressures ``p`` (n_p,), base to tip, and whether
    every segment's free response is inside its model at each pressure."""
    n_p = p.size
    rho_l = design.linear_weight_density_kg_per_m if self_weight else 0.0
    col = np.ones((n_p, 1))
    if design.uniform:
        tab, Mp = _tables(design, model, p, fem_correction=fem_correction)
        return [_Piece(tab, Mp, design.length_m * col, N_STEPS, rho_l * col, 0.0 * col)], np.ones(n_p, bool)
    fs = free_segments(design, p, model, fem_correction)
    L = design.length_m
    uniform = design.replace(segments=(), length_m=L, fiber_turns=design.fiber_turns)
    out = []
    for i, seg in enumerate(design.segments):
        n = max(MIN_SEGMENT_STEPS, round(N_STEPS * seg.length_m / L))
        length = fs.length_m[i][:, None]
        rho = rho_l * seg.length_m / length  # the segment's mass spread over its current length
        beyond = rho_l * sum(s.length_m for s in design.segments[i + 1 :]) * col
        if seg.bending:
            # the segment's pitch on the whole tube (as free_segments), its angle less the fibre's end zones
            n_eq = seg.fiber_turns * L / seg.length_m
            tab, Mp = _tables(uniform, model, p, n_eq, fem_correction)
            # the calibration applies to the whole tube's section, so to every bending segment alike
            keep = 1.0 - lost_length(design, i, p / model.mu0, fs.calibrated) / seg.length_m
            law = _RowTables(tab.K * keep[:, None], tab.M)
            out.append(_Piece(law, Mp, length, n, rho, beyond))
        else:
            law = _Linear(extending_stiffness(design, model), n_p, design.r_out_m)
            out.append(_Piece(law, 0.0 * col, length, n, rho, beyond))
    ok = np.all((fs.status != OVERSTRETCH) & (fs.status != BALLOONING), axis=0)
    return out, ok


def _pack(pieces):
    """The pieces as the arrays of :func:`actuator_design.elastica_kernel.march`."""
    n = pieces[0].length.shape[0]
    k = max((pc.law.rel.shape[1] for pc in pieces if isinstance(pc.law, _RowTables)), default=1)
    P = len(pieces)
    kinds = np.array([0 if isinstance(pc.law, _RowTables) else 1 for pc in pieces], np.int64)
    tab_M, tab_K = np.zeros((P, n, k)), np.zeros((P, n, k))
    lo, B = np.zeros((P, n)), np.ones(P)
    for i, pc in enumerate(pieces):
        if kinds[i] == 0:
            kk = pc.law.rel.shape[1]
            # a shorter table is padded with its last point (flat beyond: the clamp at the end)
            tab_M[i] = np.pad(pc.law.rel, ((0, 0), (0, k - kk)), mode="edge")
            tab_K[i] = np.pad(pc.law.K, ((0, 0), (0, k - kk)), mode="edge")
            lo[i] = pc.law.lo[:, 0]
        else:
            B[i] = pc.law.B
    col = [np.ascontiguousarray(np.stack([np.broadcast_to(getattr(pc, a), (n, 1))[:, 0] for pc in pieces]), float)
           for a in ("Mp", "length", "rho", "beyond")]  # fmt: skip
    steps = np.array([pc.n for pc in pieces], np.int64)
    return kinds, tab_M, tab_K, lo, B, col[0], col[1], steps, col[2], col[3]


def _integrate(packed, m0, m_tip, g, keep=False):
    """RK4 over s, piece by piece, for m(0) values ``m0`` (n_p, c) (the compiled march): the end states
    x, y, phi, m (each (n_p, c)), or with ``keep`` every node's (each (n_p, c, steps + 1))."""
    m0 = np.ascontiguousarray(m0, float)
    tip = np.ascontiguousarray(np.broadcast_to(np.asarray(m_tip, float).reshape(-1, 1)[:, 0], (m0.shape[0],)))
    kinds, tab_M, tab_K, lo, B, Mp, length, steps, rho, beyond = packed
    out = march(m0, tip, np.asarray(g, float), kinds, tab_M, tab_K, lo, B, Mp, length, steps, rho, beyond, keep)
    return tuple(out) if keep else tuple(out[..., 0])


def _gravity(gravity):
    g = np.asarray(gravity, float)
    if g.shape != (2,) or not np.all(np.isfinite(g)) or np.hypot(*g) == 0:
        raise InputError(
            f"gravity must be a non-zero 2-vector (x, y) in the base frame, got {gravity!r}", column="gravity"
        )
    return g / np.hypot(*g) * G_ACCEL


def _nodes(pieces, what):
    """A per-piece quantity (n_p, 1) spread on the nodes (n_p, steps + 1), a junction node to the proximal
    piece."""
    cols = [np.repeat(getattr(pc, what) if not callable(what) else what(pc), pc.n, axis=1) for pc in pieces]
    return np.concatenate([cols[0][:, :1]] + cols, axis=1)


def _prepare(design, model, p, self_weight, fem_correction=True):
    """``(pieces, packed, ok)`` of rows at pressures ``p``: what every shooting at those pressures shares."""
    pieces, ok = _pieces(design, model, p, self_weight, fem_correction)
    for pc in pieces:
        ok = ok & (pc.Mp[:, 0] <= pc.law.top)
    return pieces, _pack(pieces), ok


def _solve_rows(design, model, p, payload, g, self_weight, prepared=None, near=None):
    """Shooting for rows of (pressure, payload): returns s (n, steps+1), x, y, phi, kappa (n, steps+1), ok (n,)
    and the base moments m(0) (n,). ``prepared`` (:func:`_prepare` at ``p``) is reused when given; ``near``
    (n,) picks, among several equilibria, the one whose m(0) is nearest it (a continuation's last step)."""
    n = p.size
    m_tip = (payload + (design.cap_mass_kg if self_weight else 0.0))[:, None]
    pieces, packed, ok = _prepare(design, model, p, self_weight) if prepared is None else prepared
    ok = ok.copy()
    length = sum(pc.length for pc in pieces)[:, 0]
    mass = sum(pc.rho * pc.length for pc in pieces)[:, 0]
    span = (m_tip[:, 0] + mass) * G_ACCEL * length * 1.0001 + 1e-12
    cand = span[:, None] * np.linspace(-1.0, 1.0, 41)[None, :]
    if near is not None:
        # a continuation: a fine grid about the expected base moment too (branches can lie close together)
        fine = np.asarray(near, float)[:, None] + span[:, None] * np.linspace(-0.05, 0.05, 17)[None, :]
        cand = np.sort(np.concatenate([cand, fine], axis=1), axis=1)
    mL = _integrate(packed, cand, m_tip, g)[3]
    sc = np.sign(mL[:, :-1]) * np.sign(mL[:, 1:]) <= 0
    ok &= sc.any(axis=1)
    # several equilibria: take the bracket nearest the moment of the loads on the free (unloaded) arc
    fx, fy, _, _ = _integrate(packed, np.zeros((n, 1)), 0.0, g, keep=True)
    sgrid = np.concatenate([np.zeros((n, 1)), np.cumsum(_nodes(pieces, lambda pc: pc.length / pc.n)[:, 1:], axis=1)], 1)
    rho = _nodes(pieces, "rho")
    est = m_tip[:, 0] * (fx[:, 0, -1] * g[1] - fy[:, 0, -1] * g[0]) + np.trapezoid(
        rho * (fx[:, 0] * g[1] - fy[:, 0] * g[0]), sgrid, axis=-1
    )
    if near is not None:
        est = np.asarray(near, float)
    mids = 0.5 * (cand[:, :-1] + cand[:, 1:])
    b = np.argmin(np.where(sc, np.abs(mids - est[:, None]), np.inf), axis=1)
    r = np.arange(n)
    lo, hi = cand[r, b], cand[r, b + 1]
    flo, fhi = mL[r, b], mL[r, b + 1]
    # refinement: 17 points per round narrow each bracket 16-fold, then a secant step in the final bracket
    # (m(L) is smooth in m(0), linear to rounding over the last bracket)
    for _ in range(4):
        grid = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 17)[None, :]
        f = _integrate(packed, grid, m_tip, g)[3]
        f[:, 0], f[:, -1] = flo, fhi
        i = np.argmax(np.sign(f[:, :-1]) * np.sign(f[:, 1:]) <= 0, axis=1)
        lo, hi, flo, fhi = grid[r, i], grid[r, i + 1], f[r, i], f[r, i + 1]
    m0 = np.where(fhi == flo, lo, lo - flo * (hi - lo) / np.where(fhi == flo, 1.0, fhi - flo))
    x, y, phi, m = (a[:, 0, :] for a in _integrate(packed, m0[:, None], m_tip, g, keep=True))
    kap = np.empty_like(m)
    j = 0
    for k, pc in enumerate(pieces):
        nodes = slice(j, j + pc.n + 1) if k == 0 else slice(j + 1, j + pc.n + 1)
        Mq = pc.Mp + m[:, nodes]
        ok &= np.all((Mq <= pc.law.top[:, None]) & (Mq >= pc.law.lo), axis=1)
        kap[:, nodes] = pc.law.kappa(Mq)
        j += pc.n
    return sgrid, x, y, phi, kap, ok, m0


#: the stop force: largest pressure step of its ramp (Pa), secant iterations a step, height tolerance (m)
STOP_STEP_PA = 50e3
STOP_ITERATIONS = 12
STOP_TOL_M = 1e-7


def _rows_of(prepared, idx):
    """:func:`_prepare`'s rows ``idx`` (a list of row indices)."""
    pieces, _packed, ok = prepared
    sub = [_Piece(pc.law.take(idx), pc.Mp[idx], pc.length[idx], pc.n, pc.rho[idx], pc.beyond[idx]) for pc in pieces]
    return sub, _pack(sub), ok[idx]


def stop_force(design, pressures_Pa, height_m=0.0, start_Pa=0.0, model=None, fem_correction=True):
    """Force (N) along -y on a point stop holding the tip at ``height_m`` (m) from ``start_Pa`` (Pa; where the
    free tip is at that height) on, at each of ``pressures_Pa`` (Pa): ``(F, ok)``.

    The elastica (module docstring) without self-weight; the stop's reaction is a dead tip load along -y (a
    frictionless flat load cell normal to y, free to rotate: the FEM's stop). F solves ``y_tip(F, p) = h``
    along a pressure ramp from ``start_Pa`` in steps of at most :data:`STOP_STEP_PA`, each step by secant
    iterations from the last step's force, on the equilibrium branch nearest the last step's (a tube held
    from the start stays on the near-straight branch; a curled tube pressed down to the same height is
    another equilibrium). F = 0 at and below ``start_Pa``. ``ok`` is False from the first step the held tube
    has no planar equilibrium inside the model's range, the iteration does not converge, or the base moment
    leaves the branch (more than half the last step's change from its prediction: the held tube snaps).
    """
    model = design.model() if model is None else model
    p = np.atleast_1d(np.asarray(pressures_Pa, float))
    _check(p, np.zeros(p.shape))
    h, p0 = float(height_m), float(start_Pa)
    if not (math.isfinite(h) and math.isfinite(p0) and p0 >= 0):
        raise InputError(f"stop height {height_m!r} m and start {start_Pa!r} Pa must be finite, start >= 0")
    F = np.zeros(p.shape)
    ok = np.ones(p.shape, bool)
    want = np.unique(p[p > p0])
    if want.size == 0:
        return F, ok
    # the ramp: every asked pressure, with steps of at most STOP_STEP_PA from the start
    edges = np.concatenate([[p0], want])
    ramp = np.concatenate(
        [np.linspace(a, b, int(np.ceil((b - a) / STOP_STEP_PA)) + 1)[1:] for a, b in zip(edges[:-1], edges[1:])]
    )
    g = _gravity((0.0, -1.0))
    prep = _prepare(design, model, ramp, False, fem_correction)
    B_min = min(extending_stiffness(design, model), 4.0 * model.mu0 * design.I_layer_m4)
    L = sum(pc.length for pc in prep[0])[0, 0]
    got = np.full(ramp.shape, np.nan)
    F_prev, rF, m0_prev, rm = 0.0, None, 0.0, 0.0  # last force, base moment, and their rates (per Pa)
    for k in range(ramp.size):
        row = _rows_of(prep, [k])
        pk = ramp[k : k + 1]
        dp = ramp[k] - (ramp[k - 1] if k else p0)
        dF, dm0 = (None if rF is None else rF * dp), rm * dp

        def f(Fv, near, row=row, pk=pk):
            *_, y, _phi, _kap, okr, m0 = _solve_rows(design, model, pk, np.array([Fv / G_ACCEL]), g, False, row, near)
            return (float(y[0, -1]) - h if okr[0] else math.nan), float(m0[0])

        # predictor: force and base moment extrapolated from the last two steps (the branch to follow)
        Fa = F_prev + (dF or 0.0)
        fa, ma = f(Fa, None if k == 0 else np.array([m0_prev + dm0]))
        if not math.isfinite(fa):
            break
        if fa <= 0 and F_prev == 0.0 and Fa == 0.0:  # the free tip is not above the stop yet
            got[k] = 0.0
            continue
        # second point: a tenth of the last step's increment, or the linear cantilever's stiffness at first
        Fb = Fa + (0.1 * dF if dF else max(fa, 0.0) * 3.0 * B_min / L**3 + 1e-6)
        fb, mb = f(Fb, np.array([ma]))
        for _ in range(STOP_ITERATIONS):
            if not math.isfinite(fb):
                Fb, (fb, mb) = 0.5 * (Fa + Fb), f(0.5 * (Fa + Fb), np.array([ma]))
                continue
            if abs(fb) <= STOP_TOL_M or fb == fa:
                break
            Fc = Fb - fb * (Fb - Fa) / (fb - fa)
            Fa, fa, ma = Fb, fb, mb
            Fb = max(Fc, 0.0)
            fb, mb = f(Fb, np.array([ma]))
        if not (math.isfinite(fb) and abs(fb) <= max(STOP_TOL_M, 1e-6 * abs(h) + STOP_TOL_M)):
            break
        if k > 1 and abs(mb - (m0_prev + dm0)) > 0.5 * abs(dm0) + 0.02 * Fb * L:
            break  # the held tube left its branch (it snaps to another equilibrium): the model ends here
        rF, rm = (Fb - F_prev) / dp, ((mb - m0_prev) / dp if k > 0 else 0.0)
        F_prev, m0_prev = Fb, mb
        got[k] = Fb
    for i, pi in enumerate(p):
        if pi > p0:
            v = got[np.searchsorted(ramp, pi)]
            F[i], ok[i] = (v, True) if math.isfinite(v) else (0.0, False)
    return F, ok


def _check(p, payload):
    if np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa", column="pressure_Pa")
    if np.any(~np.isfinite(payload)) or np.any(payload < 0):
        raise InputError(f"payload must be finite and >= 0 kg, got {payload!r}", column="payload_kg")


def shapes(design, pressures_Pa, payload_kg=0.0, gravity=(0.0, -1.0), self_weight=True, model=None):
    """Equilibrium shapes at many pressures at once: ``(list of Shape or None, ok mask)``.

    A pressure without a planar equilibrium inside the model's stretch range gives ``None`` there.
    Same equations and solver as :func:`shape`, vectorised over the pressures.
    """
    return payload_shapes(design, pressures_Pa, [payload_kg], gravity, self_weight, model)[0]


def payload_shapes(design, pressures_Pa, payloads_kg, gravity=(0.0, -1.0), self_weight=True, model=None):
    """:func:`shapes` at the same pressures for each of several payloads, solved together: one wall table
    per pressure serves every payload. Returns ``[(list of Shape or None, ok mask), ...]`` in the order of
    ``payloads_kg`` (kg); no payloads, no shapes."""
    model = design.model() if model is None else model
    p = np.atleast_1d(np.asarray(pressures_Pa, dtype=float))
    masses = np.atleast_1d(np.asarray(payloads_kg, dtype=float))
    if masses.size == 0:
        return []
    pp, pay = np.tile(p, masses.size), np.repeat(masses, p.size)
    _check(pp, pay)
    s, x, y, phi, kap, ok, _ = _solve_rows(design, model, pp, pay, _gravity(gravity), self_weight)
    out = []
    for i, m in enumerate(masses):
        r = slice(i * p.size, (i + 1) * p.size)
        xs, ys, phis, kaps, oks = x[r], y[r], phi[r], kap[r], ok[r]
        got = [
            Shape(s[r][j], xs[j], ys[j], phis[j], kaps[j], float(p[j]), float(m)) if oks[j] else None
            for j in range(p.size)
        ]
        out.append((got, oks))
    return out


def shape(design, pressure_Pa, payload_kg=0.0, gravity=(0.0, -1.0), self_weight=True, model=None) -> Shape:
    """Equilibrium shape at ``pressure_Pa`` (Pa) with ``payload_kg`` (kg) at the tip (module docstring).

    Parameters
    ----------
    gravity : (gx, gy)
        Direction of gravity in the base frame (normalised; magnitude 9.80665 m/s^2).
    self_weight : bool
        Include the water-filled tube's weight and its cap (False with payload 0 gives the free arc).

    Raises
    ------
    hea_core.errors.ModelError
        No planar equilibrium inside the model's stretch range.
    """
    p = float(pressure_Pa)
    out, ok = shapes(design, [p], payload_kg, gravity, self_weight, model)
    if not ok[0]:
        raise ModelError(
            f"no planar equilibrium inside the model's stretch range at {p:g} Pa with {payload_kg * 1e3:g} g at the tip"
        )
    return out[0]


def buckling_payload_kg(design, model=None, self_weight=True, fiber_turns=None):
    """Tip mass (kg) at the lateral-torsional buckling limit (criterion 1 of the module docstring).

    ``fiber_turns`` (array) evaluates the same tube with other turn counts (only the fiber's weight
    changes), vectorised for sweeps.
    """
    model = design.model() if model is None else model
    mu = model.mu0
    ro, ri, L = design.r_out_m, design.r_in_m, design.length_m
    Ic = math.pi / 4.0 * (ro**4 - ri**4)
    B = 4.0 * mu * Ic
    C = mu * math.pi / 2.0 * (ro**4 - ri**4)
    Bx = 4.0 * mu * design.I_layer_m4
    corr = 1.0 / math.sqrt((1.0 - B / Bx) * (1.0 - C / Bx))
    P_cr = 4.013 * math.sqrt(B * C) / L**2 * corr
    qL_cr = 12.85 * math.sqrt(B * C) / L**2 * corr
    n = np.asarray(design.fiber_turns if fiber_turns is None else fiber_turns, dtype=float)
    turn_len = 2.0 * math.pi * (ro + design.fiber_diameter_m / 2.0)
    extra_fiber = design.fiber_linear_density_kg_per_m * (n - design.fiber_turns) * turn_len
    qL = (design.linear_weight_density_kg_per_m * L + extra_fiber) * G_ACCEL if self_weight else 0.0 * n
    cap = design.cap_mass_kg * G_ACCEL if self_weight else 0.0
    P = P_cr * (1.0 - qL / qL_cr) - cap
    out = np.maximum(P, 0.0) / G_ACCEL
    return float(out) if out.ndim == 0 else out


def lift_payload_kg(design, pressure_Pa, gravity=(0.0, -1.0), model=None, m_max=0.5) -> float:
    """Largest tip mass (kg) keeping the tip at or above the base height against gravity at ``pressure_Pa``.

    Three rounds of 17 masses each (vectorised elastica) narrow [0, m_max] to m_max/16^3 (0.12 g at the
    default 0.5 kg); returns ``m_max`` if even that is lifted, 0 if no payload is.
    """
    model = design.model() if model is None else model
    g = _gravity(gravity)
    up = -g / np.hypot(*g)
    p = float(pressure_Pa)
    _check(np.array([p]), np.array([0.0]))
    if not (np.isfinite(m_max) and m_max > 0):
        raise InputError(f"m_max must be a finite mass > 0 kg, got {m_max!r}", column="m_max")
    lo, hi = 0.0, float(m_max)
    for _ in range(3):
        masses = np.linspace(lo, hi, 17)
        _s, x, y, _phi, _k, ok, _ = _solve_rows(design, model, np.full(17, p), masses, g, True)
        lifted = ok & (x[:, -1] * up[0] + y[:, -1] * up[1] >= 0)
        if not lifted[0]:
            return lo
        if lifted.all():
            return hi
        i = int(np.argmin(lifted))  # first mass not lifted
        lo, hi = masses[i - 1], masses[i]
    return float(lo)


def payload_limit(design, pressure_Pa, gravity=(0.0, -1.0), model=None) -> dict:
    """Both payload limits (kg) and which binds: ``{"buckling_kg", "lift_kg", "limit_kg", "binding"}``."""
    b = buckling_payload_kg(design, model)
    lift = lift_payload_kg(design, pressure_Pa, gravity, model)
    return {
        "buckling_kg": b,
        "lift_kg": lift,
        "limit_kg": min(b, lift),
        "binding": "lateral-torsional buckling" if b <= lift else "lift against gravity",
        "pressure_Pa": float(pressure_Pa),
    }
