"""``loaded``: the position scenario with a 10 g tip payload, beside the unloaded run."""

from __future__ import annotations

import pandas as pd

from control.scenarios import position
from control.scenarios.common import ScenarioResult
from control.scenarios.position import plot  # noqa: F401  (the registry's plot of this scenario)
from hea_core import paper
from hea_core.errors import ParameterError

NAME = "loaded"


def run(act, duration_s=None, payload_kg=paper.LOADED_PAYLOAD_KG, **kw) -> ScenarioResult:
    if kw.get("repeats") is not None:
        raise ParameterError("repeats", kw["repeats"], "None for 'loaded' (use 'position' with payload_kg)")
    un = position.run(act, duration_s, **kw)
    lo = position.run(act, duration_s, payload_kg=payload_kg, **kw)
    df = pd.concat([un.log.assign(payload_kg=0.0), lo.log.assign(payload_kg=payload_kg)], ignore_index=True)
    tab = pd.concat(
        [un.tables["errors"].assign(payload_kg=0.0), lo.tables["errors"].assign(payload_kg=payload_kg)],
        ignore_index=True,
    )
    m = {
        "final_error_mm": lo.metrics["final_error_mm"],
        "final_error_unloaded_mm": un.metrics["final_error_mm"],
        "initial_tip_y_unloaded_mm": float(un.log["tip_y_mm"].iloc[0]),
        "initial_tip_y_loaded_mm": float(lo.log["tip_y_mm"].iloc[0]),
        "payload_kg": payload_kg,
        "valve_switches": lo.metrics["valve_switches"],
        "sim_wall_s": un.metrics["sim_wall_s"] + lo.metrics["sim_wall_s"],
        "duration_s": un.metrics["duration_s"] + lo.metrics["duration_s"],
    }
    m["realtime_factor"] = m["duration_s"] / m["sim_wall_s"]
    return ScenarioResult("loaded", df, m, {"errors": tab})
