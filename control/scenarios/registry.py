"""The scenarios' registry: their names, and the module that runs and plots each.

A scenario ``name`` lives in ``control/scenarios/<name with - as _>.py``, which defines ``NAME``,
``run(act, duration_s=None, **options) -> ScenarioResult`` and ``plot(result, plotting, path)``. This module
imports none of them (so the CLI, the pipeline's config and the app can list the names without loading the
simulator); :func:`scenario_module` loads one when it runs. Adding a scenario: write its module and add its
name here (``tests/control/test_scenarios.py`` checks that the two agree).
"""

from __future__ import annotations

import importlib
from types import ModuleType

from hea_core.errors import InputError

SCENARIOS = ("chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion")
#: the scenarios whose options include the switching controller's and the camera's
POSITION_SCENARIOS = ("position", "loaded")


def check_scenario(name: str) -> str:
    """``name`` when it is a registered scenario, else an :class:`InputError` listing them."""
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}", column="scenario")
    return name


def module_name(name: str) -> str:
    """The module of scenario ``name`` (``chirp-mismatch`` -> ``control.scenarios.chirp_mismatch``)."""
    return f"{__package__}.{check_scenario(name).replace('-', '_')}"


def scenario_module(name: str) -> ModuleType:
    """The module that runs and plots scenario ``name`` (imported on first use)."""
    return importlib.import_module(module_name(name))
