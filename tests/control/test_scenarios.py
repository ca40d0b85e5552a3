"""The scenarios' registry: one module a scenario, and one list of names that the CLI and the config read."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import pytest

import control.scenarios
from control.scenarios.registry import SCENARIOS, check_scenario, module_name, scenario_module
from hea_core.errors import InputError

#: the room's modules that are not scenarios
SHARED = {"registry", "run", "common", "pressure"}


def test_every_scenario_module_is_registered_and_every_name_has_its_module():
    modules = {m.name for m in pkgutil.iter_modules(control.scenarios.__path__)} - SHARED
    assert modules == {n.replace("-", "_") for n in SCENARIOS}
    for name in SCENARIOS:
        mod = scenario_module(name)
        assert mod.__name__ == module_name(name)
        assert mod.NAME == name and callable(mod.run) and callable(mod.plot)


def test_an_unknown_name_lists_the_scenarios():
    with pytest.raises(InputError, match="chirpp.*chirp, chirp-mismatch, position"):
        check_scenario("chirpp")


def test_the_cli_and_the_pipeline_config_take_the_names_from_the_registry():
    import argparse

    from control import cli
    from hea.config import DEFAULTS, load_config

    parser = argparse.ArgumentParser()
    cli.register(parser.add_subparsers())
    args = parser.parse_args(["control", "simulate", "--scenario", "fusion"])
    assert args.scenario == "fusion"
    with pytest.raises(SystemExit):
        parser.parse_args(["control", "simulate", "--scenario", "nope"])
    assert DEFAULTS["control"]["scenarios"] == list(SCENARIOS)
    assert load_config(None)["control"]["scenarios"] == list(SCENARIOS)


def test_the_registry_loads_no_simulator():
    """The CLI's --help and the config list the names without importing numba or pandas."""
    code = "import sys, control.scenarios.registry; print(sorted({'numba', 'pandas'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
