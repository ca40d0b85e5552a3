"""Run the FEM of a design on a pressure ramp: free bending (and optionally the blocked force).

:func:`simulate` builds the model (:mod:`.model`), follows the ramp (:mod:`.stepping`) and measures each
requested pressure (:mod:`.measures`). The result (:class:`FemResult`) keeps SI values; ``to_dict``
writes them with units in the keys for JSON. A ramp that does not converge to its last pressure raises
:class:`hea_core.errors.ModelError` naming the pressure reached (``partial=True`` returns the converged
part instead, marked ``complete: false``; sweeps use it to tabulate where the FEM converges).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from actuator_design.fem import measures, require_felupe
from actuator_design.fem.mesh import check_fem_size, tube_mesh
from actuator_design.fem.model import build
from actuator_design.fem.stepping import ramp
from hea_core.errors import InputError, ModelError


@dataclass(frozen=True)
class Output:
    """One quantity the FEM reports at every output pressure.

    ``name`` is its SI array on :class:`FemResult` (``result.angle_rad``), ``measure(state)`` its value
    in one converged :class:`State`, ``json`` the keys of a JSON point with their conversion from SI
    (units in the keys; non-finite values are written as null).
    """

    name: str
    measure: Callable[[State], float]
    json: tuple[tuple[str, Callable[[float], float]], ...]


@dataclass
class State:
    """One converged state, measured once for every :data:`OUTPUTS` entry: pressure (Pa), the model, its
    deformed positions (m), the layer and axis centrelines, the far-side wall stretch (mean, max), the
    hoop stretch and bulge (mean, at the rings, between turns; None where there are no rings) and the
    added volume (m^3)."""

    p: float
    fm: object
    x: np.ndarray
    s: np.ndarray
    layer: np.ndarray
    axis: np.ndarray
    wall: tuple
    hoop: tuple
    dV: float


def _same(v):
    return v


def _nan_if_none(v):
    return np.nan if v is None else v


#: every per-pressure output: adding a quantity is one entry here (in the order of the JSON points)
OUTPUTS = (
    Output("pressure_Pa", lambda st: st.p, (("pressure_kPa", lambda v: v / 1e3),)),
    Output("angle_rad", lambda st: measures.tip_angle(st.fm, st.x), (("angle_deg", math.degrees),)),
    Output("tip_x_m", lambda st: st.layer[-1][0], (("tip_x_mm", lambda v: v * 1e3),)),
    Output("tip_y_m", lambda st: st.layer[-1][1], (("tip_y_mm", lambda v: v * 1e3),)),
    Output("axis_tip_x_m", lambda st: st.axis[-1][0], (("axis_tip_x_mm", lambda v: v * 1e3),)),
    Output("axis_tip_y_m", lambda st: st.axis[-1][1], (("axis_tip_y_mm", lambda v: v * 1e3),)),
    # volume added over V0 (m^3)
    Output("volume_m3", lambda st: st.dV, (("volume_added_m3", _same), ("volume_added_ml", lambda v: v * 1e6))),
    Output("wall_stretch_mean", lambda st: st.wall[0], (("wall_stretch_far_side_mean", _same),)),
    Output("wall_stretch_max", lambda st: st.wall[1], (("wall_stretch_far_side_max", _same),)),
    Output("hoop_stretch_mean", lambda st: st.hoop[0], (("hoop_stretch_mean", _same),)),
    Output("hoop_stretch_rings", lambda st: _nan_if_none(st.hoop[1]), (("hoop_stretch_at_rings", _same),)),
    Output("bulge_between_turns", lambda st: _nan_if_none(st.hoop[2]), (("bulge_between_turns_per_r_out", _same),)),
)
OUTPUT_NAMES = tuple(o.name for o in OUTPUTS)


@dataclass
class FemResult:
    """FEM output of one design on one ramp (SI).

    ``values`` holds one array over the ramp per :data:`OUTPUTS` entry, also read as an attribute
    (``result.angle_rad``, ``result.volume_m3``, ...).
    """

    design: dict
    material_model: dict
    mesh: dict
    values: dict
    centreline: list  # per pressure: {"s_m", "layer_xy_m", "axis_xy_m"}
    bore_volume_m3: float  # V0 of the mesh
    blocked_force_N: np.ndarray | None = None
    #: the stop's contact (blocked force only): pressure_Pa, angle_rad, stop_y_m, stop_reason
    contact: dict | None = None
    complete: bool = True
    stopped_at_Pa: float | None = None
    stop_reason: str | None = None
    stats: dict = field(default_factory=dict)
    elapsed_s: float = 0.0
    felupe_version: str = ""

    def __getattr__(self, name):
        # only called for names that are not fields: the output arrays
        if name in OUTPUT_NAMES:
            return self.__dict__["values"][name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def compliance_Pa_per_m3(self, p_Pa: float) -> float | None:
        """Secant C_A = p / dV(p) (Pa/m^3) interpolated at ``p_Pa``; None outside the ramp."""
        p = self.pressure_Pa
        if p.size < 2 or not (p[0] <= p_Pa <= p[-1]) or p_Pa <= 0:
            return None
        dv = float(np.interp(p_Pa, p, self.volume_m3))
        return p_Pa / dv if dv > 0 else None

    def to_dict(self) -> dict:
        """JSON-ready document, units in the keys."""

        def arr(a, scale=1.0):
            return None if a is None else [None if v is None else float(v) * scale for v in np.asarray(a, float)]

        pts = []
        for i in range(len(self.pressure_Pa)):
            pt = {key: _num(conv(float(self.values[o.name][i]))) for o in OUTPUTS for key, conv in o.json}
            if self.blocked_force_N is not None:
                pt["blocked_force_N"] = _num(self.blocked_force_N[i])
            pts.append(pt)
        cl = [
            {
                "pressure_kPa": float(self.pressure_Pa[i]) / 1e3,
                "s_mm": arr(c["s_m"], 1e3),
                "layer_x_mm": arr(c["layer_xy_m"][:, 0], 1e3),
                "layer_y_mm": arr(c["layer_xy_m"][:, 1], 1e3),
                "axis_x_mm": arr(c["axis_xy_m"][:, 0], 1e3),
                "axis_y_mm": arr(c["axis_xy_m"][:, 1], 1e3),
            }
            for i, c in enumerate(self.centreline)
        ]
        return {
            "schema": "hea-fem/1",
            "generator": f"actuator_design.fem (felupe {self.felupe_version}), model output, not a measurement",
            "design": self.design,
            "material_model": self.material_model,
            "mesh": self.mesh,
            "complete": self.complete,
            "stopped_at_kPa": None if self.stopped_at_Pa is None else self.stopped_at_Pa / 1e3,
            "stop_reason": self.stop_reason,
            # the stopped ramp (blocked force) may end before the free one: null forces beyond, said here
            "blocked_force_reached_kPa": None
            if self.blocked_force_N is None or not np.isfinite(self.blocked_force_N).any()
            else float(self.pressure_Pa[np.isfinite(self.blocked_force_N)][-1]) / 1e3,
            "contact": None
            if self.contact is None
            else {
                "pressure_kPa": None if self.contact["pressure_Pa"] is None else self.contact["pressure_Pa"] / 1e3,
                "angle_deg": None if self.contact["angle_rad"] is None else math.degrees(self.contact["angle_rad"]),
                "stop_y_mm": None if self.contact["stop_y_m"] is None else self.contact["stop_y_m"] * 1e3,
                "stop_drift_mm": None
                if self.contact.get("stop_drift_m") is None
                else self.contact["stop_drift_m"] * 1e3,
                "stop_reason": self.contact["stop_reason"],
            },
            "bore_volume_m3": self.bore_volume_m3,
            "points": pts,
            "centrelines": cl,
            "solver": {**self.stats, "elapsed_s": self.elapsed_s, "felupe_version": self.felupe_version},
            "tip_frame": "layer tip: origin at the strain-limiting layer's base, x along the straight tube, y toward "
            "the bending side; axis tip: the tube's axis at the end section, same frame",
        }


def _num(v):
    return None if v is None or not np.isfinite(v) else float(v)


def check_pressures(pressures_Pa):
    """Increasing pressures > 0 (Pa) as an array; 0 is dropped (the unloaded state is the start)."""
    p = np.atleast_1d(np.asarray(pressures_Pa, dtype=float))
    if p.size == 0 or np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressures must be finite and >= 0 Pa", column="pressure_Pa")
    p = p[p > 0]
    if p.size == 0:
        raise InputError("no pressure above 0 Pa to load the tube with", column="pressure_Pa")
    if np.any(np.diff(p) <= 0):
        raise InputError("pressures must increase", column="pressure_Pa")
    return p


def simulate(
    design,
    pressures_Pa,
    mesh="default",
    model=None,
    blocked_force=False,
    half=True,
    partial=False,
    progress=None,
    keep_model=False,
    keep_states=False,
    fiber_modulus_Pa=None,
    element="linear",
) -> FemResult:
    """FEM of ``design`` at the increasing ``pressures_Pa`` (Pa; the ramp starts unloaded at 0).

    Parameters
    ----------
    design : Design
    pressures_Pa : array-like
        Output pressures (Pa), increasing; a leading 0 gives the unloaded state in the output.
    mesh : str or tuple
        Mesh preset (``coarse``, ``default``, ``fine``, ``tiny``) or ``(n_r, n_phi, h_m, n_cap)``.
    model : Hyperelastic, optional
        Overrides ``design.model()``.
    blocked_force : bool or float
        Also run the ramp with the tip (the cap's end-face centre) held by a point stop and report the
        force on it (N). True: the stop holds the tip on the straight axis (u_y = 0). A number theta_c
        (rad): a load cell the bending tube meets at that angle: the tube bends freely to the pressure
        p_c where its tip angle is theta_c, then the stop is switched on in that converged state and holds
        the tip point's height (u_y; free to slide along x and to rotate: a frictionless flat cell normal
        to y, pushing along -y as the reduced model's :func:`actuator_design.force.blocked_force`); the
        force is the stop's reaction, 0 up to p_c (continuous there). ``result.contact`` says p_c, the
        angle reached and the stop's height. Where the stopped ramp does not converge its forces are nan
        (JSON null, ``blocked_force_reached_kPa`` says where it ended).
    partial : bool
        On non-convergence return what converged (``complete=False``) instead of raising.
    progress : callable or None
        ``progress(p_Pa)`` after each converged increment.
    fiber_modulus_Pa : float or None
        Yarn Young's modulus (Pa); default Technora's 70 GPa.
    element : str
        ``"linear"`` (trilinear hexahedra, the default) or ``"quadratic"`` (20-node hexahedra on the same
        mesh; ``perf/bench_fem_quadratic.py`` measures both: linear is the better buy per CPU second here).
    keep_model, keep_states : bool
        Attach the felupe model (``result.model``) and the displacement at every output pressure
        (``result.states``: [(p_Pa, u)]) for export (:mod:`.export`).
    """
    fem = require_felupe()
    t0 = time.perf_counter()
    p_req = np.atleast_1d(np.asarray(pressures_Pa, float))
    p = check_pressures(p_req)
    with_zero = bool(np.any(p_req == 0))
    if not hasattr(mesh, "mesh"):  # a mesh given is already built; a preset is checked before it is
        check_fem_size(design, mesh, element, p.size + 1 if keep_states else 0, "mesh")
    if element != "linear" and not hasattr(mesh, "mesh"):
        mesh = tube_mesh(design, mesh, half=half, element=element)
    fm = build(design, mesh, half=half, model=model, fiber_modulus_Pa=fiber_modulus_Pa)
    x0 = measures.positions(fm)
    V0 = measures.cavity_volume(fm, x0)
    rows = []
    states = []

    def record(p_now, field, _res):
        if keep_states:
            states.append((p_now, fm.field[0].values.copy()))
        x = measures.positions(fm)
        sl, lay, axis = measures.layer_frame(fm, x)
        st = State(
            p_now, fm, x, sl, lay, axis, measures.wall_stretch(fm, x), measures.hoop_and_bulge(fm, x),
            measures.cavity_volume(fm, x) - V0,
        )  # fmt: skip
        row = {o.name: o.measure(st) for o in OUTPUTS}
        row["stop_y"] = float(x[fm.tmesh.tip_point, 1]) if fm.tmesh.tip_point >= 0 else np.nan
        row["cl"] = {"s_m": sl, "layer_xy_m": lay, "axis_xy_m": axis}
        rows.append(row)

    if with_zero:
        record(0.0, fm.field, None)
    stats, stop, reason = {}, None, None
    try:
        stats = ramp(
            fm.items,
            fm.field,
            fm.pressure,
            p,
            fm.bounds,
            record,
            progress=progress,
            tol=_tolerance(design, p),
            **_steps(fm.model, p),
        )
    except ModelError as exc:
        reached = rows[-1]["pressure_Pa"] if rows else 0.0
        if not partial:
            raise ModelError(
                f"{design.material}, {design.fiber_turns} turns, mesh {fm.tmesh.resolution}: {exc}; "
                f"last requested pressure reached {reached:g} Pa"
            ) from None
        stop, reason = reached, str(exc)
    forces, contact = None, None
    if blocked_force is not False and blocked_force is not None:
        theta_c = 0.0 if blocked_force is True else float(blocked_force)
        path = (
            np.array([r["pressure_Pa"] for r in rows]),
            np.array([r["angle_rad"] for r in rows]),
            np.array([r["stop_y"] for r in rows]),
        )
        forces, contact = _blocked(
            design, mesh, half, model, p, [r["pressure_Pa"] for r in rows], theta_c, path, fiber_modulus_Pa
        )
    res = FemResult(
        design=design.to_dict(),
        material_model=_model_dict(fm.model, design),
        mesh={
            "resolution": fm.tmesh.resolution,
            "n_points": fm.tmesh.n_points,
            "n_cells": fm.tmesh.n_cells,
            "element": fm.tmesh.element,
            "elements": ("20-node" if fm.tmesh.element == "quadratic" else "trilinear")
            + " hexahedra, three-field (u, p, J) nearly incompressible",
            "through_wall": fm.tmesh.n_r,
            "around_half": fm.tmesh.n_phi,
            "axial_size_m": fm.tmesh.h_m,
            "ring_rows": int(fm.tmesh.ring_x.size),
            "dense_winding_lumped": bool(fm.tmesh.lumped),
            "half_model": bool(half),
        },
        values={name: np.array([r[name] for r in rows], dtype=float) for name in OUTPUT_NAMES},
        centreline=[r["cl"] for r in rows],
        bore_volume_m3=V0,
        blocked_force_N=forces,
        contact=contact,
        complete=stop is None,
        stopped_at_Pa=stop,
        stop_reason=reason,
        stats=stats,
        elapsed_s=time.perf_counter() - t0,
        felupe_version=fem.__version__,
    )
    if keep_model or keep_states:
        res.model = fm
    if keep_states:
        res.states = states
    return res


#: Newton tolerance on the residual norm, relative to the largest pressure force on the bore (N)
RTOL = 1e-7


def _steps(model, p):
    """Largest pressure increment 5 % of mu0 (the nonlinearity scales with p/mu0), never more than the
    ramp; the smallest the cut-back may reach 1/2000 of the ramp."""
    mu, top = float(model.mu0), float(np.max(p))
    return {"max_step_Pa": min(0.05 * mu, top), "min_step_Pa": top / 2000.0}


def _tolerance(design, p):
    return RTOL * float(np.max(p)) * 2.0 * design.bore_area_m2 / design.r_in_m * design.length_m


#: the free stage ends when the tip angle is this close to the contact angle (relative)
CONTACT_RTOL = 1e-3


def _blocked(design, mesh, half, model, p, reached, theta_c, path, fiber_modulus_Pa):
    """Force on the tip stop along the ramp, aligned with the free ramp's recorded pressures.

    Two stages on one model (:func:`simulate`'s ``blocked_force``): without the stop up to the contact
    pressure p_c where the free tip angle is ``theta_c`` (found by regula falsi on the free ramp, from
    below: the angle rises convexly with pressure at these angles, so the chord never overshoots), then
    with the stop switched on in that converged state, holding the tip's u_y there. The first stopped
    increment starts from equilibrium (the predictor's history restarts at contact), not from an
    extrapolated free shape the stop would have to drag back. ``theta_c = 0``: the stop from the start.

    Returns ``(forces_N, contact)``: forces 0 at and below p_c (a load cell cannot pull; the free tube does
    not reach it), nan where the stopped ramp did not converge; ``contact`` the contact pressure (Pa), the
    angle reached there (rad), the stop's height (m, the tip point's y), the largest drift of the tip from
    that height over the stopped ramp (m, 0 up to round-off) and the stopped ramp's stop reason.
    """
    fm = build(design, mesh, half=half, blocked=True, model=model, fiber_modulus_Pa=fiber_modulus_Pa)
    tip = fm.tmesh.tip_point
    tol = _tolerance(design, p)
    steps = _steps(fm.model, p)
    out = {}
    contact = {"pressure_Pa": 0.0, "angle_rad": 0.0, "stop_y_m": float(np.asarray(fm.tmesh.mesh.points)[tip, 1])}
    contact["stop_reason"] = None
    reached = np.asarray(reached, float)
    p_c = 0.0
    if theta_c > 0:
        pf, af, _ = path
        if pf.size == 0 or pf[0] > 0:  # the unloaded state brackets the contact from below
            pf, af = np.r_[0.0, pf], np.r_[0.0, af]
        above = np.flatnonzero(af >= theta_c)
        if above.size == 0:  # the free tube never reaches the load cell inside the ramp
            contact.update(pressure_Pa=None, angle_rad=None, stop_y_m=None, stop_drift_m=None)
            return np.where(np.isfinite(reached), 0.0, np.nan), contact
        k = int(above[0])
        lo, hi = (float(pf[k - 1]), float(af[k - 1])), (float(pf[k]), float(af[k]))
        a_now = 0.0
        try:
            for _ in range(12):
                p_next = lo[0] + (theta_c - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
                if p_next > p_c:
                    ramp(
                        fm.items,
                        fm.field,
                        fm.pressure,
                        [p_next],
                        fm.free_bounds,
                        lambda *a: None,
                        tol=tol,
                        start_Pa=p_c,
                        **steps,
                    )
                    p_c = p_next
                a_now = measures.tip_angle(fm, measures.positions(fm))
                if abs(a_now - theta_c) <= CONTACT_RTOL * theta_c:
                    break
                if a_now < theta_c:
                    lo = (p_c, a_now)
                else:  # not expected (convex rise); the contact then sits a little past theta_c
                    break
        except ModelError as exc:
            contact["stop_reason"] = f"free stage: {exc}"
            return np.where(reached <= p_c, 0.0, np.nan), contact
        x = measures.positions(fm)
        contact.update(pressure_Pa=p_c, angle_rad=float(a_now), stop_y_m=float(x[tip, 1]))
    out[p_c] = 0.0

    y_stop = contact["stop_y_m"]
    contact["stop_drift_m"] = 0.0

    def record(p_now, field, _res):
        out[p_now] = max(measures.stop_reaction_N(fm), 0.0)
        # the stop holds the tip's height (a check: the prescribed value is kept through every Newton step)
        drift = abs(float(measures.positions(fm)[tip, 1]) - y_stop)
        contact["stop_drift_m"] = max(contact["stop_drift_m"], drift)

    later = p[p > p_c * (1 + 1e-12)]
    if later.size:
        try:
            fm.hold_stop()
            ramp(fm.items, fm.field, fm.pressure, later, fm.bounds, record, tol=tol, start_Pa=p_c, **steps)
        except ModelError as exc:
            contact["stop_reason"] = str(exc)
    forces = np.array([0.0 if q <= p_c else out.get(float(q), np.nan) for q in reached])
    return forces, contact


def _model_dict(model, design):
    d = model.to_dict() if hasattr(model, "to_dict") else {"model": type(model).__name__}
    d.setdefault("source", getattr(model, "source", None) or design.model_source())
    return d
