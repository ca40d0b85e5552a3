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
from control.components.valve import V_SIZE, valve_init, valve_step
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))


@njit(cache=CACHE)
def replay(cmd, ps, p0, n_sub, dt, kvh, kvl, ptr, p_tank, th, tl, aV, aP):
    """Actuator pressure at the end of each log interval ``i`` from its commands ``cmd[i]`` and the supply
    readings at its ends ``ps[i]``, ``ps[i + 1]`` (``ps`` has one value more than ``cmd`` has rows), starting
    at the actuator pressure ``p0`` with both valves closed (see the module docstring).

    Cached with a stamp over ``control`` and ``hea_core`` (it inlines the components' laws from their
    modules; :mod:`hea_core.numbacache`).
    """
    n = cmd.shape[0]
    out = np.empty(n)
    vh = np.zeros(V_SIZE)
    vl = np.zeros(V_SIZE)
    valve_init(vh, np.int64(0), 0.0)
    valve_init(vl, np.int64(0), 0.0)
    va, idx = actuator_pressure(p0, aP, aV, 0.0)  # the swapped table is the inverse
    pa, idx = actuator_pressure(va, aV, aP, idx)
    k = 0
    for i in range(n):
        for j in range(n_sub):
            t = k * dt
            oh = valve_step(vh, np.int64(0), cmd[i, 0], t, dt, th[0], th[1], th[2], th[3], th[4])
            ol = valve_step(vl, np.int64(0), cmd[i, 1], t, dt, tl[0], tl[1], tl[2], tl[3], tl[4])
            p_s = ps[i] + (ps[i + 1] - ps[i]) * (j / n_sub)
            q_hp = oh * orifice_q(kvh, p_s, pa, ptr) if oh > 0.0 else 0.0
            q_lp = ol * orifice_q(kvl, pa, p_tank, ptr) if ol > 0.0 else 0.0
            va, pa, idx = actuator_node(va, pa, idx, q_hp, q_lp, dt, aV, aP)
            k += 1
        out[i] = pa
    return out
