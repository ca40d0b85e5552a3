"""An independent reference solution of the drive with ``scipy.integrate.solve_ivp``.

It shares no code with the compiled plant (:mod:`control.plant.loop`, :mod:`control.components`): every law is
written again here, from the equations, in plain Python, so that agreement between the two means the
fixed-step loop solves the equations (not that one implementation agrees with itself):

* orifice, eq. (1): :func:`orifice`;
* valve armature (delay, movement at constant speed, sticking at the end stops): the opening is traced
  *event by event* from the command edges (:func:`armature_knots`), not stepped in time as the plant does;
* pump with DC-motor lag: ``Q_P = s max(0, min(Q_max (1 - p_S/p_stall), eta P / p_S))``,
  ``ds/dt = (sw - s)/tau`` integrated by the ODE solver (the plant discretises it exactly);
* pressure switch: terminal events at ``p_off`` (while on) and ``p_off - band`` (while off);
* accumulator and line: ``V_S(p) = V_line p / beta + V_gas0 (1 - (p0_abs / p_abs)^(1/n))``, inverted by a
  bracketing root finder (:func:`supply_pressure`; the plant uses Newton steps from the last pressure);
* actuator ``p_A = f(V_A)`` by its table with linear extrapolation (:func:`actuator_pressure`);
* nodes ``dV_A/dt = Q_HP - Q_LP``, ``dV_S/dt = Q_P - Q_HP``, ``dV_T/dt = Q_LP - Q_P``.

The valve commands of a fixed-step run are replayed (the model-based controller is open loop, so its
commands do not depend on the plant). The openings are piecewise linear in time; the integration (RK45,
tight tolerances) is split at every breakpoint, so the adaptive step never crosses a kink.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from control.models.actuator import Actuator, paper_actuator
from control.plant.params import P_ATM, DriveParams, ValveTiming
from hea_core.errors import ModelError


def orifice(kv: float, p1: float, p2: float, p_tr: float) -> float:
    """Eq. (1) with op = 1 (m^3/s), written out again."""
    dp = p1 - p2
    if abs(dp) > p_tr:
        return math.copysign(kv * math.sqrt(abs(dp)), dp)
    return kv * dp / (2.0 * math.sqrt(p_tr)) * (3.0 - abs(dp) / p_tr)


def armature_knots(commands, tick_s: float, timing: ValveTiming):
    """Breakpoints ``(t, op)`` of one valve's opening for per-tick 0/1 ``commands`` from rest (closed).

    Rules (the armature model of the paper's reference, as :mod:`control.components.valve` states them):
    a command edge at ``t_e`` schedules a movement toward the new command at ``t_e + delay`` (opening or
    closing delay), replacing any movement still pending; the armature moves at constant speed, a full
    stroke in the opening or closing movement time, and may reverse in mid-stroke; after reaching an end
    stop (op = 0 or 1) it stays at least the sticking time. Discontinuities (zero movement time) appear as
    two knots at the same time.
    """
    d_open, m_open, d_close, m_close, stick = (
        timing.delay_open_s,
        timing.move_open_s,
        timing.delay_close_s,
        timing.move_close_s,
        timing.stick_s,
    )
    edges = []
    last = 0
    for k, u in enumerate(np.asarray(commands, dtype=int).tolist()):
        if u != last:
            edges.append((k * tick_s, u))
            last = u
    t, op, target, arrive = 0.0, 0.0, 0.0, -math.inf
    pending = None  # (target, earliest start)
    knots = [(0.0, 0.0)]
    ei = 0
    inf = math.inf
    for _ in range(20 * (len(edges) + 2)):
        t_edge = edges[ei][0] if ei < len(edges) else inf
        t_arrive = inf
        if op != target:
            tm = m_open if target > op else m_close
            t_arrive = t + abs(target - op) * tm
        t_start = inf
        if pending is not None:
            ts = pending[1]
            if op in (0.0, 1.0):
                ts = max(ts, arrive + stick)
            t_start = max(ts, t)
        tn = min(t_edge, t_arrive, t_start)
        if tn == inf:
            break
        if op != target:
            tm = m_open if target > op else m_close
            step = (tn - t) / tm
            op = min(target, op + step) if target > op else max(target, op - step)
        t = tn
        if tn == t_arrive:
            op = target
            arrive = t
            knots.append((t, op))
        elif tn == t_edge:
            u = edges[ei][1]
            pending = (float(u), t + (d_open if u else d_close))
            ei += 1
        else:
            target = pending[0]
            pending = None
            knots.append((t, op))
            if op != target and (m_open if target > op else m_close) == 0.0:
                op = target
                arrive = t
                knots.append((t, op))
    else:  # pragma: no cover - the loop has far more iterations than events
        raise ModelError("armature trace did not finish")
    t_k = np.array([k[0] for k in knots])
    op_k = np.array([k[1] for k in knots])
    return t_k, op_k


def _right(t_k, op_k, a):
    """Opening just after time ``a`` on the piecewise-linear trace."""
    j = int(np.searchsorted(t_k, a, side="right")) - 1
    if j >= t_k.size - 1:
        return float(op_k[-1])
    return float(op_k[j] + (op_k[j + 1] - op_k[j]) * (a - t_k[j]) / (t_k[j + 1] - t_k[j]))


def _left(t_k, op_k, b):
    """Opening just before time ``b``."""
    j = int(np.searchsorted(t_k, b, side="left"))
    if j >= t_k.size:
        return float(op_k[-1])
    if j == 0:
        return float(op_k[0])
    return float(op_k[j - 1] + (op_k[j] - op_k[j - 1]) * (b - t_k[j - 1]) / (t_k[j] - t_k[j - 1]))


def supply_volume(p: float, params: DriveParams) -> float:
    """Fluid stored in the supply node at gauge pressure ``p`` (m^3): line plus polytropic accumulator."""
    v = params.line_volume_m3 / params.line_bulk_modulus_Pa * p
    p_abs, p0_abs = p + P_ATM, params.acc_precharge_Pa + P_ATM
    if p_abs > p0_abs:
        v += params.acc_gas_volume_m3 * (1.0 - (p0_abs / p_abs) ** (1.0 / params.acc_polytropic_n))
    return v


def supply_pressure(v: float, params: DriveParams) -> float:
    """Gauge pressure at which the node stores ``v`` (m^3), by Brent's method on a bracket."""
    lo, hi = -P_ATM * 0.99, 10e6
    f = lambda p: supply_volume(p, params) - v  # noqa: E731
    if f(lo) > 0:
        return lo
    return brentq(f, lo, hi, xtol=1e-6, rtol=1e-14)


def actuator_pressure(v, act: Actuator):
    """``p_A = f(V_A)`` from the actuator's table with linear extrapolation (Pa)."""
    V, P = act.volume_m3, act.pressure_Pa
    v = np.asarray(v, dtype=float)
    p = np.interp(v, V, P)
    p = np.where(v < V[0], P[0] + (P[1] - P[0]) / (V[1] - V[0]) * (v - V[0]), p)
    p = np.where(v > V[-1], P[-1] + (P[-1] - P[-2]) / (V[-1] - V[-2]) * (v - V[-1]), p)
    return p


def _actuator_volume(p: float, act: Actuator) -> float:
    return brentq(lambda v: float(actuator_pressure(v, act)) - p, -1e-3, 1e-3, xtol=1e-18, rtol=1e-14)


def simulate_reference(
    commands,
    tick_s,
    params: DriveParams | None = None,
    actuator: Actuator | None = None,
    p_A0=0.0,
    p_S0=None,
    rtol=1e-9,
    out_times=None,
):
    """Replay per-tick commands ``commands`` (n x 2: HP, LP) from rest with solve_ivp.

    Returns a dict of arrays at ``out_times`` (default: tick ends): ``time_s``, ``pressure_Pa``,
    ``supply_Pa``, ``volume_m3`` and the number of right-hand-side evaluations ``nfev``.
    """
    params = (params or DriveParams()).validate()
    act = actuator or paper_actuator()
    cmd = np.asarray(commands, dtype=float)
    n = cmd.shape[0]
    th, oh = armature_knots(cmd[:, 0], tick_s, params.valve_hp)
    tl, ol = armature_knots(cmd[:, 1], tick_s, params.valve_lp)
    T = n * tick_s
    knots = np.union1d(np.union1d(th, tl), [0.0, T])
    knots = knots[knots <= T]
    if p_S0 is None:
        p_S0 = params.switch_off_Pa - 0.5 * params.switch_band_Pa
    y = np.array([_actuator_volume(float(p_A0), act), supply_volume(float(p_S0), params), params.tank_fill_m3, 0.0])
    sw = 1.0 if p_S0 < params.switch_off_Pa else 0.0
    y[3] = sw
    p_on = params.switch_off_Pa - params.switch_band_Pa
    hyd = params.motor_power_W * params.pump_efficiency

    def rhs(t, yy, swv, seg):
        # a segment of piecewise-linear openings: its start and end times and the openings there
        t_start, t_end, hp_start, hp_end, lp_start, lp_end = seg
        f = (t - t_start) / (t_end - t_start)
        op_h = hp_start + (hp_end - hp_start) * f
        op_l = lp_start + (lp_end - lp_start) * f
        pa = float(actuator_pressure(yy[0], act))
        ps = supply_pressure(yy[1], params)
        qh = op_h * orifice(params.kv_hp, ps, pa, params.p_tr_Pa)
        ql = op_l * orifice(params.kv_lp, pa, params.p_tank_Pa, params.p_tr_Pa)
        qp = 0.0
        if yy[3] > 0 and yy[2] > 0:
            qp = yy[3] * max(0.0, min(params.pump_q_max_m3_per_s * (1 - ps / params.pump_p_stall_Pa), hyd / ps))
        return [qh - ql, qp - qh, ql - qp, (swv - yy[3]) / params.motor_tau_s]

    def ev_off(t, yy, swv, seg):
        return supply_pressure(yy[1], params) - params.switch_off_Pa if swv > 0.5 else 1.0

    def ev_on(t, yy, swv, seg):
        return supply_pressure(yy[1], params) - p_on if swv < 0.5 else 1.0

    ev_off.terminal = True
    ev_off.direction = 1
    ev_on.terminal = True
    ev_on.direction = -1

    dense = []
    nfev = 0
    for a, b in zip(knots[:-1], knots[1:]):
        if b - a < 1e-15:
            continue
        seg = (a, b, _right(th, oh, a), _left(th, oh, b), _right(tl, ol, a), _left(tl, ol, b))
        ta = a
        while ta < b - 1e-15:
            sol = solve_ivp(
                rhs,
                (ta, b),
                y,
                method="RK45",
                rtol=rtol,
                atol=[1e-15, 1e-13, 1e-12, 1e-9],
                args=(sw, seg),
                events=(ev_off, ev_on),
                dense_output=True,
            )
            if sol.status < 0:
                raise ModelError(f"solve_ivp failed at t={ta:.6f} s: {sol.message}")
            nfev += sol.nfev
            y = sol.y[:, -1].copy()
            dense.append((ta, sol.t[-1], sol.sol))
            if sol.status == 1:
                sw = 0.0 if sw > 0.5 else 1.0
                ta = sol.t[-1] + 1e-12
            else:
                ta = b
    if out_times is None:
        out_times = (np.arange(n) + 1) * tick_s
    out_times = np.asarray(out_times, dtype=float)
    Y = np.empty((out_times.size, 4))
    j = 0
    for k, t in enumerate(out_times):
        while j < len(dense) - 1 and t > dense[j][1]:
            j += 1
        Y[k] = dense[j][2](min(max(t, dense[j][0]), dense[j][1]))
    pa = actuator_pressure(Y[:, 0], act)
    ps = np.array([supply_pressure(v, params) for v in Y[:, 1]])
    if not np.all(np.isfinite(pa)):
        raise ModelError("reference solution produced non-finite pressures")
    return {
        "time_s": out_times,
        "pressure_Pa": np.asarray(pa),
        "supply_Pa": ps,
        "volume_m3": Y[:, 0],
        "nfev": nfev,
        "T": T,
    }
