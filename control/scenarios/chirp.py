"""``chirp``: model-based open-loop pressure control of a 150-250 kPa sine whose frequency rises 0 -> 1 Hz.

Fig. "Open-loop pressure control response" (simulation): the controller's model has the plant's flow factors
(the armature dynamics are not in the controller's model, as in the paper).
"""

from __future__ import annotations

import math

from control.controllers.mbc import MBCParams
from control.models.sensors import PressureSensor
from control.plant.params import KV_PAPER, DriveParams, ValveTiming
from control.scenarios.common import TICK_S, ScenarioResult, linearised
from control.scenarios.pressure import (
    chirp_run,
    drive_provenance,
    plot,  # noqa: F401  (the registry's plot of this scenario)
    pressure_metrics,
)
from hea_core import paper
from hea_core.errors import ParameterError

NAME = "chirp"


def run(
    act,
    duration_s=None,
    kv_hp=KV_PAPER,
    kv_lp=KV_PAPER,
    tol_kPa=paper.MBC_TOLERANCE_PA / 1e3,
    ideal_valves=False,
    use_measured_supply=False,
    controller_model="linear",
    sensor: PressureSensor | None = None,
    start_kPa=(paper.CHIRP_MIN_PA + paper.CHIRP_MAX_PA) / 2e3,
    fill_s=0.0,
    vent_s=0.0,
) -> ScenarioResult:
    """``controller_model``: "linear" (the paper's p = C_A V; with a design, its secant at 250 kPa) or
    "design" (the controller knows the design's nonlinear p(V)). ``sensor`` adds the pressure sensors'
    readings to the log (default 2 kPa RMS, 12 bit, seed 0).

    Start: the tube at ``start_kPa`` (default 200 kPa, the chirp's mean); a bench starts vented
    (``start_kPa=0``), holds the chirp's first value for ``fill_s`` and may have stood vented for
    ``vent_s`` before the law starts (:func:`control.scenarios.pressure.chirp_run`). The metrics skip the
    fill; ``sensor_period_rms_error_kPa`` is the error as a device logs it (per 5 ms period, the mean of
    its sensor readings against its reference)."""
    duration = duration_s or 20.0
    if controller_model not in ("linear", "design"):
        raise ParameterError("controller_model", controller_model, "'linear' or 'design'")
    for name, v, lo in (("start_kPa", start_kPa, 0.0), ("fill_s", fill_s, 0.0), ("vent_s", vent_s, 0.0)):
        if not (math.isfinite(v) and v >= lo):
            raise ParameterError(name, v, f">= {lo:g}")
    pp = DriveParams(kv_hp=kv_hp, kv_lp=kv_lp)
    if ideal_valves:
        pp = pp.with_(valve_hp=ValveTiming.ideal(), valve_lp=ValveTiming.ideal())
    mbc = MBCParams(
        kv_hp=kv_hp,
        kv_lp=kv_lp,
        tol_Pa=tol_kPa * 1e3,
        actuator=linearised(act) if controller_model == "linear" else act,
        use_measured_supply=use_measured_supply,
    )
    sensor = sensor or PressureSensor()
    df, wall = chirp_run(act, duration, pp, mbc, start_kPa * 1e3, sensor, fill_s, vent_s)
    fill_rows = int(round(fill_s / TICK_S))
    m = pressure_metrics(df, skip_rows=fill_rows, period_rows=mbc.arrays(TICK_S)[3])
    m.update(
        duration_s=duration,
        sim_wall_s=wall,
        realtime_factor=duration / wall,
        tolerance_kPa=tol_kPa,
        controller_model=controller_model,
        ideal_valves=ideal_valves,
        start_kPa=start_kPa,
        fill_s=fill_s,
        vent_s=vent_s,
    )
    return ScenarioResult("chirp", df, m, provenance=drive_provenance(pp, mbc, sensor))
