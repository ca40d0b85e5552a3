"""``chirp``: model-based open-loop pressure control of a 150-250 kPa sine whose frequency rises 0 -> 1 Hz.

Fig. "Open-loop pressure control response" (simulation): the controller's model has the plant's flow factors
(the armature dynamics are not in the controller's model, as in the paper).
"""

from __future__ import annotations

from control.controllers.mbc import MBCParams
from control.models.sensors import PressureSensor
from control.plant.params import KV_PAPER, DriveParams, ValveTiming
from control.scenarios.common import ScenarioResult, linearised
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
) -> ScenarioResult:
    """``controller_model``: "linear" (the paper's p = C_A V; with a design, its secant at 250 kPa) or
    "design" (the controller knows the design's nonlinear p(V)). ``sensor`` adds the pressure sensors'
    readings to the log (default 2 kPa RMS, 12 bit, seed 0)."""
    duration = duration_s or 20.0
    if controller_model not in ("linear", "design"):
        raise ParameterError("controller_model", controller_model, "'linear' or 'design'")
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
    df, wall = chirp_run(act, duration, pp, mbc, sensor=sensor)
    m = pressure_metrics(df)
    m.update(
        duration_s=duration,
        sim_wall_s=wall,
        realtime_factor=duration / wall,
        tolerance_kPa=tol_kPa,
        controller_model=controller_model,
        ideal_valves=ideal_valves,
    )
    return ScenarioResult("chirp", df, m, provenance=drive_provenance(pp, mbc, sensor))
