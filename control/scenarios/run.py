"""The paper's experiments (Sections III-C and IV) as functions returning tidy DataFrames and figures.

``run_scenario(name, design=None, duration_s=None, **options) -> ScenarioResult`` with names:

* ``chirp``: model-based open-loop pressure control of a 150-250 kPa sine whose frequency rises 0 -> 1 Hz
  (Fig. "Open-loop pressure control response", simulation), controller model equal to the plant's
  flow factors (the armature dynamics are not in the controller's model, as in the paper).
* ``chirp-mismatch``: Section IV-A. The plant is physical (both 0.7 mm valve seats at Cd = 0.65); the
  controller's presumed flow factors are 1/1.08 (HP) and 1/1.58 (LP) of the plant's, i.e. the paper's
  +8 % / +58 % correction lives in the *controller's model of the whole valve path* (valve, fittings and
  hose), which presumed less conductance than the path has (Cd-equivalents 0.60 and 0.41). It cannot live
  on the orifice: 0.65 x 1.58 = Cd 1.03, which no valve seat has (<= 0.8). The factors are then identified
  from a realistic log (sensor noise 2 kPa RMS and 12-bit quantisation, initial state unknown, the
  identifier using the controller's linear p(V), not the design's) with 95 % intervals, and the chirp is
  repeated with the corrected controller: error before/after.
* ``position``: switching position control (100 ms, the chosen valve modulated by a named schedule) to
  two targets, each from the depressurised state; table of final position errors (paper: 0.30 and 0.36
  mm). With ``repeats=N``: N runs over random targets and seeds (:mod:`control.statistics.repeats`), median and 95th
  percentile of the final error and the settled fraction.
* ``loaded``: the same with a 10 g tip payload, beside the unloaded run.
* ``hysteresis``: pressure staircases in different orders through the model-based controller; tip
  against pressure, and the spread of tip positions reached at the same pressure.
* ``cascade``: PI position loop over the model-based pressure loop (no pressure sensor), vision feedback.
* ``fusion``: the cascade fed by the Kalman-fused estimate; estimate errors against truth for vision
  only (delayed, 30 fps), model only, and fused.

Without ``design`` the actuator is the paper's linear ``C_A`` with the assumed tip map
(:func:`control.models.actuator.paper_actuator`); ``metrics["actuator"]`` says which was used. Every result carries
its ``provenance`` (scenario, options, design file and its p(V), drive and controller parameters, sensor
and seeds), which :mod:`control.formats.logfile` writes into the log's header.
"""

from __future__ import annotations

from control.scenarios.common import (
    ScenarioResult,
    actuator_of,
    actuator_provenance,
    check_duration,
    describe_option,
)
from control.scenarios.registry import check_scenario, scenario_module


def run_scenario(name: str, design=None, duration_s: float | None = None, **options) -> ScenarioResult:
    """Run one of :data:`~control.scenarios.registry.SCENARIOS` (see the module docstring); ``options`` go to
    the scenario's ``run``."""
    check_scenario(name)
    check_duration(duration_s)
    act = actuator_of(design)
    res = scenario_module(name).run(act, duration_s, **options)
    res.metrics["actuator"] = act.source
    res.provenance = {
        "generator": "control.scenarios.run.run_scenario",
        "scenario": name,
        "duration_s": duration_s,
        "options": {k: describe_option(v) for k, v in options.items()},
        "actuator": actuator_provenance(act, design),
        **res.provenance,
    }
    return res
