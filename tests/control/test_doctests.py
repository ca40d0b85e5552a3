"""The ``Examples`` in the docstrings of control's components, laws and layout run as doctests.

Each example is a hand-worked case of the law it documents (the numbers in its text), so a docstring that
drifts from its function fails here. numba kernels keep their docstring on ``py_func``; the examples run
the compiled kernels with the argument types the warm-up compiles (no test compiles).
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import control.components
import control.laws

MODULES = [
    "control.layout",
    *(f"control.components.{m.name}" for m in pkgutil.iter_modules(control.components.__path__)),
    *(f"control.laws.{m.name}" for m in pkgutil.iter_modules(control.laws.__path__)),
]


def doctests_of(module) -> list[doctest.DocTest]:
    """The module's doctests, those of its numba kernels (docstring on ``py_func``) included."""
    finder = doctest.DocTestFinder(exclude_empty=True)
    tests = {t.name: t for t in finder.find(module)}
    for name, obj in vars(module).items():
        func = getattr(obj, "py_func", None)
        full = f"{module.__name__}.{name}"
        if func is not None and func.__module__ == module.__name__ and full not in tests:
            tests.update((t.name, t) for t in finder.find(func, full, module=module, globs=vars(module)))
    return [t for t in tests.values() if t.examples]


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    module = importlib.import_module(name)
    tests = doctests_of(module)
    assert tests, f"{name} has no Examples"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0, f"{runner.failures} failing examples in {name} (run with -s for the report)"


def test_every_law_and_component_function_has_an_example():
    """Every public function of a component or law module (compiled or not) shows a worked example."""
    missing = []
    for name in MODULES[1:]:
        module = importlib.import_module(name)
        names = {t.name.rsplit(".", 1)[-1] for t in doctests_of(module)}
        for attr, obj in vars(module).items():
            func = getattr(obj, "py_func", obj)
            if attr.startswith("_") or not callable(func) or isinstance(obj, type):
                continue
            if getattr(func, "__module__", None) == name and attr not in names:
                missing.append(f"{name}.{attr}")
    assert missing == []
