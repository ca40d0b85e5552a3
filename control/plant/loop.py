"""The drive assembled from its components: the compiled fixed-step loop.

Nodes (pressures gauge, Pa; volumes m^3)::

    tank --pump--> supply node (accumulator + line) --HP valve--> actuator --LP valve--> tank

States are the stored *volumes* (actuator added volume ``V_A``, supply-node fluid ``V_S``, tank fluid
``V_T``); pressures are algebraic functions of them, so volume is conserved to rounding. Each law is one
component (:mod:`control.components`), each step runs them in this order:

1. valve armatures (:mod:`~control.components.valve`): the exact mean opening over the step;
2. orifice flows, eq. (1) (:mod:`~control.components.orifice`): ``Q_HP = op_HP Q(Kv_HP; p_S, p_A)``,
   ``Q_LP = op_LP Q(Kv_LP; p_A, p_T)``, pressures at the step start;
3. pump delivery (:mod:`~control.components.pump`), nothing from an empty tank
   (:mod:`~control.components.tank`);
4. node updates (explicit Euler): actuator ``dV_A/dt = Q_HP - Q_LP``, ``p_A = f(V_A)``
   (:mod:`~control.components.actuator`); supply ``dV_S/dt = Q_P - Q_HP`` with the accumulator's inverse
   (:mod:`~control.components.accumulator`); tank ``dV_T/dt = Q_LP - Q_P``;
5. pressure switch on the new supply pressure (:mod:`~control.components.pressure_switch`) and the motor's
   speed lag toward it.

Compared with the independent solve_ivp reference (:mod:`control.plant.reference`) the largest pressure
deviation over the paper's chirp is reported in perf.

The loop advances in *ticks* of ``steps_per_tick`` steps with the valve commands held; one log row per
tick. Modes: 0 = commands given per tick; 1 = the model-based pressure controller
(:func:`control.laws.model_based.model_based_step`) decides every ``decim`` ticks.

Cached on disk with :func:`hea_core.numbacache.dependency_cache`: these kernels inline the components'
laws from other modules, and numba's own cache is keyed on the defining file only (it would not see a
change to a component), so their stamp covers every source file of ``control`` and ``hea_core``.
:func:`control.warmup.warm_up` compiles (or loads) all of it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from control.components.accumulator import supply_node, supply_volume
from control.components.actuator import actuator_node, actuator_pressure
from control.components.orifice import orifice_q
from control.components.pressure_switch import switch_state
from control.components.pump import motor_speed, pump_flow
from control.components.tank import tank_step, tank_supplies
from control.components.valve import V_OP, V_SIZE, valve_at_rest, valve_init, valve_step
from control.laws.model_based import model_based_step
from control.plant.params import (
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
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))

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

# model-based controller parameters (C) and state (CS); see control.controllers.mbc
(C_KV_HP, C_KV_LP, C_PTR, C_PS, C_PT, C_TOL, C_USE_PS, C_T) = range(8)
C_SIZE = 8
(CS_VHAT, CS_PHAT, CS_UHP, CS_ULP, CS_TICK) = range(5)
CS_SIZE = 5


def init_state(x, prm, aV, aP, p_A0, p_S0, t0):
    """Rest state: valves closed, actuator at ``p_A0``, supply at ``p_S0`` with the motor on if below
    the switch's upper limit. The tank fill ``x[X_VT]`` is left as the caller set it. (Plain Python over the
    components' compiled laws: it runs once per drive, so it need not be compiled with the loop.)"""
    x[X_T0] = t0
    x[X_STEP] = 0.0
    # the table is monotone, so the swapped table is its inverse
    va, i = actuator_pressure(p_A0, aP, aV, 0.0)
    x[X_VA] = va
    x[X_PA], x[X_AIDX] = actuator_pressure(va, aV, aP, i)
    vs, _ = supply_volume(p_S0, prm[P_CLINE], prm[P_VGAS], prm[P_PRE_ABS], prm[P_NPOLY], prm[P_PATM])
    x[X_VS] = vs
    x[X_PS] = p_S0
    x[X_SW] = 1.0 if p_S0 < prm[P_SWOFF] else 0.0
    x[X_SPEED] = x[X_SW]
    valve_init(x, np.int64(X_VHP), 0.0)
    valve_init(x, np.int64(X_VLP), 0.0)
    x[X_CUM_HP] = 0.0
    x[X_CUM_LP] = 0.0
    x[X_CUM_P] = 0.0


@njit(cache=CACHE)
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
    c_line = prm[P_CLINE]
    v_gas = prm[P_VGAS]
    p_pre = prm[P_PRE_ABS]
    n_poly = prm[P_NPOLY]
    p_atm = prm[P_PATM]
    h0, h1, h2, h3, h4 = prm[P_VHP], prm[P_VHP + 1], prm[P_VHP + 2], prm[P_VHP + 3], prm[P_VHP + 4]
    l0, l1, l2, l3, l4 = prm[P_VLP], prm[P_VLP + 1], prm[P_VLP + 2], prm[P_VLP + 3], prm[P_VLP + 4]
    # the valve blocks' offsets as int64, not literals: a literal would compile a valve_step for each
    o_hp, o_lp = np.int64(X_VHP), np.int64(X_VLP)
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
    # commands are held for the whole call, so a valve that has come to rest at its command stays there,
    # fully at that end stop for every later step: skip its armature model from then on (most steps)
    rest_hp = False
    rest_lp = False
    op_hp = 0.0
    op_lp = 0.0
    for _ in range(n):
        t = t0 + step * dt
        if rest_hp:
            op_hp = u_hp
        else:
            op_hp = valve_step(x, o_hp, u_hp, t, dt, h0, h1, h2, h3, h4)
            rest_hp = valve_at_rest(x, o_hp, u_hp)
        if rest_lp:
            op_lp = u_lp
        else:
            op_lp = valve_step(x, o_lp, u_lp, t, dt, l0, l1, l2, l3, l4)
            rest_lp = valve_at_rest(x, o_lp, u_lp)
        q_hp = 0.0
        if op_hp > 0.0:
            q_hp = op_hp * orifice_q(kv_hp, ps, pa, ptr)
        q_lp = 0.0
        if op_lp > 0.0:
            q_lp = op_lp * orifice_q(kv_lp, pa, p_tank, ptr)
        q_p = 0.0
        if speed > 0.0 and tank_supplies(vt):
            q_p = pump_flow(speed, ps, qmax, pstall, phyd)
        va, pa, aidx = actuator_node(va, pa, aidx, q_hp, q_lp, dt, aV, aP)
        vs, ps = supply_node(vs, ps, q_p, q_hp, dt, c_line, v_gas, p_pre, n_poly, p_atm)
        vt = tank_step(vt, q_lp, q_p, dt)
        c_hp += q_hp * dt
        c_lp += q_lp * dt
        c_p += q_p * dt
        sw = switch_state(sw, ps, sw_off, sw_on)
        speed = motor_speed(speed, sw, alpha)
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


@njit(cache=CACHE)
def mbc_decide(x, C, cV, cP, cs, p_ref):
    """Schedule one decision of the model-based controller (the law is
    :func:`control.laws.model_based.model_based_step`) and store it in the controller state ``cs``."""
    ps = x[X_PS] if C[C_USE_PS] > 0.5 else C[C_PS]
    choice, v_hat, p_hat = model_based_step(
        p_ref, cs[CS_VHAT], cs[CS_PHAT], ps, C[C_PT], C[C_KV_HP], C[C_KV_LP], C[C_PTR], C[C_T], C[C_TOL], cV, cP
    )
    cs[CS_VHAT] = v_hat
    cs[CS_PHAT] = p_hat
    cs[CS_UHP] = 1.0 if choice == 1 else 0.0
    cs[CS_ULP] = 1.0 if choice == 2 else 0.0


@njit(cache=CACHE, inline="always")
def log_row(log, k, x, prm, ohp, olp, u_hp, u_lp, p_ref, p_hat, qp):
    """Row ``k`` of a tick log (LOG_COLUMNS) from the state after the tick and its mean valve openings."""
    log[k, L_T] = x[X_T0] + x[X_STEP] * prm[P_DT]
    log[k, L_PA] = x[X_PA]
    log[k, L_PS] = x[X_PS]
    log[k, L_VA] = x[X_VA]
    log[k, L_OPHP] = ohp
    log[k, L_OPLP] = olp
    log[k, L_UHP] = u_hp
    log[k, L_ULP] = u_lp
    log[k, L_PREF] = p_ref
    log[k, L_PHAT] = p_hat
    log[k, L_SW] = x[X_SW]
    log[k, L_QP] = qp


@njit(cache=CACHE)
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
        p_ref = ref[k] if mode == 1 else math.nan
        log_row(log, k, x, prm, ohp, olp, u_hp, u_lp, p_ref, cs[CS_PHAT] if mode == 1 else math.nan, qp)


@njit(cache=CACHE)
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
    "mbc_decide",
    "V_OP",
]
