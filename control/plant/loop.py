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

The arrays are laid out by named blocks (:mod:`control.layout`): the parameters by
:data:`control.plant.params.PARAMS` (offsets ``P``), the state by :data:`STATE` (``X``), the log by
:data:`LOG` (``L``), the model-based controller's settings and state by the law's
:data:`control.laws.model_based.PARAMETERS` (``C``) and :data:`~control.laws.model_based.STATE` (``CS``).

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

from control.components import accumulator, actuator, pressure_switch, pump, tank, valve
from control.components.accumulator import supply_node, supply_volume
from control.components.actuator import actuator_node, actuator_pressure
from control.components.orifice import orifice_q
from control.components.pressure_switch import switch_state
from control.components.pump import motor_speed, pump_flow
from control.components.tank import tank_step, tank_supplies
from control.components.valve import valve_at_rest, valve_init, valve_step
from control.laws import model_based
from control.laws.model_based import model_based_step
from control.layout import Field, Layout
from control.plant.params import P
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))

#: the plant's state: the components' states, the clock and the volumes passed
STATE = Layout(
    "plant state",
    [
        Field("t0", "s", 0.0, "time of step 0"),
        Field("step", "1", 0.0, "steps since t0"),
        ("actuator", actuator.STATE),
        ("supply", accumulator.STATE),
        ("tank", tank.STATE),
        ("switch", pressure_switch.STATE),
        ("motor", pump.STATE),
        ("valve_hp", valve.STATE),
        ("valve_lp", valve.STATE),
        Field("passed_hp", "m^3", 0.0, "integral of Q_HP dt"),
        Field("passed_lp", "m^3", 0.0, "integral of Q_LP dt"),
        Field("passed_pump", "m^3", 0.0, "integral of Q_P dt"),
    ],
)
X = STATE.at
X_SIZE = STATE.size

#: one row a tick, values at the tick's end; openings and pump flow are the tick's means
LOG = Layout(
    "tick log",
    [
        Field("time_s", "s", None, "time at the tick's end"),
        Field("pressure_Pa", "Pa", None, "actuator pressure p_A"),
        Field("supply_Pa", "Pa", None, "supply pressure p_S"),
        Field("volume_m3", "m^3", None, "actuator added volume V_A"),
        Field("op_hp", "1", None, "HP valve's mean opening over the tick"),
        Field("op_lp", "1", None, "LP valve's mean opening over the tick"),
        Field("u_hp", "1", None, "HP command"),
        Field("u_lp", "1", None, "LP command"),
        Field("p_ref_Pa", "Pa", None, "pressure reference of the model-based controller (NaN without)"),
        Field("p_hat_Pa", "Pa", None, "its pressure estimate (NaN without)"),
        Field("motor_on", "1", None, "pressure switch state"),
        Field("pump_flow_m3_per_s", "m^3/s", None, "pump delivery, mean over the tick"),
    ],
)
L = LOG.at
L_SIZE = LOG.size
LOG_COLUMNS = LOG.names

#: offsets of the model-based controller's settings (C) and state (CS)
C = model_based.PARAMETERS.at
C_SIZE = model_based.PARAMETERS.size
CS = model_based.STATE.at
CS_SIZE = model_based.STATE.size


def init_state(x, params, table_volume, table_pressure, p_A0, p_S0, t0):
    """Rest state: valves closed, actuator at ``p_A0``, supply at ``p_S0`` with the motor on if below
    the switch's upper limit. The tank fill ``x[X.tank_volume]`` is left as the caller set it. (Plain Python
    over the components' compiled laws: it runs once per drive, so it need not be compiled with the loop.)"""
    x[X.t0] = t0
    x[X.step] = 0.0
    # the table is monotone, so the swapped table is its inverse
    va, i = actuator_pressure(p_A0, table_pressure, table_volume, 0.0)
    x[X.actuator_volume] = va
    x[X.actuator_pressure], x[X.actuator_table_index] = actuator_pressure(va, table_volume, table_pressure, i)
    vs, _ = supply_volume(
        p_S0,
        params[P.supply_line_compliance],
        params[P.supply_gas_volume],
        params[P.supply_precharge_abs],
        params[P.supply_polytropic_n],
        params[P.supply_p_atm],
    )
    x[X.supply_volume] = vs
    x[X.supply_pressure] = p_S0
    x[X.switch_on] = 1.0 if p_S0 < params[P.switch_p_off] else 0.0
    x[X.motor_speed] = x[X.switch_on]
    valve_init(x, np.int64(X.valve_hp), 0.0)
    valve_init(x, np.int64(X.valve_lp), 0.0)
    x[X.passed_hp] = 0.0
    x[X.passed_lp] = 0.0
    x[X.passed_pump] = 0.0


@njit(cache=CACHE)
def plant_steps(x, params, table_volume, table_pressure, u_hp, u_lp, n, alpha):
    """``n`` Euler steps with commands held; returns (mean op_hp, mean op_lp, mean pump flow)."""
    dt = params[P.dt]
    p_tr = params[P.orifice_p_tr]
    kv_hp = params[P.orifice_kv_hp]
    kv_lp = params[P.orifice_kv_lp]
    p_tank = params[P.tank_pressure]
    q_max = params[P.pump_q_max]
    p_stall = params[P.pump_p_stall]
    p_hyd = params[P.pump_p_hyd]
    p_off = params[P.switch_p_off]
    p_on = params[P.switch_p_on]
    c_line = params[P.supply_line_compliance]
    v_gas = params[P.supply_gas_volume]
    p_pre = params[P.supply_precharge_abs]
    n_poly = params[P.supply_polytropic_n]
    p_atm = params[P.supply_p_atm]
    hp_delay_open = params[P.valve_hp_delay_open]
    hp_move_open = params[P.valve_hp_move_open]
    hp_delay_close = params[P.valve_hp_delay_close]
    hp_move_close = params[P.valve_hp_move_close]
    hp_stick = params[P.valve_hp_stick]
    lp_delay_open = params[P.valve_lp_delay_open]
    lp_move_open = params[P.valve_lp_move_open]
    lp_delay_close = params[P.valve_lp_delay_close]
    lp_move_close = params[P.valve_lp_move_close]
    lp_stick = params[P.valve_lp_stick]
    # the valve blocks' offsets as int64, not literals: a literal would compile a valve_step for each
    o_hp, o_lp = np.int64(X.valve_hp), np.int64(X.valve_lp)
    # locals, not array slots, in the hot loop (the valve blocks stay in x)
    va = x[X.actuator_volume]
    vs = x[X.supply_volume]
    vt = x[X.tank_volume]
    pa = x[X.actuator_pressure]
    ps = x[X.supply_pressure]
    sw = x[X.switch_on]
    speed = x[X.motor_speed]
    table_index = x[X.actuator_table_index]
    passed_hp = x[X.passed_hp]
    passed_lp = x[X.passed_lp]
    passed_pump = x[X.passed_pump]
    t0 = x[X.t0]
    step = x[X.step]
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
            op_hp = valve_step(
                x, o_hp, u_hp, t, dt, hp_delay_open, hp_move_open, hp_delay_close, hp_move_close, hp_stick
            )
            rest_hp = valve_at_rest(x, o_hp, u_hp)
        if rest_lp:
            op_lp = u_lp
        else:
            op_lp = valve_step(
                x, o_lp, u_lp, t, dt, lp_delay_open, lp_move_open, lp_delay_close, lp_move_close, lp_stick
            )
            rest_lp = valve_at_rest(x, o_lp, u_lp)
        q_hp = 0.0
        if op_hp > 0.0:
            q_hp = op_hp * orifice_q(kv_hp, ps, pa, p_tr)
        q_lp = 0.0
        if op_lp > 0.0:
            q_lp = op_lp * orifice_q(kv_lp, pa, p_tank, p_tr)
        q_p = 0.0
        if speed > 0.0 and tank_supplies(vt):
            q_p = pump_flow(speed, ps, q_max, p_stall, p_hyd)
        va, pa, table_index = actuator_node(va, pa, table_index, q_hp, q_lp, dt, table_volume, table_pressure)
        vs, ps = supply_node(vs, ps, q_p, q_hp, dt, c_line, v_gas, p_pre, n_poly, p_atm)
        vt = tank_step(vt, q_lp, q_p, dt)
        passed_hp += q_hp * dt
        passed_lp += q_lp * dt
        passed_pump += q_p * dt
        sw = switch_state(sw, ps, p_off, p_on)
        speed = motor_speed(speed, sw, alpha)
        step += 1.0
        s_hp += op_hp
        s_lp += op_lp
        s_qp += q_p
    x[X.actuator_volume] = va
    x[X.supply_volume] = vs
    x[X.tank_volume] = vt
    x[X.actuator_pressure] = pa
    x[X.supply_pressure] = ps
    x[X.switch_on] = sw
    x[X.motor_speed] = speed
    x[X.actuator_table_index] = table_index
    x[X.passed_hp] = passed_hp
    x[X.passed_lp] = passed_lp
    x[X.passed_pump] = passed_pump
    x[X.step] = step
    # the sums of n openings can round a hair above 1
    return min(1.0, s_hp / n), min(1.0, s_lp / n), s_qp / n


@njit(cache=CACHE)
def mbc_decide(x, mbc, mbc_volume, mbc_pressure, mbc_state, p_ref):
    """Schedule one decision of the model-based controller (the law is
    :func:`control.laws.model_based.model_based_step`) and store it in the controller's state.

    ``mbc``: its settings (offsets ``C``); ``mbc_volume``, ``mbc_pressure``: its model of the actuator's
    p(V) table; ``mbc_state``: its state (offsets ``CS``)."""
    ps = x[X.supply_pressure] if mbc[C.use_measured_supply] > 0.5 else mbc[C.supply]
    choice, v_hat, p_hat = model_based_step(
        p_ref,
        mbc_state[CS.v_hat],
        mbc_state[CS.p_hat],
        ps,
        mbc[C.tank],
        mbc[C.kv_hp],
        mbc[C.kv_lp],
        mbc[C.p_tr],
        mbc[C.period],
        mbc[C.tolerance],
        mbc_volume,
        mbc_pressure,
    )
    mbc_state[CS.v_hat] = v_hat
    mbc_state[CS.p_hat] = p_hat
    mbc_state[CS.u_hp] = 1.0 if choice == 1 else 0.0
    mbc_state[CS.u_lp] = 1.0 if choice == 2 else 0.0


@njit(cache=CACHE, inline="always")
def log_row(log, k, x, params, ohp, olp, u_hp, u_lp, p_ref, p_hat, qp):
    """Row ``k`` of a tick log (:data:`LOG`) from the state after the tick and its mean valve openings."""
    log[k, L.time_s] = x[X.t0] + x[X.step] * params[P.dt]
    log[k, L.pressure_Pa] = x[X.actuator_pressure]
    log[k, L.supply_Pa] = x[X.supply_pressure]
    log[k, L.volume_m3] = x[X.actuator_volume]
    log[k, L.op_hp] = ohp
    log[k, L.op_lp] = olp
    log[k, L.u_hp] = u_hp
    log[k, L.u_lp] = u_lp
    log[k, L.p_ref_Pa] = p_ref
    log[k, L.p_hat_Pa] = p_hat
    log[k, L.motor_on] = x[X.switch_on]
    log[k, L.pump_flow_m3_per_s] = qp


@njit(cache=CACHE)
def run_ticks(
    x, params, table_volume, table_pressure, mode, cmd, mbc, mbc_volume, mbc_pressure, mbc_state, ref,
    steps_per_tick, decim, log,
):  # fmt: skip
    """Advance ``log.shape[0]`` ticks. ``mode`` 0: ``cmd[k] = (u_hp, u_lp)``; 1: model-based control
    toward ``ref[k]`` deciding when ``mbc_state[CS.tick] % decim == 0``. Fills ``log`` (:data:`LOG`)."""
    alpha = math.exp(-params[P.dt] / params[P.pump_motor_tau])
    nt = log.shape[0]
    for k in range(nt):
        if mode == 1:
            if int(mbc_state[CS.tick]) % decim == 0:
                mbc_decide(x, mbc, mbc_volume, mbc_pressure, mbc_state, ref[k])
            u_hp = mbc_state[CS.u_hp]
            u_lp = mbc_state[CS.u_lp]
            mbc_state[CS.tick] += 1.0
        else:
            u_hp = cmd[k, 0]
            u_lp = cmd[k, 1]
        ohp, olp, qp = plant_steps(x, params, table_volume, table_pressure, u_hp, u_lp, steps_per_tick, alpha)
        p_ref = ref[k] if mode == 1 else math.nan
        p_hat = mbc_state[CS.p_hat] if mode == 1 else math.nan
        log_row(log, k, x, params, ohp, olp, u_hp, u_lp, p_ref, p_hat, qp)


@njit(cache=CACHE)
def batch_mbc(
    params_rows, x0s, table_volumes, table_pressures, mbc, mbc_volume, mbc_pressure, mbc_state0, ref,
    steps_per_tick, decim, skip,
):  # fmt: skip
    """Monte-Carlo: run the model-based controller over ``ref`` for each plant variant (row of
    ``params_rows``/``x0s``/``table_volumes``/``table_pressures``); returns (rms error, max |error|, final
    V_A) per variant, errors (Pa) over the ticks from ``skip`` on, between reference and true actuator
    pressure."""
    nv = params_rows.shape[0]
    out = np.empty((nv, 3))
    nt = ref.shape[0]
    mbc_state = np.empty(mbc_state0.shape[0])
    for j in range(nv):
        x = x0s[j].copy()
        params = params_rows[j]
        table_volume = table_volumes[j]
        table_pressure = table_pressures[j]
        for i in range(mbc_state0.shape[0]):
            mbc_state[i] = mbc_state0[i]
        alpha = math.exp(-params[P.dt] / params[P.pump_motor_tau])
        s2 = 0.0
        mx = 0.0
        cnt = 0
        for k in range(nt):
            if int(mbc_state[CS.tick]) % decim == 0:
                mbc_decide(x, mbc, mbc_volume, mbc_pressure, mbc_state, ref[k])
            mbc_state[CS.tick] += 1.0
            plant_steps(
                x, params, table_volume, table_pressure, mbc_state[CS.u_hp], mbc_state[CS.u_lp], steps_per_tick, alpha
            )
            if k >= skip:
                e = ref[k] - x[X.actuator_pressure]
                s2 += e * e
                cnt += 1
                if abs(e) > mx:
                    mx = abs(e)
        out[j, 0] = math.sqrt(s2 / max(cnt, 1))
        out[j, 1] = mx
        out[j, 2] = x[X.actuator_volume]
    return out
