"""The drive's equations and the compiled fixed-step loop.

Nodes (pressures gauge, Pa; volumes m^3)::

    tank --pump--> supply node (accumulator + line) --HP valve--> actuator --LP valve--> tank

States are the stored *volumes* (actuator added volume ``V_A``, supply-node fluid ``V_S``, tank fluid
``V_T``); pressures are algebraic functions of them, so volume is conserved to rounding:

    dV_A/dt = Q_HP - Q_LP,   dV_S/dt = Q_P - Q_HP,   dV_T/dt = Q_LP - Q_P

* ``Q_HP = op_HP Q(Kv_HP; p_S, p_A)``, ``Q_LP = op_LP Q(Kv_LP; p_A, p_T)``: the paper's eq. (1)
  (:mod:`control.orifice`), with the step's exact mean opening from the armature model
  (:mod:`control.valve`).
* Actuator ``p_A = f(V_A)``: table with linear extrapolation (the paper's ``C_A V_A`` is a 2-point table).
* Supply node: line compliance plus a gas-charged accumulator (polytropic, ``p V^n = const``, absolute
  pressures; fluid enters only above the precharge)::

      V_S(p) = V_line p / beta + V_gas0 (1 - ((p0 + p_atm) / (p + p_atm))^(1/n))   (second term if p > p0)

  inverted by Newton from the previous step's pressure.
* Pump: DC motor with first-order speed ``s`` (``ds/dt = (sw - s) / tau``, exact discretisation) and
  delivery ``Q_P = s min(Q_max (1 - p_S / p_stall), eta P / p_S)`` (a diaphragm pump's falling line, capped
  by the motor's 36 W); no delivery from an empty tank.
* Pressure switch: motor off when ``p_S >= p_off``, on again when ``p_S <= p_off - band`` (hysteresis).

Integration: explicit Euler on the volumes with step ``dt`` (default 0.1 ms); the valve openings are
integrated exactly within each step, the pressures are taken at the step start. Compared with solve_ivp
(:mod:`control.reference`) the largest pressure deviation over the paper's chirp is reported in perf.

The loop advances in *ticks* of ``steps_per_tick`` steps with the valve commands held; one log row per
tick. Modes: 0 = commands given per tick; 1 = the model-based pressure controller of Section III-C
(:mod:`control.mbc`) decides every ``decim`` ticks.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from control.orifice import orifice_flow_scalar
from control.params import (
    P_CLINE,
    P_DT,
    P_KV_HP,
    P_KV_LP,
    P_MTAU,
    P_NPOLY,
    P_PATM,
    P_PHYD,
    P_PRE_ABS,
    P_PSTALL,
    P_PTANK,
    P_PTR,
    P_QMAX,
    P_SWOFF,
    P_SWON,
    P_VGAS,
    P_VHP,
    P_VLP,
)
from control.valve import V_OP, V_PENDING, V_SIZE, V_TARGET, V_ULAST, valve_init, valve_step

# state vector offsets
(X_T0, X_STEP, X_VA, X_VS, X_VT, X_PA, X_PS, X_SW, X_SPEED, X_AIDX) = range(10)
X_VHP = 10
X_VLP = X_VHP + V_SIZE
X_CUM_HP = X_VLP + V_SIZE  # integral of Q_HP dt (m^3)
X_CUM_LP = X_CUM_HP + 1  # integral of Q_LP dt
X_CUM_P = X_CUM_HP + 2  # integral of Q_P dt
X_SIZE = X_CUM_HP + 3

# log columns (one row per tick, values at the tick's end; openings and pump flow are tick means)
LOG_COLUMNS = (
    "time_s",
    "pressure_Pa",
    "supply_Pa",
    "volume_m3",
    "op_hp",
    "op_lp",
    "u_hp",
    "u_lp",
    "p_ref_Pa",
    "p_hat_Pa",
    "motor_on",
    "pump_flow_m3_per_s",
)
(L_T, L_PA, L_PS, L_VA, L_OPHP, L_OPLP, L_UHP, L_ULP, L_PREF, L_PHAT, L_SW, L_QP) = range(12)
L_SIZE = 12

# model-based controller parameters (C) and state (CS); see control.mbc
(C_KV_HP, C_KV_LP, C_PTR, C_PS, C_PT, C_TOL, C_USE_PS, C_T) = range(8)
C_SIZE = 8
(CS_VHAT, CS_PHAT, CS_UHP, CS_ULP, CS_TICK) = range(5)
CS_SIZE = 5


@njit(cache=True, inline="always")
def table_eval(x, xp, fp, hint):
    """Piecewise-linear table with linear extrapolation; ``hint`` is the last segment index (warm start)."""
    n = xp.shape[0]
    i = int(hint)
    if i < 0:
        i = 0
    if i > n - 2:
        i = n - 2
    while i > 0 and x < xp[i]:
        i -= 1
    while i < n - 2 and x > xp[i + 1]:
        i += 1
    s = (fp[i + 1] - fp[i]) / (xp[i + 1] - xp[i])
    return fp[i] + s * (x - xp[i]), i


@njit(cache=True, inline="always")
def supply_volume(p, prm):
    """Fluid stored in the supply node at gauge pressure ``p`` (m^3) and its derivative dV/dp."""
    v = prm[P_CLINE] * p
    dv = prm[P_CLINE]
    pa = p + prm[P_PATM]
    if pa > prm[P_PRE_ABS]:
        inv_n = 1.0 / prm[P_NPOLY]
        ratio = (prm[P_PRE_ABS] / pa) ** inv_n
        v += prm[P_VGAS] * (1.0 - ratio)
        dv += prm[P_VGAS] * inv_n * ratio / pa
    return v, dv


@njit(cache=True, inline="always")
def supply_pressure(vs, p_guess, prm):
    """Invert :func:`supply_volume` by Newton from ``p_guess``. From the previous step's pressure one
    iteration leaves an error of about 1.2e-6 dp^2 / Pa (< 0.05 Pa for dp < 200 Pa), which the next step's
    iteration removes (the volume, not the pressure, is the state), so it stops there."""
    p = p_guess
    for _ in range(12):
        v, dv = supply_volume(p, prm)
        dp = (vs - v) / dv
        p += dp
        if abs(dp) < 200.0:
            break
    return p


@njit(cache=True)
def init_state(x, prm, aV, aP, p_A0, p_S0, t0):
    """Rest state: valves closed, actuator at ``p_A0``, supply at ``p_S0`` with the motor on if below
    the switch's upper limit. The tank fill ``x[X_VT]`` is left as the caller set it."""
    x[X_T0] = t0
    x[X_STEP] = 0.0
    # the table is monotone, so the swapped table is its inverse
    va, i = table_eval(p_A0, aP, aV, 0.0)
    x[X_VA] = va
    x[X_PA], x[X_AIDX] = table_eval(va, aV, aP, i)
    vs, _ = supply_volume(p_S0, prm)
    x[X_VS] = vs
    x[X_PS] = p_S0
    x[X_SW] = 1.0 if p_S0 < prm[P_SWOFF] else 0.0
    x[X_SPEED] = x[X_SW]
    valve_init(x, X_VHP, 0.0)
    valve_init(x, X_VLP, 0.0)
    x[X_CUM_HP] = 0.0
    x[X_CUM_LP] = 0.0
    x[X_CUM_P] = 0.0


@njit(cache=True, inline="always")
def _at_rest(x, o, u):
    return x[o + V_ULAST] == u and x[o + V_PENDING] < 0.0 and x[o + V_OP] == x[o + V_TARGET] and x[o + V_OP] == u


@njit(cache=True)
def plant_steps(x, prm, aV, aP, u_hp, u_lp, n, alpha):
    """``n`` Euler steps with commands held; returns (mean op_hp, mean op_lp, mean pump flow)."""
    dt = prm[P_DT]
    ptr = prm[P_PTR]
    kv_hp = prm[P_KV_HP]
    kv_lp = prm[P_KV_LP]
    p_tank = prm[P_PTANK]
    qmax = prm[P_QMAX]
    pstall = prm[P_PSTALL]
    phyd = prm[P_PHYD]
    sw_off = prm[P_SWOFF]
    sw_on = prm[P_SWON]
    h0, h1, h2, h3, h4 = prm[P_VHP], prm[P_VHP + 1], prm[P_VHP + 2], prm[P_VHP + 3], prm[P_VHP + 4]
    l0, l1, l2, l3, l4 = prm[P_VLP], prm[P_VLP + 1], prm[P_VLP + 2], prm[P_VLP + 3], prm[P_VLP + 4]
    # locals, not array slots, in the hot loop (the valve blocks stay in x)
    va = x[X_VA]
    vs = x[X_VS]
    vt = x[X_VT]
    pa = x[X_PA]
    ps = x[X_PS]
    sw = x[X_SW]
    speed = x[X_SPEED]
    aidx = x[X_AIDX]
    c_hp = x[X_CUM_HP]
    c_lp = x[X_CUM_LP]
    c_p = x[X_CUM_P]
    t0 = x[X_T0]
    step = x[X_STEP]
    s_hp = 0.0
    s_lp = 0.0
    s_qp = 0.0
    # commands are held for the whole call, so a valve that is at rest at its command stays there:
    # skip its armature model from then on (most steps)
    rest_hp = False
    rest_lp = False
    op_hp = x[X_VHP + V_OP]
    op_lp = x[X_VLP + V_OP]
    for _ in range(n):
        t = t0 + step * dt
        if not rest_hp:
            op_hp = valve_step(x, X_VHP, u_hp, t, dt, h0, h1, h2, h3, h4)
            rest_hp = _at_rest(x, X_VHP, u_hp)
        if not rest_lp:
            op_lp = valve_step(x, X_VLP, u_lp, t, dt, l0, l1, l2, l3, l4)
            rest_lp = _at_rest(x, X_VLP, u_lp)
        q_hp = 0.0
        if op_hp > 0.0:
            q_hp = op_hp * orifice_flow_scalar(kv_hp, ps, pa, ptr)
        q_lp = 0.0
        if op_lp > 0.0:
            q_lp = op_lp * orifice_flow_scalar(kv_lp, pa, p_tank, ptr)
        q_p = 0.0
        if speed > 0.0 and vt > 0.0:
            q1 = qmax * (1.0 - ps / pstall)
            q2 = phyd / max(ps, 1.0)
            q_p = speed * max(0.0, min(q1, q2))
        dva = (q_hp - q_lp) * dt
        va += dva
        vs += (q_p - q_hp) * dt
        vt += (q_lp - q_p) * dt
        c_hp += q_hp * dt
        c_lp += q_lp * dt
        c_p += q_p * dt
        if dva != 0.0:
            pa, aidx = table_eval(va, aV, aP, aidx)
        if q_hp != 0.0 or q_p != 0.0:
            ps = supply_pressure(vs, ps, prm)
        # switch hysteresis on the new supply pressure; motor speed relaxes toward the switch state
        if sw > 0.5:
            if ps >= sw_off:
                sw = 0.0
        elif ps <= sw_on:
            sw = 1.0
        if speed != sw:
            # within 1e-4 of its end speed the motor is taken as there (a coasting pump at 0.01 %
            # of full delivery moves < 0.1 kPa in the accumulator), which ends the supply updates sooner
            speed = sw + (speed - sw) * alpha
            if abs(speed - sw) < 1e-4:
                speed = sw
        step += 1.0
        s_hp += op_hp
        s_lp += op_lp
        s_qp += q_p
    x[X_VA] = va
    x[X_VS] = vs
    x[X_VT] = vt
    x[X_PA] = pa
    x[X_PS] = ps
    x[X_SW] = sw
    x[X_SPEED] = speed
    x[X_AIDX] = aidx
    x[X_CUM_HP] = c_hp
    x[X_CUM_LP] = c_lp
    x[X_CUM_P] = c_p
    x[X_STEP] = step
    # the sums of n openings can round a hair above 1
    return min(1.0, s_hp / n), min(1.0, s_lp / n), s_qp / n


@njit(cache=True)
def mbc_decide(x, C, cV, cP, cs, p_ref):
    """Section III-C: predict the pressure after each feasible combination over one controller period
    with the controller's own model (pressures held over the period), choose the nearest to the
    reference, hold both valves closed inside the tolerance; update the estimated volume and pressure."""
    T = C[C_T]
    ps = x[X_PS] if C[C_USE_PS] > 0.5 else C[C_PS]
    v_hat = cs[CS_VHAT]
    p_hat = cs[CS_PHAT]
    dv_hp = C[C_KV_HP] * orifice_flow_scalar(1.0, ps, p_hat, C[C_PTR]) * T
    dv_lp = -C[C_KV_LP] * orifice_flow_scalar(1.0, p_hat, C[C_PT], C[C_PTR]) * T
    choice = 0
    if abs(p_ref - p_hat) > C[C_TOL]:
        best = abs(p_ref - p_hat)
        p1, _ = table_eval(v_hat + dv_hp, cV, cP, 0.0)
        if abs(p_ref - p1) < best:
            best = abs(p_ref - p1)
            choice = 1
        p2, _ = table_eval(v_hat + dv_lp, cV, cP, 0.0)
        if abs(p_ref - p2) < best:
            choice = 2
    if choice == 1:
        v_hat += dv_hp
    elif choice == 2:
        v_hat += dv_lp
    cs[CS_VHAT] = v_hat
    cs[CS_PHAT], _ = table_eval(v_hat, cV, cP, 0.0)
    cs[CS_UHP] = 1.0 if choice == 1 else 0.0
    cs[CS_ULP] = 1.0 if choice == 2 else 0.0


@njit(cache=True)
def run_ticks(x, prm, aV, aP, mode, cmd, C, cV, cP, cs, ref, steps_per_tick, decim, log):
    """Advance ``log.shape[0]`` ticks. ``mode`` 0: ``cmd[k] = (u_hp, u_lp)``; 1: model-based control
    toward ``ref[k]`` deciding when ``cs[CS_TICK] % decim == 0``. Fills ``log`` (see LOG_COLUMNS)."""
    alpha = math.exp(-prm[P_DT] / prm[P_MTAU])
    nt = log.shape[0]
    for k in range(nt):
        if mode == 1:
            if int(cs[CS_TICK]) % decim == 0:
                mbc_decide(x, C, cV, cP, cs, ref[k])
            u_hp = cs[CS_UHP]
            u_lp = cs[CS_ULP]
            cs[CS_TICK] += 1.0
        else:
            u_hp = cmd[k, 0]
            u_lp = cmd[k, 1]
        ohp, olp, qp = plant_steps(x, prm, aV, aP, u_hp, u_lp, steps_per_tick, alpha)
        log[k, L_T] = x[X_T0] + x[X_STEP] * prm[P_DT]
        log[k, L_PA] = x[X_PA]
        log[k, L_PS] = x[X_PS]
        log[k, L_VA] = x[X_VA]
        log[k, L_OPHP] = ohp
        log[k, L_OPLP] = olp
        log[k, L_UHP] = u_hp
        log[k, L_ULP] = u_lp
        log[k, L_PREF] = ref[k] if mode == 1 else math.nan
        log[k, L_PHAT] = cs[CS_PHAT] if mode == 1 else math.nan
        log[k, L_SW] = x[X_SW]
        log[k, L_QP] = qp


@njit(cache=True)
def batch_mbc(prms, x0s, aVs, aPs, C, cV, cP, cs0, ref, steps_per_tick, decim, skip):
    """Monte-Carlo: run the model-based controller over ``ref`` for each plant variant (row of
    ``prms``/``x0s``/``aVs``/``aPs``); returns (rms error, max |error|, final V_A) per variant, errors (Pa)
    over the ticks from ``skip`` on, between reference and true actuator pressure."""
    nv = prms.shape[0]
    out = np.empty((nv, 3))
    nt = ref.shape[0]
    cs = np.empty(cs0.shape[0])
    for j in range(nv):
        x = x0s[j].copy()
        prm = prms[j]
        aV = aVs[j]
        aP = aPs[j]
        for i in range(cs0.shape[0]):
            cs[i] = cs0[i]
        alpha = math.exp(-prm[P_DT] / prm[P_MTAU])
        s2 = 0.0
        mx = 0.0
        cnt = 0
        for k in range(nt):
            if int(cs[CS_TICK]) % decim == 0:
                mbc_decide(x, C, cV, cP, cs, ref[k])
            cs[CS_TICK] += 1.0
            plant_steps(x, prm, aV, aP, cs[CS_UHP], cs[CS_ULP], steps_per_tick, alpha)
            if k >= skip:
                e = ref[k] - x[X_PA]
                s2 += e * e
                cnt += 1
                if abs(e) > mx:
                    mx = abs(e)
        out[j, 0] = math.sqrt(s2 / max(cnt, 1))
        out[j, 1] = mx
        out[j, 2] = x[X_VA]
    return out


__all__ = [
    "LOG_COLUMNS",
    "X_SIZE",
    "C_SIZE",
    "CS_SIZE",
    "init_state",
    "plant_steps",
    "run_ticks",
    "batch_mbc",
    "table_eval",
    "supply_volume",
    "supply_pressure",
    "V_OP",
]
