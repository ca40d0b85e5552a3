"""The ``Examples`` of the kinematics, hardness and calibration modules run as doctests (hand-worked cases:
a quarter-turn arc of radius 0.1 m, Gent's relation at Shore A 50, ...), and every public function of the
kinematics and hardness modules has one (control's components and laws: ``tests/control/test_doctests.py``)."""

from __future__ import annotations

import doctest
import importlib
import inspect

import pytest

MODULES = ("actuator_design.kinematics", "elastomers.hardness", "actuator_design.calibration")


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    module = importlib.import_module(name)
    res = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, report=True)
    assert res.attempted > 0 and res.failed == 0


@pytest.mark.parametrize("name", MODULES[:2])
def test_every_public_function_has_an_example(name):
    module = importlib.import_module(name)
    missing = [
        f
        for f, obj in vars(module).items()
        if inspect.isfunction(obj)
        and obj.__module__ == name
        and not f.startswith("_")
        and ">>>" not in (obj.__doc__ or "")
    ]
    assert missing == []
