"""The identifier's compiled model: the logged commands replayed through the plant's own components.

The logged valve commands drive the armature model (:mod:`control.components.valve`), the supply pressure
is interpolated linearly between the readings at each log interval's ends (the pump moves it by up to
0.6 kPa per millisecond), and the actuator volume integrates ``Q_HP - Q_LP`` by eq. (1)
(:mod:`control.components.orifice`) with the identifier's actuator model ``p = f(V)``
(:mod:`control.components.actuator`). :mod:`control.identify.kv` fits the flow factors through it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from control.components.actuator import actuator_node, actuator_pressure
from control.components.orifice import orifice_q
from control.components.valve import TIMING, V_SIZE, valve_init, valve_step
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))
#: offsets of a valve's timings
T = TIMING.at


@njit(cache=CACHE)
def replay(cmd, ps, p0, n_sub, dt, kv_hp, kv_lp, p_tr, p_tank, timing_hp, timing_lp, table_volume, table_pressure):
    """Actuator pressure at the end of each log interval ``i`` from its commands ``cmd[i]`` and the supply
    readings at its ends ``ps[i]``, ``ps[i + 1]`` (``ps`` has one value more than ``cmd`` has rows), starting
    at the actuator pressure ``p0`` with both valves closed (see the module docstring). ``timing_hp``,
    ``timing_lp``: the valves' timings packed by :data:`control.components.valve.TIMING`.

    Cached with a stamp over ``control`` and ``hea_core`` (it inlines the components' laws from their
    modules; :mod:`hea_core.numbacache`).
    """
    n = cmd.shape[0]
    out = np.empty(n)
    vh = np.zeros(V_SIZE)
    vl = np.zeros(V_SIZE)
    valve_init(vh, np.int64(0), 0.0)
    valve_init(vl, np.int64(0), 0.0)
    va, idx = actuator_pressure(p0, table_pressure, table_volume, 0.0)  # the swapped table is the inverse
    pa, idx = actuator_pressure(va, table_volume, table_pressure, idx)
    k = 0
    for i in range(n):
        for j in range(n_sub):
            t = k * dt
            oh = valve_step(
                vh,
                np.int64(0),
                cmd[i, 0],
                t,
                dt,
                timing_hp[T.delay_open],
                timing_hp[T.move_open],
                timing_hp[T.delay_close],
                timing_hp[T.move_close],
                timing_hp[T.stick],
            )
            ol = valve_step(
                vl,
                np.int64(0),
                cmd[i, 1],
                t,
                dt,
                timing_lp[T.delay_open],
                timing_lp[T.move_open],
                timing_lp[T.delay_close],
                timing_lp[T.move_close],
                timing_lp[T.stick],
            )
            p_s = ps[i] + (ps[i + 1] - ps[i]) * (j / n_sub)
            q_hp = oh * orifice_q(kv_hp, p_s, pa, p_tr) if oh > 0.0 else 0.0
            q_lp = ol * orifice_q(kv_lp, pa, p_tank, p_tr) if ol > 0.0 else 0.0
            va, pa, idx = actuator_node(va, pa, idx, q_hp, q_lp, dt, table_volume, table_pressure)
            k += 1
        out[i] = pa
    return out
