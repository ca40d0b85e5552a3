"""The switching position loop with the ideal camera, compiled: the statistics' workhorse.

:func:`control.controllers.position.run_position` schedules the loop from Python so that any ``sensor(t, state)`` (the
vision pipeline itself) can be called at frame times. With the ideal sensor (true tip plus Gaussian noise,
drawn beforehand in frame order from the run's seeded generator) nothing needs Python between events, so
:func:`switching_loop` runs the same schedule tick by tick in one compiled call, about ten times faster:

* a camera frame at each tick of ``frames``: the tip y of the effective pressure through the tip map plus
  that frame's noise, delivered ``delay`` ticks later;
* every ``period`` ticks: the measurements that have arrived are delivered, the switching law (eq. 2 with
  dead band, :func:`control.laws.switching.switching_law`) picks -1, 0 or 1 on the latest one, and the
  modulation pattern of that decision is played over the period;
* every tick: the plant (:func:`control.plant.loop.plant_steps`) and the Prandtl-Ishlinskii hysteresis
  (:func:`control.models.hysteresis.effective_pressure`) on the tick's end pressure.

A test runs both loops on the same seeds and requires the same logs. Cached with a stamp over
``control`` and ``hea_core`` (it assembles kernels of other modules; :mod:`hea_core.numbacache`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from control.laws.switching import switching_law
from control.models.hysteresis import effective_pressure
from control.plant.loop import L_SIZE, X, log_row, plant_steps
from control.plant.params import P
from hea_core.interp_kernel import interp_held
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))


@njit(cache=CACHE)
def switching_loop(
    x, params, table_volume, table_pressure, steps_per_tick, n_ticks, period, patterns, threshold, target, frames,
    noise, delay, tip_p, tip_y, w0, r, w, play, log, p_eff_out, decision_out,
):  # fmt: skip
    """Run ``n_ticks`` ticks of switching control (module docstring); fills ``log`` (plant log columns),
    ``p_eff_out`` and ``decision_out``; ``play`` (hysteresis state) and ``x`` (plant state) are updated."""
    alpha = math.exp(-params[P.dt] / params[P.pump_motor_tau])
    nf = frames.shape[0]
    q_arrival = np.empty(nf, dtype=np.int64)
    q_z = np.empty(nf)
    q_head = 0
    q_tail = 0
    fi = 0
    latest = 0.0
    have = False
    u = 0
    start = 0
    p_eff = effective_pressure(x[X.actuator_pressure], w0, r, w, play)
    for k in range(n_ticks):
        if fi < nf and frames[fi] == k:
            q_arrival[q_tail] = k + delay
            q_z[q_tail] = interp_held(p_eff, tip_p, tip_y) + noise[fi]
            q_tail += 1
            fi += 1
        if k % period == 0:
            while q_head < q_tail and q_arrival[q_head] <= k:
                latest = q_z[q_head]
                have = True
                q_head += 1
            u = switching_law(target - latest, threshold) if have else 0
            start = k
        j = k - start
        u_hp = patterns[u + 1, j, 0]
        u_lp = patterns[u + 1, j, 1]
        ohp, olp, qp = plant_steps(x, params, table_volume, table_pressure, u_hp, u_lp, steps_per_tick, alpha)
        log_row(log, k, x, params, ohp, olp, u_hp, u_lp, math.nan, math.nan, qp)
        p_eff = effective_pressure(x[X.actuator_pressure], w0, r, w, play)
        p_eff_out[k] = p_eff
        decision_out[k] = u


__all__ = ["switching_loop", "L_SIZE"]
