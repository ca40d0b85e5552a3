"""Free bending of the fiber-reinforced tube: moment balance between pressure and the stretched wall.

Model (after Polygerinos et al. 2015, "Modeling of soft fiber-reinforced bending actuators", IEEE T-RO
31(3) 778-789, section IV, adapted to this circular tube with a layer on the outer wall, plus the two terms
the FEM of :mod:`actuator_design.fem` shows to matter). Curvature kappa = theta / L is uniform. The layer is
inextensible, so a wall fibre at distance d from it stretches axially by ``lambda_1 = 1 + kappa lambda_2 d``;
the turns hold the hoop stretch of the outer wall at ``lambda_2`` (1 for perfect turns; ``1 + g p`` with
ballooning between turns, :mod:`actuator_design.turns`, which also scales the section by lambda_2).
Balance of moments about the layer::

    M_p = p pi (lambda_2 r_i)^2 (lambda_2 r_o) = p Q lambda_2^3                    (pressure on the cap)
    M_q = p A_w r_o lambda_2^3                                                    (wall compression)
    M_w = lambda_2 int_wall s(d) P_t(1 + kappa lambda_2 d, lambda_2) d dA          (wall, reference area)
    M_p + M_q = p pi (lambda_2 r_o)^3 = M_w(kappa)

P_t is the nominal axial stress of the wall held at its outer radius by the turns (:mod:`actuator_design.wall`,
any ``elastomers.hyperelastic`` model, exact large-strain kinematics of the held tube), s(d) the optional
skin stiffening factor (Halpin-Tsai; off by default, since the FEM's rings give no such stiffening), and:

- **Wall compression M_q** (closed form, linear theory worked by hand): with the outer radius held by the
  turns, an incompressible wall under bore pressure p takes u = 0 and a hydrostatic stress -p (the rings
  carry p at r_o), so its axial stress is ``sigma_z = -p + E eps_z``: the pressure inside the wall pushes
  the free side longer as the pressure on the cap does. Its moment about the layer is p times the wall's
  first moment, ``p A_w r_o`` (A_w = pi (r_o^2 - r_i^2)). Together with M_p this is ``p pi r_o^3``: the
  pressure acts as if on the tube's whole outer section. At large strain the same follows from energy:
  with the held-tube kinematics the bore volume is ``pi (lambda_2 r_o)^2 L (1 + kappa lambda_2 r_o) - A_w L``
  (:mod:`actuator_design.volume`), whose derivative in theta times p is ``p pi (lambda_2 r_o)^3``, and the
  wall's energy derivative is M_w: the balance above is the stationary point of ``W_wall - p V``.
- **Thick-wall stiffness** (closed form): the held tube's small-strain axial modulus is ``mu (3 + rho^2)``,
  rho = r_o / r_i (u = -eps r/2 + eps r_o^2 / (2 r); strain energy ``pi/2 mu eps^2 (r_o^2 - r_i^2)(3 +
  rho^2)`` per length), against the planar-tension ``4 mu`` a thin wall has: 1.39 times, for the paper's
  tube; at large strain the held tube is softer than that factor times planar tension.

Small-angle check (hand-worked, tested): a neo-Hookean wall with perfect turns gives
``theta = p pi r_o^3 L / (mu (3 + rho^2) I_layer)``; the paper's tube (r_o^3 = 5.12e-7 m^3, rho = 1.6,
I_layer = 1.0568e-8 m^4, L = 0.17 m) in PDMS (mu = 0.502 MPa from Shore A 37) bends 2.65 deg at 5 kPa,
1.84 times the Polygerinos-type ``p Q L / (4 mu I_layer)`` = 1.44 deg. The FEM's first step (25 kPa,
default mesh) gives 13.08 deg against 13.28 deg from this formula.

**Yarn compliance** (closed form, :func:`layer_compliance`): the layer is not quite inextensible; its
stretch under the axial force it carries takes back the fraction delta of the curvature (1 % for PDMS, 9 %
for PUR on the paper's tube).

**FEM correction** (:mod:`actuator_design.calibration`): what the closed form still leaves out (ballooning
between few turns at large strain, the thick wall's non-uniform stretch at large strain) is a factor
``c_kappa(N, p/mu0)`` on the curvature, interpolated from FEM runs shipped in
``data/design/fem_calibration.csv`` (mesh, felupe version and inputs in its header). It applies where the
geometry is the one calibrated (the paper's section r_o/r_i = 1.6 and slenderness L/r_o = 21.25, within
1 %); elsewhere the closed form stands alone and ``Bending.calibrated`` says so.

Solver: for each geometry and material, M_w is tabulated once on a grid of ``e = 2 r_o kappa
lambda_2`` (the largest axial strain, 0..3, quadratic spacing so small angles are resolved) and lambda_2
(1..1.3); for every (design, pressure) point the monotone table of ``M_w`` is inverted by a vectorised
bisection over the grid index followed by a linear solve in the final cell. Relative error against direct root
finding on the quadrature: below 1e-4 from 50 kPa, 3e-4 at 1 kPa (tests). Points beyond the model's range get
a status instead of a number: ``OK``, ``NO_BENDING`` (wall moment at kappa = 0 exceeds the pressure moment;
kappa = 0 returned), ``OVERSTRETCH`` (axial stretch above :data:`LAMBDA_MAX`, or the material model stops
stiffening), ``BALLOONING`` (mid-span hoop strain above the ballooning limit, or lambda_2 beyond the table).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design import calibration as _calibration
from actuator_design import turns as _turns_model
from actuator_design.kinematics import added_bore_volume
from actuator_design.section import wall_nodes
from actuator_design.wall import axial_stress
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError, ModelError

#: largest axial stretch of the wall inside the model's range (300 % strain; beyond it elastomers tear)
LAMBDA_MAX = 4.0
#: lambda_2 nodes of the moment table (mean hoop stretch)
LAM2_NODES = np.array([1.0, 1.005, 1.01, 1.02, 1.035, 1.05, 1.075, 1.1, 1.14, 1.18, 1.24, 1.30])
N_E = 257

OK, NO_BENDING, OVERSTRETCH, BALLOONING = 0, 1, 2, 3
STATUS_NAMES = {OK: "ok", NO_BENDING: "no-bending", OVERSTRETCH: "overstretch", BALLOONING: "ballooning"}


def _model_key(model):
    return (type(model).__name__, tuple(float(v) for v in np.ravel(model.to_vector())))


def wall_moment(design, kappa, lam2=1.0, model=None, nodes=None):
    """Wall moment about the layer M_w (N m) by direct quadrature (module docstring equation).

    Parameters
    ----------
    design : Design
    kappa : array-like
        Curvature (1/m), >= 0.
    lam2 : array-like
        Mean hoop stretch (-), broadcast with ``kappa``.
    model : Hyperelastic, optional
        Overrides ``design.model()``.
    nodes : (d, w, in_skin), optional
        Quadrature nodes (default :func:`actuator_design.section.wall_nodes`).
    """
    model = design.model() if model is None else model
    d, w, skin = nodes if nodes is not None else wall_nodes(design.r_out_m, design.r_in_m, design.fiber_diameter_m)
    s = np.where(skin, _skin_factor(design, model), 1.0)
    k, l2 = np.broadcast_arrays(np.asarray(kappa, float), np.asarray(lam2, float))
    l1 = 1.0 + (k * l2)[..., None] * d
    P1 = axial_stress(model, l1, np.broadcast_to(l2[..., None], l1.shape), design.r_out_m, design.r_in_m)
    return l2 * np.sum(P1 * (w * d * s), axis=-1)


def wall_pressure_moment(design, pressure_Pa, lam2=1.0):
    """M_q = p A_w r_o lambda_2^3 (N m): the bore pressure carried through the wall (module docstring)."""
    return np.asarray(pressure_Pa, float) * design.wall_area_m2 * design.r_out_m * np.asarray(lam2, float) ** 3


#: largest yarn compliance delta the first-order factor 1 - delta is used for (:func:`layer_compliance`)
DELTA_MAX = 0.5


def layer_compliance(design, model=None) -> float:
    """delta: the fraction of the curvature the yarn's stretch takes back (linear theory, hand-worked).

    The strain-limiting layer carries the axial force the wall does not, ``T = p pi r_o^2 (1 - A_w r_o^2 /
    I_layer)`` at small strain, and stretches by ``T / (E_f A_f)``; the strain field ``eps_L + kappa d`` then
    balances the moment with ``kappa = kappa_0 (1 - delta)``::

        delta = (1 - A_w r_o^2 / I_layer) E_w A_w / (E_f A_f),   E_w = mu0 (3 + rho^2)

    (E_f A_f: Technora EA of :mod:`actuator_design.geometry`'s yarn, 8.35 kN). 0.011 for PDMS, 0.092 for PUR
    (the paper's tube, Shore-A moduli): the stiffer the wall, the more the yarn's compliance shows.

    Valid range: ``0 <= delta <= DELTA_MAX`` (0.5: the yarn takes back at most half the curvature). The
    factor ``1 - delta`` is the first order of the layer's stretch, meant for a layer that limits strain, a
    yarn stiffer axially than the wall it holds; the library's materials on the paper's tube give 0.003-0.09,
    0.3 on a 6 mm PUR wall. At delta = 0.5 the first order differs from the next, ``1 / (1 + delta)``, by a
    quarter; at delta >= 1 it would bend the tube the other way (a thin yarn on a stiff wall: the layer no
    longer limits anything).
    Outside the range an :class:`~hea_core.errors.InputError` names the yarn, the wall and the ratio.
    """
    delta, ea, ew_aw = _compliance(design, model)
    if not 0.0 <= delta <= DELTA_MAX:
        raise InputError(
            f"the strain-limiting layer is too compliant for the bending model: its yarn (diameter "
            f"{design.fiber_diameter_m * 1e3:.3g} mm, axial stiffness E_f A_f = {ea:.3g} N) against the "
            f"{design.material} wall (E_w A_w = {ew_aw:.3g} N) would take back delta = {delta:.3g} of the "
            f"curvature; the model holds for 0 <= delta <= {DELTA_MAX:g} (a yarn that limits the strain): "
            "use a thicker yarn, a thinner wall or a softer material"
        )
    return delta


def _compliance(design, model=None) -> tuple[float, float, float]:
    """``(delta, E_f A_f, E_w A_w)`` of :func:`layer_compliance`, unchecked."""
    model = design.model() if model is None else model
    from actuator_design.geometry import FIBER_MODULUS_PA, FIBER_PACKING

    ea = FIBER_MODULUS_PA * FIBER_PACKING * np.pi * design.fiber_diameter_m**2 / 4.0
    aw, ro = design.wall_area_m2, design.r_out_m
    ew = float(model.mu0) * (3.0 + (ro / design.r_in_m) ** 2)
    return (1.0 - aw * ro * ro / design.I_layer_m4) * ew * aw / ea, ea, ew * aw


def layer_compliance_in_range(design, model=None) -> bool:
    """Whether the yarn compliance of ``design`` (with ``model``) is in the range :func:`layer_compliance`
    holds for (a fit trying moduli treats a modulus outside it as outside the model's range)."""
    return 0.0 <= _compliance(design, model)[0] <= DELTA_MAX


def layer_strain(design, kappa_1_per_m, model=None):
    """The yarn's stretch eps_L at curvature kappa (linear theory of :func:`layer_compliance`):
    ``eps_L = delta / (1 - delta) kappa I_layer / (A_w r_o)``."""
    d = layer_compliance(design, model)
    return d / (1.0 - d) * np.asarray(kappa_1_per_m, float) * design.I_layer_m4 / (design.wall_area_m2 * design.r_out_m)


def curvature_factor(design, fiber_turns, pressure_Pa, model=None, fem_correction=True):
    """``(1 - delta) c_kappa``: the yarn's compliance (:func:`layer_compliance`) and the FEM factor where it
    applies (:mod:`actuator_design.calibration`), on the closed form's curvature; also the calibrated flag."""
    model = design.model() if model is None else model
    n, p = np.broadcast_arrays(np.asarray(fiber_turns, float), np.asarray(pressure_Pa, float))
    f = np.full(p.shape, 1.0 - layer_compliance(design, model))
    calibrated = bool(fem_correction) and _calibration.applies(design)
    if calibrated:
        ck, _ = _calibration.factors(n, p / model.mu0)
        f = f * ck
    return f, calibrated


def volume_factor(design, fiber_turns, pressure_Pa, model=None, fem_correction=True):
    """c_V where the FEM calibration applies, else 1."""
    model = design.model() if model is None else model
    n, p = np.broadcast_arrays(np.asarray(fiber_turns, float), np.asarray(pressure_Pa, float))
    if fem_correction and _calibration.applies(design):
        return _calibration.factors(n, p / model.mu0)[1]
    return np.ones(p.shape)


def pressure_moment(design, pressure_Pa, lam2=1.0):
    """M_p = p Q lambda_2^3 (N m): the pressure on the cap about the layer."""
    return np.asarray(pressure_Pa, float) * design.Q_m3 * np.asarray(lam2, float) ** 3


def _skin_factor(design, model):
    return float(
        _turns_model.skin_stiffening(
            design.length_m, design.fiber_turns, design.fiber_diameter_m, model.mu0, design.winding_stiffening
        )
    )


@dataclass(frozen=True)
class MomentTable:
    """Tabulated wall moments of one geometry and material (N m): core and skin parts."""

    e: np.ndarray  # (n_e,) largest axial strain 2 r_o kappa lambda_2
    lam2: np.ndarray  # (n_l,)
    core: np.ndarray  # (n_l, n_e)
    skin: np.ndarray  # (n_l, n_e), to be multiplied by the skin factor
    n_valid: np.ndarray  # (n_l,) int: usable columns per row (the model stops stiffening beyond)
    r_out_m: float


_TABLES: dict = {}


def moment_table(design, model=None) -> MomentTable:
    """The :class:`MomentTable` of ``design``'s geometry and material (memoised on their values)."""
    model = design.model() if model is None else model
    key = (design.r_out_m, design.r_in_m, design.fiber_diameter_m, _model_key(model))
    hit = _TABLES.get(key)
    if hit is not None:
        return hit
    if type(model) is NeoHookean and model.mu != 1.0:
        # the wall moment is linear in mu for a neo-Hookean wall (as its axial law): scale the unit table
        u = moment_table(design, NeoHookean(1.0))
        hit = _TABLES[key] = MomentTable(u.e, u.lam2, u.core * model.mu, u.skin * model.mu, u.n_valid, u.r_out_m)
        return hit
    d, w, skin = wall_nodes(design.r_out_m, design.r_in_m, design.fiber_diameter_m)
    e = (LAMBDA_MAX - 1.0) * np.linspace(0.0, 1.0, N_E) ** 2
    l2 = LAM2_NODES
    l1 = 1.0 + e[None, :, None] * (d / (2.0 * design.r_out_m))[None, None, :]
    L2 = np.broadcast_to(l2[:, None, None], (l2.size, e.size, d.size))
    P1 = axial_stress(model, np.broadcast_to(l1, L2.shape), L2, design.r_out_m, design.r_in_m)
    if not np.all(np.isfinite(P1)):
        raise ModelError(f"material model {model!r} gives non-finite stress within axial stretch 1..{LAMBDA_MAX}")
    core = l2[:, None] * np.sum(P1 * np.where(skin, 0.0, w * d), axis=-1)
    sk = l2[:, None] * np.sum(P1 * np.where(skin, w * d, 0.0), axis=-1)
    # a model that softens to a falling moment (unstable fit) ends the usable range there
    tot = core + sk
    rising = np.diff(tot, axis=1) > 0
    n_valid = np.where(rising.all(axis=1), e.size, np.argmin(rising, axis=1) + 1)
    table = MomentTable(e, l2, core, sk, n_valid.astype(int), design.r_out_m)
    if len(_TABLES) > 512:
        _TABLES.clear()
    _TABLES[key] = table
    return table


@dataclass
class Bending:
    """Free-bending solution at each point (arrays of the broadcast shape of turns and pressure)."""

    pressure_Pa: np.ndarray
    kappa_1_per_m: np.ndarray
    angle_rad: np.ndarray
    lam2: np.ndarray  # mean hoop stretch used
    hoop_strain_mid: np.ndarray  # mid-span hoop strain between turns
    status: np.ndarray  # int codes, see STATUS_NAMES
    pressure_moment_Nm: np.ndarray  # M_p + M_q = p pi (lambda_2 r_o)^3
    wall_moment_straight_Nm: np.ndarray  # M_w at kappa = 0 (non-zero only with ballooning)
    length_m: float  # the design's length L (m)
    volume_m3: np.ndarray = None  # fluid volume added over V0 (m^3), :mod:`actuator_design.volume`
    kappa_closed_1_per_m: np.ndarray = None  # curvature of the closed form (yarn compliance in), before the FEM factor
    calibrated: bool = False  # True where the FEM correction applied (the calibrated geometry)

    @property
    def blocked_force_straight_N(self) -> np.ndarray:
        """Tip force holding the tube straight, (M_p + M_q - M_w(0)) / L (N), :mod:`actuator_design.force`."""
        return np.maximum(self.pressure_moment_Nm - self.wall_moment_straight_Nm, 0.0) / self.length_m

    @property
    def ok(self) -> np.ndarray:
        return self.status == OK


def _invert(table: MomentTable, target, lam2, s):
    """Largest-strain e with M_w(e) = target by bisection on the table index; returns (e, status, m0).

    Rows are combined by quadratic Lagrange interpolation in lambda_2 (three neighbouring rows), columns
    linearly in e.
    """
    n_e = table.e.size
    L = table.lam2
    j = np.clip(np.searchsorted(L, lam2, side="right") - 2, 0, L.size - 3)
    x0, x1, x2 = L[j], L[j + 1], L[j + 2]
    c0 = (lam2 - x1) * (lam2 - x2) / ((x0 - x1) * (x0 - x2))
    c1 = (lam2 - x0) * (lam2 - x2) / ((x1 - x0) * (x1 - x2))
    c2 = (lam2 - x0) * (lam2 - x1) / ((x2 - x0) * (x2 - x1))
    core, skin = table.core.ravel(), table.skin.ravel()
    top = np.minimum(np.minimum(table.n_valid[j], table.n_valid[j + 1]), table.n_valid[j + 2]) - 1
    r0, r1, r2 = j * n_e, (j + 1) * n_e, (j + 2) * n_e

    def row(i, r):
        return core[r + i] + s * skin[r + i]

    def M(i):
        return c0 * row(i, r0) + c1 * row(i, r1) + c2 * row(i, r2)

    m0, mtop = M(np.zeros_like(j)), M(top)
    lo = np.zeros_like(j)
    hi = top.copy()
    for _ in range(int(np.ceil(np.log2(n_e))) + 1):
        mid = (lo + hi) // 2
        below = M(mid) <= target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
        if np.all(hi - lo <= 1):
            break
    mlo, mhi = M(lo), M(hi)
    frac = np.clip((target - mlo) / np.where(mhi > mlo, mhi - mlo, 1.0), 0.0, 1.0)
    e = table.e[lo] + frac * (table.e[hi] - table.e[lo])
    status = np.where(target < m0, NO_BENDING, np.where(target > mtop, OVERSTRETCH, OK))
    e = np.where(status == NO_BENDING, 0.0, np.where(status == OVERSTRETCH, table.e[top], e))
    return e, status, m0


def solve(design, pressure_Pa, fiber_turns=None, model=None, fem_correction=True) -> Bending:
    """Free bending of ``design`` at ``pressure_Pa`` (Pa, >= 0), vectorised.

    ``fiber_turns`` (array, broadcast with the pressure) overrides ``design.fiber_turns`` so a sweep over
    turns costs one call; geometry and material come from ``design``. Returns a :class:`Bending` with a
    status per point instead of raising. ``fem_correction=False`` gives the closed form alone.
    """
    model = design.model() if model is None else model
    p = np.asarray(pressure_Pa, dtype=float)
    if np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressure must be finite and >= 0 Pa", column="pressure_Pa")
    n = np.asarray(design.fiber_turns if fiber_turns is None else fiber_turns)
    p, n = np.broadcast_arrays(p, n)
    table = moment_table(design, model)
    g_mean, g_mid = _turns_model.hoop_compliance(
        design.length_m, design.r_out_m, design.r_in_m, n, design.fiber_diameter_m, model.mu0
    )
    lam2 = 1.0 + g_mean * p
    mid = g_mid * p
    s = _turns_model.skin_stiffening(design.length_m, n, design.fiber_diameter_m, model.mu0, design.winding_stiffening)
    target = pressure_moment(design, p, lam2) + wall_pressure_moment(design, p, lam2)
    inside = lam2 <= table.lam2[-1]
    l2c = np.minimum(lam2, table.lam2[-1])
    e, status, m0 = _invert(table, target, l2c, s)
    e = np.where(p > 0, e, 0.0)  # unloaded: straight (not the tabulated law's rounding at stretch 1)
    status = np.where(~inside | (mid > _turns_model.BALLOON_LIMIT), BALLOONING, status)
    kappa_c = e / (2.0 * design.r_out_m * lam2) * (1.0 - layer_compliance(design, model))
    f, calibrated = curvature_factor(design, n, p, model, fem_correction)
    c_v = volume_factor(design, n, p, model, fem_correction)
    kappa = kappa_c * f / (1.0 - layer_compliance(design, model))
    # a corrected curvature beyond the table's stretch limit is an overstretch too
    status = np.where((status == OK) & (2.0 * design.r_out_m * kappa * lam2 > table.e[-1]), OVERSTRETCH, status)
    dV = added_bore_volume(design.r_out_m, design.length_m, kappa, lam2, layer_strain(design, kappa, model)) * c_v
    return Bending(
        p,
        kappa,
        kappa * design.length_m,
        lam2,
        mid,
        status.astype(int),
        target,
        m0,
        design.length_m,
        dV,
        kappa_c,
        calibrated,
    )


def _raise_bad(design, sol: Bending):
    bad = ~sol.ok & (sol.status != NO_BENDING)
    if np.any(bad):
        i = int(np.flatnonzero(bad.ravel())[0])
        code = int(sol.status.ravel()[i])
        p = float(sol.pressure_Pa.ravel()[i])
        why = {
            OVERSTRETCH: f"axial stretch would exceed {LAMBDA_MAX} (or the material model stops stiffening)",
            BALLOONING: f"the wall balloons between turns beyond the model (mid-span hoop strain "
            f"{float(sol.hoop_strain_mid.ravel()[i]):.2f} > {_turns_model.BALLOON_LIMIT})",
        }[code]
        raise ModelError(
            f"{design.material}, {design.fiber_turns} turns at pressure {p:g} Pa: {why}; "
            f"{int(bad.sum())} of {bad.size} point(s) outside the model"
        )


def bending_angle(design, pressure_Pa, model=None, fem_correction=True):
    """Free bending angle theta (rad) at ``pressure_Pa`` (Pa), vectorised; see the module docstring.

    Raises
    ------
    hea_core.errors.ModelError
        A pressure outside the model's range (overstretch or ballooning); the message names it.
    """
    sol = solve(design, pressure_Pa, model=model, fem_correction=fem_correction)
    _raise_bad(design, sol)
    return float(sol.angle_rad) if np.ndim(sol.angle_rad) == 0 else sol.angle_rad


def curvature(design, pressure_Pa, model=None, fem_correction=True):
    """Free curvature kappa = theta / L (1/m), vectorised."""
    sol = solve(design, pressure_Pa, model=model, fem_correction=fem_correction)
    _raise_bad(design, sol)
    return float(sol.kappa_1_per_m) if np.ndim(sol.kappa_1_per_m) == 0 else sol.kappa_1_per_m


def reference_angle(design, pressure_Pa, model=None, n_r=8, n_phi=48):
    """Closed-form bending angle (rad, no FEM correction) by direct root finding (Brent) on the
    fine-quadrature moments: the slow reference the tabulated solver is tested against. Scalar or 1-D
    pressures; points outside the range raise ModelError."""
    from scipy.optimize import brentq

    model = design.model() if model is None else model
    nodes = wall_nodes(design.r_out_m, design.r_in_m, design.fiber_diameter_m, n_r, n_phi)
    g_mean, _ = _turns_model.hoop_compliance(
        design.length_m, design.r_out_m, design.r_in_m, design.fiber_turns, design.fiber_diameter_m, model.mu0
    )
    out = []
    for p in np.atleast_1d(np.asarray(pressure_Pa, float)):
        l2 = 1.0 + float(g_mean) * p
        target = float(pressure_moment(design, p, l2) + wall_pressure_moment(design, p, l2))

        def f(k, l2=l2, target=target):
            return float(wall_moment(design, k, l2, model, nodes)) - target

        kmax = (LAMBDA_MAX - 1.0) / (2.0 * design.r_out_m * l2)
        if f(0.0) >= 0:
            out.append(0.0)
            continue
        if f(kmax) < 0:
            raise ModelError(f"pressure {p:g} Pa beyond the model range")
        k = brentq(f, 0.0, kmax, xtol=1e-14, rtol=1e-13)
        out.append(k * (1.0 - layer_compliance(design, model)) * design.length_m)
    out = np.array(out)
    return float(out[0]) if np.ndim(pressure_Pa) == 0 else out
