"""``run_scenario(name, design=None, duration_s=None, **options) -> ScenarioResult``: one of the paper's experiments.

The names are :data:`control.scenarios.registry.SCENARIOS`; each scenario's module documents what it runs
(``chirp``, ``chirp-mismatch``, ``position``, ``loaded``, ``hysteresis``, ``cascade``, ``fusion``).

Without ``design`` the actuator is the paper's linear ``C_A`` with the assumed tip map
(:func:`control.models.actuator.paper_actuator`); ``metrics["actuator"]`` says which was used. Every result
carries its ``provenance`` (scenario, options, design file and its p(V), drive and controller parameters,
sensor and seeds), which :mod:`control.formats.logfile` writes into the log's header.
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
