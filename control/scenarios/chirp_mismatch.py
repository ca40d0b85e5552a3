"""``chirp-mismatch``: Section IV-A, the flow factors identified from a log and the chirp repeated.

The plant is physical (both 0.7 mm valve seats at Cd = 0.65); the controller's presumed flow factors are
1/1.08 (HP) and 1/1.58 (LP) of the plant's, i.e. the paper's +8 % / +58 % correction lives in the
*controller's model of the whole valve path* (valve, fittings and hose), which presumed less conductance
than the path has (Cd-equivalents 0.60 and 0.41). It cannot live on the orifice: 0.65 x 1.58 = Cd 1.03,
which no valve seat has (<= 0.8). The factors are then identified from a realistic log (sensor noise 2 kPa
RMS and 12-bit quantisation, initial state unknown, the identifier using the controller's linear p(V), not
the design's) with 95 % intervals, and the chirp is repeated with the corrected controller: error
before/after.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pandas as pd

from control.components.orifice import cd_from_kv
from control.controllers.mbc import MBCParams
from control.identify.kv import identify_kv
from control.models.sensors import PressureSensor
from control.plant.params import KV_PAPER, RHO_WATER, DriveParams
from control.scenarios.common import ScenarioResult, linearised
from control.scenarios.pressure import (
    chirp_run,
    drive_provenance,
    plot,  # noqa: F401  (the registry's plot of this scenario)
    pressure_metrics,
)
from hea_core import paper
from hea_core.errors import ParameterError

NAME = "chirp-mismatch"
MISMATCH = (paper.KV_HP_FACTOR, paper.KV_LP_FACTOR)


def run(
    act,
    duration_s=None,
    factors=MISMATCH,
    sensor: PressureSensor | None = None,
    identifier_model="linear",
) -> ScenarioResult:
    """Section IV-A with the mismatch in the controller's model of the valve path (module docstring).

    ``identifier_model``: "linear" (the controller's linear p(V): the design's nonlinear p(V) is unknown to
    the identifier, as in a lab) or "true" (the plant's own p(V); a self-consistency check)."""
    duration = duration_s or 20.0
    if identifier_model not in ("linear", "true"):
        raise ParameterError("identifier_model", identifier_model, "'linear' or 'true'")
    for name, f in zip(("factors[0]", "factors[1]"), factors):
        if not (math.isfinite(f) and f > 0):
            raise ParameterError(name, f, "> 0")
    true = DriveParams()  # the physical plant: 0.7 mm seats, Cd 0.65
    model_act = linearised(act)
    presumed = (true.kv_hp / factors[0], true.kv_lp / factors[1])
    before_c = MBCParams(kv_hp=presumed[0], kv_lp=presumed[1], actuator=model_act)
    sensor = sensor or PressureSensor()
    df_b, wall_b = chirp_run(act, duration, true, before_c, sensor=sensor)
    # identification from the sensors' log of the mismatched run (pressure sensors used offline)
    ident = identify_kv(df_b, DriveParams(), actuator=model_act if identifier_model == "linear" else act, kv0=presumed)
    after_c = replace(before_c, kv_hp=ident.kv_hp, kv_lp=ident.kv_lp)
    df_a, wall_a = chirp_run(act, duration, true, after_c, sensor=replace(sensor, seed=sensor.seed + 1))
    mb, ma = pressure_metrics(df_b), pressure_metrics(df_a)
    df = pd.concat([df_b.assign(phase="presumed"), df_a.assign(phase="corrected")], ignore_index=True)
    d = true.orifice_diameter_m
    m = {
        "rms_error_kPa": ma["rms_error_kPa"],
        "max_error_kPa": ma["max_error_kPa"],
        "rms_error_before_kPa": mb["rms_error_kPa"],
        "max_error_before_kPa": mb["max_error_kPa"],
        "rms_error_after_kPa": ma["rms_error_kPa"],
        "max_error_after_kPa": ma["max_error_kPa"],
        "valve_switches": ma["valve_switches"],
        "valve_switches_before": mb["valve_switches"],
        "true_factor_hp": factors[0],
        "true_factor_lp": factors[1],
        "identified_factor_hp": ident.factor_hp,
        "identified_factor_lp": ident.factor_lp,
        "identified_factor_hp_ci95": list(ident.factor_hp_ci95),
        "identified_factor_lp_ci95": list(ident.factor_lp_ci95),
        "identified_p0_kPa": ident.p0_Pa / 1e3,
        "true_p0_kPa": 200.0,
        "identifier_model": ident.actuator,
        # whether the identifier's p(V) is the plant's: only then are the injected factors the reference of
        # the identified ones; otherwise these are effective factors of the controller's linear model
        "identifier_model_is_plant": bool(identifier_model == "true" or model_act is act),
        "identification_rms_residual_kPa": ident.rms_residual_Pa / 1e3,
        "identification_residual_lag1_autocorrelation": ident.residual_lag1_autocorrelation,
        "plant_cd_hp": cd_from_kv(true.kv_hp, d, RHO_WATER),
        "plant_cd_lp": cd_from_kv(true.kv_lp, d, RHO_WATER),
        "presumed_cd_equivalent_hp": cd_from_kv(presumed[0], d, RHO_WATER),
        "presumed_cd_equivalent_lp": cd_from_kv(presumed[1], d, RHO_WATER),
        "cd_if_the_mismatch_were_the_orifice_lp": cd_from_kv(KV_PAPER * factors[1], d, RHO_WATER),
        "mismatch_lives_in": "the controller's model of the whole valve path (valve, fittings, hose)",
        "sensor_noise_kPa": sensor.noise_Pa / 1e3,
        "sensor_quantum_kPa": sensor.quantum_Pa / 1e3,
        "duration_s": duration,
        "sim_wall_s": wall_b + wall_a,
        "realtime_factor": 2 * duration / (wall_b + wall_a),
    }
    prov = drive_provenance(true, before_c, sensor)
    prov["controller_corrected"] = {"kv_hp": ident.kv_hp, "kv_lp": ident.kv_lp}
    return ScenarioResult("chirp-mismatch", df, m, provenance=prov)
