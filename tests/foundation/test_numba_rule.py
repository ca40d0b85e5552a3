"""The numba rule of CONTRIBUTING.md, checked on the source of every project package.

numba's on-disk cache (``cache=True``) is keyed on the time stamp of the file that defines a kernel. Code
the kernel takes from another file is frozen into its cache entry without a key: a compiled function of
another module (inlined or linked in) and a module-level constant of another module (numba treats globals as
compile-time constants). When that other file changes, the cached kernel goes on running the old code,
silently. So a kernel compiled with ``cache=True`` (and every compiled function of its own module it
reaches) must not use a compiled function, nor read a constant, imported from another project module.
Kernel families live in one module each, or are glued together from Python.

The check is static (``ast``): it sees ``from m import f``, ``import m`` / ``from pkg import m`` with
``m.f``, re-exports, and kernels made by ``name = njit(...)(func)``.
"""

from __future__ import annotations

import ast
import importlib.util
from dataclasses import dataclass, field
from pathlib import Path

import pytest

PACKAGES = ("hea_core", "elastomers", "vision", "actuator_design", "bench", "control", "hea")
JIT_DECORATORS = {"njit", "jit", "generated_jit", "vectorize", "guvectorize", "cfunc", "stencil"}
#: packages that break the rule on main today, with the reason; remove an entry when its package passes
KNOWN = {
    "control": "the drive plant's cached kernels call the valve and orifice kernels and read the parameter "
    "layout of other modules",
}


@dataclass
class Kernel:
    name: str
    cached: bool
    body: ast.AST | None  # the function definition (None: wraps a function defined elsewhere)


@dataclass
class Module:
    name: str
    kernels: dict = field(default_factory=dict)  # local name -> Kernel
    imported: dict = field(default_factory=dict)  # local name -> (project module, attribute)
    modules: dict = field(default_factory=dict)  # local name -> project module it is bound to
    globals_: set = field(default_factory=set)  # names assigned or defined at module level


def _is_project(name: str) -> bool:
    return name.split(".")[0] in PACKAGES


def _jit_call(node, numba_names, jit_names):
    """(is a numba decorator, cache=True) for a decorator or the callee of ``njit(...)(f)``."""
    target, cached = node, False
    if isinstance(node, ast.Call):
        target = node.func
        cached = any(
            k.arg == "cache" and isinstance(k.value, ast.Constant) and k.value.value is True for k in node.keywords
        )
    if isinstance(target, ast.Name) and target.id in jit_names:
        return True, cached
    if (
        isinstance(target, ast.Attribute)
        and target.attr in JIT_DECORATORS
        and isinstance(target.value, ast.Name)
        and target.value.id in numba_names
    ):
        return True, cached
    return False, False


def parse_module(name: str, source: str, is_package: bool = False, known_modules=frozenset()) -> Module:
    """Kernels, project imports and module-level names of one module's source."""
    tree = ast.parse(source)
    mod = Module(name)
    numba_names, jit_names = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "numba" or a.name.startswith("numba."):
                    numba_names.add(a.asname or "numba")
                elif _is_project(a.name):
                    # `import a.b` binds `a`; `import a.b as x` binds x to a.b
                    mod.modules[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                src = ".".join(base + ([node.module] if node.module else []))
            else:
                src = node.module or ""
            if src == "numba" or src.startswith("numba."):
                jit_names |= {a.asname or a.name for a in node.names if a.name in JIT_DECORATORS}
            elif _is_project(src):
                for a in node.names:
                    full = f"{src}.{a.name}"
                    if full in known_modules:
                        mod.modules[a.asname or a.name] = full
                    else:
                        mod.imported[a.asname or a.name] = (src, a.name)
    defs = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            mod.globals_.add(node.name)
            defs[node.name] = node
            if isinstance(node, ast.ClassDef):
                continue
            for dec in node.decorator_list:
                jitted, cached = _jit_call(dec, numba_names, jit_names)
                if jitted:
                    mod.kernels[node.name] = Kernel(node.name, cached, node)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names = [t.id for t in targets if isinstance(t, ast.Name)]
            mod.globals_ |= set(names)
            v = node.value
            # name = njit(cache=True)(func)  or  name = njit(func)
            if isinstance(v, ast.Call):
                jitted, cached = _jit_call(v.func, numba_names, jit_names)
                if not jitted:
                    jitted, cached = _jit_call(v, numba_names, jit_names)
                if jitted and v.args and isinstance(v.args[0], ast.Name):
                    for n in names:
                        mod.kernels[n] = Kernel(n, cached, defs.get(v.args[0].id))
    return mod


def _local_names(fn: ast.AST) -> set:
    """Parameters and names assigned inside a function (they shadow module globals)."""
    out = set()
    if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
        a = fn.args
        out |= {x.arg for x in a.posonlyargs + a.args + a.kwonlyargs}
        out |= {x.arg for x in (a.vararg, a.kwarg) if x is not None}
    for node in ast.walk(fn):
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            out.add(node.id)
    return out


def _attribute_chain(node):
    """``a.b.c`` -> ["a", "b", "c"] (None if the base is not a plain name)."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return parts[::-1]


def analyse(modules: dict[str, Module]):
    """(calls, constants): what cached kernels take from other project modules, as readable lines."""

    def defining(mod_name, attr, seen=()):
        """Where ``mod_name.attr`` is defined: (module, name, is a kernel), following re-exports."""
        m = modules.get(mod_name)
        if m is None or (mod_name, attr) in seen:
            return mod_name, attr, False
        if attr in m.kernels:
            return mod_name, attr, True
        if attr in m.imported:
            src, a = m.imported[attr]
            return defining(src, a, (*seen, (mod_name, attr)))
        if attr in m.modules:
            return m.modules[attr], None, False
        return mod_name, attr, False

    found = {}  # (kernel, what it uses) -> (first line, is a kernel)
    for m in modules.values():
        for k in m.kernels.values():
            if not k.cached or k.body is None:
                continue
            # the kernel and every compiled function of its own module it reaches
            todo, reached = [k.name], set()
            while todo:
                n = todo.pop()
                if n in reached:
                    continue
                reached.add(n)
                fn = m.kernels[n].body
                if fn is None:
                    continue
                local = _local_names(fn)
                for node in ast.walk(fn):
                    ref = None
                    if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load) and node.id not in local:
                        if node.id in m.kernels:
                            todo.append(node.id)
                        elif node.id in m.imported:
                            ref = m.imported[node.id]
                    elif isinstance(node, ast.Attribute):
                        chain = _attribute_chain(node)
                        if chain and chain[0] in m.modules and chain[0] not in local:
                            base = m.modules[chain[0]]
                            for part in chain[1:-1]:
                                base = f"{base}.{part}"
                            ref = (base, chain[-1])
                    if ref is None:
                        continue
                    where, name, is_kernel = defining(*ref)
                    if name is None or where == m.name:
                        continue
                    key = (f"{m.name}.{k.name}", f"{where}.{name}")
                    found[key] = (min(node.lineno, found.get(key, (node.lineno,))[0]), is_kernel)
    lines = {key: f"{key[0]} (cache=True) uses {key[1]} (line {ln})" for key, (ln, _) in found.items()}
    calls = sorted(lines[key] for key, (_, is_kernel) in found.items() if is_kernel)
    constants = sorted(lines[key] for key, (_, is_kernel) in found.items() if not is_kernel)
    return calls, constants


def _package_dir(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.submodule_search_locations, f"package {name} is not installed"
    return Path(list(spec.submodule_search_locations)[0])


def _project_sources():
    files = {}
    for pkg in PACKAGES:
        base = _package_dir(pkg)
        for f in base.rglob("*.py"):
            rel = f.relative_to(base).with_suffix("")
            parts = [pkg, *rel.parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            files[".".join(parts)] = f
    known = frozenset(files)
    return {n: parse_module(n, f.read_text(encoding="utf-8"), f.name == "__init__.py", known) for n, f in files.items()}


MODULES = _project_sources()
CALLS, CONSTANTS = analyse(MODULES)


def _params():
    return [
        pytest.param(p, marks=pytest.mark.xfail(reason=KNOWN[p], strict=False)) if p in KNOWN else p for p in PACKAGES
    ]


@pytest.mark.parametrize("pkg", _params())
def test_cached_kernels_call_no_compiled_function_of_another_module(pkg):
    assert [c for c in CALLS if c.split(".")[0] == pkg] == []


@pytest.mark.parametrize("pkg", _params())
def test_cached_kernels_read_no_constant_of_another_module(pkg):
    assert [c for c in CONSTANTS if c.split(".")[0] == pkg] == []


def test_the_checker_sees_the_kernels():
    """Not empty by accident: vision's kernel families are found, cached, in their modules."""
    cached = {f"{m.name}.{k.name}" for m in MODULES.values() for k in m.kernels.values() if k.cached}
    assert {"vision.centreline.march", "vision.plane.end_lines", "vision.arcfit._hyper_nb"} <= cached
    assert "vision.render._raycast" in cached


def test_the_checker_catches_each_way_of_breaking_the_rule():
    sources = {
        "vision.a": (
            "from numba import njit\nLIMIT = 3\n"
            "@njit(cache=True)\ndef k(x):\n    return x + 1\n"
            "@njit\ndef free(x):\n    return x\n"
        ),
        "vision.b": "from vision.a import k\n",  # a re-export
        "vision.c": (
            "import numba as nb\nfrom numba import njit as jit_\n"
            "from vision import a\nfrom vision.a import LIMIT, free\nfrom vision.b import k as kk\n"
            "@nb.njit(cache=True)\ndef by_attribute(x):\n    return a.k(x)\n"
            "@jit_(cache=True)\ndef by_reexport(x):\n    return callee(x)\n"
            "@jit_\ndef callee(x):\n    return kk(x)\n"
            "@jit_(cache=True)\ndef by_constant(x):\n    return x * LIMIT\n"
            "@jit_(cache=True)\ndef shadowed(k, LIMIT):\n    return k + LIMIT\n"
            "@jit_\ndef uncached(x):\n    return kk(x) + free(x)\n"
            "def py(x):\n    return kk(x) + free(x)\n"
            "late = jit_(cache=True)(py)\n"
        ),
    }
    mods = {n: parse_module(n, s, known_modules=frozenset(sources)) for n, s in sources.items()}
    calls, constants = analyse(mods)
    assert {c.split(" ")[0] for c in calls} == {"vision.c.by_attribute", "vision.c.by_reexport", "vision.c.late"}
    assert all("uses vision.a.k" in c or "uses vision.a.free" in c for c in calls)
    assert [c.split(" ")[0] for c in constants] == ["vision.c.by_constant"]
