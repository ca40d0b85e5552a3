"""The layer picture of CONTRIBUTING.md, checked on the installed packages' import graph.

    hea            the application (CLI dispatcher, pipeline, stages, report, vision loop, web app)
    rig            the bench's device protocol, emulator and host runtime (runs control's laws and plant)
    bench control  domain packages, upper row
    actuator_design
    elastomers vision
    hea_core       the foundation: imports no other package of the project

A module may import its own package and packages of a lower layer only; domain packages import each other
at module level, where tools and readers see it (a ``cli`` module may defer imports to keep ``hea --help``
fast; the foundation's plotting may be imported late, as matplotlib is slow to load); no two modules import
each other, directly or through others.
"""

from __future__ import annotations

import ast
import importlib.util
import tomllib
from pathlib import Path

import pytest

LAYER = {
    "hea_core": 0,
    "elastomers": 1,
    "vision": 1,
    "actuator_design": 2,
    "bench": 3,
    "control": 3,
    "rig": 4,
    "hea": 5,
}
PACKAGES = tuple(LAYER)
ROOT = Path(__file__).resolve().parents[2]


def _package_dir(name: str) -> Path:
    spec = importlib.util.find_spec(name)
    assert spec is not None and spec.submodule_search_locations, f"package {name} is not installed"
    return Path(list(spec.submodule_search_locations)[0])


def _modules() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        base = _package_dir(pkg)
        for f in base.rglob("*.py"):
            rel = f.relative_to(base).with_suffix("")
            parts = [pkg, *rel.parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join(parts)] = f
    return mods


MODULES = _modules()


def _resolve(name: str) -> str | None:
    """The project module an import of ``name`` loads last (``a.b.c`` -> the longest known prefix)."""
    parts = name.split(".")
    while parts:
        cand = ".".join(parts)
        if cand in MODULES:
            return cand
        parts.pop()
    return None


def _imports(mod: str, path: Path):
    """(target module, line, at module level) for every project import in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_pkg = path.name == "__init__.py"
    top_level = {id(n) for n in tree.body}
    # imports inside `if TYPE_CHECKING:` / try at top level count as module level
    for n in tree.body:
        if isinstance(n, (ast.If, ast.Try)):
            top_level |= {id(c) for c in ast.walk(n)}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".")
                base = base[: len(base) - node.level + (1 if is_pkg else 0)]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            names = [f"{prefix}.{a.name}" for a in node.names]
        else:
            continue
        for n in names:
            tgt = _resolve(n)
            if tgt is not None and tgt != mod:
                out.append((tgt, node.lineno, id(node) in top_level))
    return out


GRAPH = {m: _imports(m, p) for m, p in MODULES.items()}


def test_every_package_directory_is_installed():
    """A sub-package missing from pyproject's explicit list would be left out of a wheel."""
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    on_disk = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for pkg in PACKAGES
        for p in (ROOT / pkg).rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    assert on_disk - listed == set()


@pytest.mark.parametrize("pkg", PACKAGES)
def test_imports_go_down_the_layers(pkg):
    bad = []
    for mod, edges in GRAPH.items():
        if mod.split(".")[0] != pkg:
            continue
        for tgt, line, _ in edges:
            other = tgt.split(".")[0]
            if other != pkg and LAYER[other] >= LAYER[pkg]:
                bad.append(f"{MODULES[mod].name}:{line} {mod} imports {tgt} (layer {LAYER[other]} >= {LAYER[pkg]})")
    assert bad == []


def test_domain_packages_import_each_other_at_module_level():
    bad = []
    for mod, edges in GRAPH.items():
        pkg = mod.split(".")[0]
        if pkg in ("hea", "hea_core") or mod.rsplit(".", 1)[-1] == "cli":
            continue
        for tgt, line, top in edges:
            if tgt.split(".")[0] not in (pkg, "hea_core") and not top:
                bad.append(f"{mod}:{line} imports {tgt} inside a function")
    assert bad == []


def test_no_import_cycles():
    """Depth-first search over every import (module level or deferred) between the project's modules."""
    succ = {
        m: sorted({t for t, _, _ in e if not (t.startswith(m + ".") or m.startswith(t + "."))})
        for m, e in GRAPH.items()
    }
    state: dict[str, int] = {}
    cycles = []

    def visit(m, stack):
        state[m] = 1
        stack.append(m)
        for t in succ.get(m, ()):
            if state.get(t) == 1:
                cycles.append(" -> ".join(stack[stack.index(t) :] + [t]))
            elif t not in state:
                visit(t, stack)
        stack.pop()
        state[m] = 2

    for m in sorted(succ):
        if m not in state:
            visit(m, [])
    assert cycles == []


def test_the_walker_sees_what_it_should():
    """The graph above is not empty by accident: known edges are found."""
    assert any(t == "hea_core.errors" for t, _, _ in GRAPH["elastomers.hyperelastic"])
    assert any(t.startswith("elastomers") for t, _, _ in GRAPH["actuator_design.geometry"])
