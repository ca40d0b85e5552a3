"""The numba rule (GUIDE.md) for control/: no function compiled with ``cache=True`` calls a jitted function of
another module (numba keys its on-disk cache on the defining file only, so such a cache goes stale silently
when the other file changes). Cached kernels are leaves or call their own module; assembled kernels are
compiled per process."""

from __future__ import annotations

import importlib
import pkgutil
import sys
import types

from numba.core.caching import NullCache
from numba.core.registry import CPUDispatcher

import control


def _names(code: types.CodeType):
    yield from code.co_names
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            yield from _names(c)


def cross_module_calls(module: types.ModuleType) -> list[str]:
    """``"module.function -> other_module.callee"`` for every cached dispatcher of ``module`` that refers to a
    jitted function defined in another module (directly or as ``other_module.callee``)."""
    bad = set()
    for obj in vars(module).values():
        if not isinstance(obj, CPUDispatcher) or obj.py_func.__module__ != module.__name__:
            continue
        if isinstance(obj._cache, NullCache):  # not cached: compiled per process, allowed to assemble
            continue
        g = obj.py_func.__globals__
        names = set(_names(obj.py_func.__code__))
        for n in names:
            target = g.get(n)
            callees = [target]
            if isinstance(target, types.ModuleType):
                callees = [getattr(target, a, None) for a in names]
            for c in callees:
                if isinstance(c, CPUDispatcher) and c.py_func.__module__ != module.__name__:
                    bad.add(f"{module.__name__}.{obj.py_func.__name__} -> {c.py_func.__module__}.{c.py_func.__name__}")
    return sorted(bad)


def _control_modules():
    for info in pkgutil.walk_packages(control.__path__, "control."):
        yield importlib.import_module(info.name)


def test_no_cached_kernel_of_control_calls_another_modules_kernel():
    bad = [b for m in _control_modules() for b in cross_module_calls(m)]
    assert bad == []


def test_control_deletes_no_cache_files_at_import():
    import control as pkg

    assert not hasattr(pkg, "_drop_stale_kernel_cache")


def test_the_check_catches_a_violation(tmp_path, monkeypatch):
    (tmp_path / "leafmod.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef leaf(x):\n    return x + 1\n"
    )
    (tmp_path / "usermod.py").write_text(
        "from numba import njit\nimport leafmod\nfrom leafmod import leaf\n\n"
        "@njit(cache=True)\ndef direct(x):\n    return leaf(x)\n\n"
        "@njit(cache=True)\ndef dotted(x):\n    return leafmod.leaf(x)\n\n"
        "@njit\ndef assembled(x):\n    return leaf(x)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    mod = importlib.import_module("usermod")
    try:
        assert sorted(cross_module_calls(mod)) == ["usermod.direct -> leafmod.leaf", "usermod.dotted -> leafmod.leaf"]
    finally:
        sys.modules.pop("usermod", None)
        sys.modules.pop("leafmod", None)
