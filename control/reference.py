"""Reference solution of the same drive equations with ``scipy.integrate.solve_ivp``.

Used to verify the fixed-step loop (:mod:`control.plant`): the valve commands of a fixed-step run (the
model-based controller is open loop, so its commands do not depend on the plant) are replayed here. The
valve openings are piecewise linear in time (:mod:`control.valve`); they are traced on a fine grid
(``trace_dt``, default 10 us, on which the default timings' breakpoints fall exactly) and the integration
is split at every breakpoint so the adaptive integrator (RK45, tight tolerances) never steps over a kink.
The pressure switch is handled by terminal events. States: ``V_A, V_S, V_T, motor speed``.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from control import plant
from control.actuator import Actuator, interp_extrap, paper_actuator
from control.orifice import orifice_flow_scalar
from control.params import DriveParams
from control.valve import V_OP, V_SIZE, valve_init, valve_step
from hea_core.errors import ModelError, ParameterError


@njit(cache=True)
def _trace(cmd, n_sub, dt, tim):
    vs = np.zeros(V_SIZE)
    valve_init(vs, 0, 0.0)
    n = cmd.shape[0] * n_sub
    op = np.empty(n + 1)
    op[0] = 0.0
    k = 0
    for i in range(cmd.shape[0]):
        for _ in range(n_sub):
            valve_step(vs, 0, cmd[i], k * dt, dt, tim[0], tim[1], tim[2], tim[3], tim[4])
            k += 1
            op[k] = vs[V_OP]
    return op


def valve_knots(cmd, tick_s, timing, trace_dt=1e-5):
    """Breakpoints ``(t, op)`` of the opening for per-tick commands ``cmd`` (0/1) from t = 0."""
    n_sub = int(round(tick_s / trace_dt))
    if n_sub < 1 or abs(n_sub * trace_dt - tick_s) > 1e-12:
        raise ParameterError("trace_dt", trace_dt, f"a divisor of the tick {tick_s} s")
    op = _trace(np.ascontiguousarray(cmd, dtype=float), n_sub, trace_dt, timing.as_array())
    t = np.arange(op.size) * trace_dt
    d2 = np.abs(np.diff(op, 2))
    keep = np.concatenate([[True], d2 > 1e-12, [True]])
    return t[keep], op[keep]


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
    prm = params.pack()
    cmd = np.asarray(commands, dtype=float)
    n = cmd.shape[0]
    T = n * tick_s
    th, oh = valve_knots(cmd[:, 0], tick_s, params.valve_hp)
    tl, ol = valve_knots(cmd[:, 1], tick_s, params.valve_lp)
    knots = np.union1d(th, tl)
    if p_S0 is None:
        p_S0 = params.switch_off_Pa - 0.5 * params.switch_band_Pa
    vs0, _ = plant.supply_volume(float(p_S0), prm)
    y = np.array([float(act.volume(p_A0)), vs0, params.tank_fill_m3, 1.0 if p_S0 < params.switch_off_Pa else 0.0])
    sw = y[3]
    ps_guess = [float(p_S0)]
    ptr, kvh, kvl = params.p_tr_Pa, params.kv_hp, params.kv_lp
    qmax, pstall, phyd = (
        params.pump_q_max_m3_per_s,
        params.pump_p_stall_Pa,
        params.motor_power_W * params.pump_efficiency,
    )
    tau = params.motor_tau_s
    p_on = params.switch_off_Pa - params.switch_band_Pa

    def supply_p(vs):
        p = plant.supply_pressure(vs, ps_guess[0], prm)
        p = plant.supply_pressure(vs, p, prm)  # polish to well below the fixed-step loop's accuracy
        ps_guess[0] = p
        return p

    def rhs(t, yy, swv, seg):
        t0, t1, h0, h1, l0, l1 = seg
        f = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        op_h = h0 + (h1 - h0) * f
        op_l = l0 + (l1 - l0) * f
        pa = float(interp_extrap(yy[0], act.volume_m3, act.pressure_Pa))
        ps = supply_p(yy[1])
        qh = op_h * orifice_flow_scalar(kvh, ps, pa, ptr)
        ql = op_l * orifice_flow_scalar(kvl, pa, params.p_tank_Pa, ptr)
        qp = 0.0
        if yy[3] > 0 and yy[2] > 0:
            qp = yy[3] * max(0.0, min(qmax * (1 - ps / pstall), phyd / max(ps, 1.0)))
        return [qh - ql, qp - qh, ql - qp, (swv - yy[3]) / tau]

    def ev_off(t, yy, swv, seg):
        return supply_p(yy[1]) - params.switch_off_Pa if swv > 0.5 else 1.0

    def ev_on(t, yy, swv, seg):
        return supply_p(yy[1]) - p_on if swv < 0.5 else 1.0

    ev_off.terminal = True
    ev_off.direction = 1
    ev_on.terminal = True
    ev_on.direction = -1

    dense = []
    nfev = 0
    for i in range(knots.size - 1):
        a, b = knots[i], knots[i + 1]
        seg = (
            a,
            b,
            float(np.interp(a, th, oh)),
            float(np.interp(b, th, oh)),
            float(np.interp(a, tl, ol)),
            float(np.interp(b, tl, ol)),
        )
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
    pa = interp_extrap(Y[:, 0], act.volume_m3, act.pressure_Pa)
    ps = np.array([plant.supply_pressure(v, params.switch_off_Pa, prm) for v in Y[:, 1]])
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
