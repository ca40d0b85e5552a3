"""Compile every kernel :mod:`control` runs, once per process (a test session, a benchmark, the pipeline).

The components' laws (:mod:`control.components`) and the hysteresis operator are compiled with numba's
on-disk cache in their own modules (each calls compiled code of its own module only). The assembled
kernels, :mod:`control.plant.loop`'s loop, the model-based law, the position loop and the identifier's replay,
inline laws from other modules; their cache is stamped by every source file of ``control`` and
``hea_core`` (:func:`hea_core.numbacache.dependency_cache`), so one process compiles them and the others
load them.
"""

from __future__ import annotations

import numpy as np

from control.components import accumulator, actuator, orifice, pressure_switch, pump, tank, valve
from control.controllers.mbc import MBCParams
from control.identify import replay
from control.laws import switching
from control.models.hysteresis import default_pi
from control.plant import loop
from control.plant.drive import Drive
from control.plant.params import C_A_PAPER, DriveParams

_DONE = False


def warm_up() -> None:
    """Compile (or load) every kernel once; later calls return at once."""
    global _DONE
    if _DONE:
        return
    # the components' laws, as tests and people call them
    orifice.orifice_flow(1e-8, np.array([2e5, 0.0]), 1e5, 1e3)
    orifice.orifice_q(1e-8, 2e5, 1e5, 1e3)
    vs = np.zeros(valve.V_SIZE)
    valve.valve_init(vs, 0, 0.0)
    valve.valve_step(vs, 0, 1.0, 0.0, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3)
    valve.valve_at_rest(vs, 0, 1.0)
    pump.pump_flow(1.0, 5e5, 6e-5, 1.2e6, 21.6)
    pump.motor_speed(0.5, 1.0, 0.99)
    pressure_switch.switch_state(1.0, 5e5, 6e5, 5.5e5)
    accumulator.supply_volume(5e5, 6e-14, 1.6e-4, 3.5e5, 1.4, 101325.0)
    accumulator.supply_pressure(1e-5, 5e5, 6e-14, 1.6e-4, 3.5e5, 1.4, 101325.0)
    accumulator.supply_node(1e-5, 5e5, 1e-5, 0.0, 1e-4, 6e-14, 1.6e-4, 3.5e5, 1.4, 101325.0)
    tab_v, tab_p = actuator.linear_table(C_A_PAPER)
    actuator.actuator_pressure(1e-7, tab_v, tab_p, 0.0)
    actuator.actuator_node(1e-7, 3.3e4, 0.0, 1e-6, 0.0, 1e-4, tab_v, tab_p)
    tank.tank_step(1e-4, 0.0, 1e-6, 1e-4)
    tank.tank_supplies(1e-4)
    default_pi().apply(np.zeros(2))
    switching.switching_law(1.0, 0.5)
    # the assembled kernels: plant loop in both modes, the Monte-Carlo batch, the identifier's replay
    d = Drive()
    d.run_commands(np.zeros((2, 2)), 1e-3)
    m = MBCParams()
    arrs = m.arrays(1e-3)
    d.run_mbc(arrs, m.initial_state(0.0), np.zeros(2), 1e-3)
    settings, model_volume, model_pressure, decim = arrs
    loop.batch_mbc(
        d.packed_params[None, :].copy(), d.x[None, :].copy(), d.table_volume[None, :].copy(),
        d.table_pressure[None, :].copy(), settings, model_volume, model_pressure, m.initial_state(0.0), np.zeros(2),
        10, decim, 0,
    )  # fmt: skip
    t = DriveParams().valve_hp.as_array()
    replay.replay(np.zeros((2, 2)), np.full(3, 5e5), 1e5, 10, 1e-4, 1e-8, 1e-8, 1e3, 0.0, t, t, tab_v, tab_p)
    from control.controllers.position import run_switching_ideal

    run_switching_ideal(0.01, 0.2)
    _DONE = True
