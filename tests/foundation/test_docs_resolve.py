"""Documentation that cannot drift: every name CONTRIBUTING's equation table gives, and every Sphinx-style
cross-reference in the project's docstrings (``:func:`x```, ``:mod:`x```, ...), names something that exists."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("hea_core", "elastomers", "actuator_design", "bench", "control", "vision", "rig", "hea")
ROLE = re.compile(r":(?:mod|func|class|meth|data|attr|exc|obj):`~?([A-Za-z_][\w.]*)`")


def resolve(dotted: str) -> bool:
    """True if ``dotted`` is an importable module or an attribute path below one."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        rest = parts[k:]
        while rest and hasattr(obj, rest[0]):
            obj, rest = getattr(obj, rest[0]), rest[1:]
        # a dataclass's field without a class-level default is no attribute: look in its annotations
        return not rest or (len(rest) == 1 and isinstance(obj, type) and rest[0] in getattr(obj, "__annotations__", {}))
    return False


def _equation_table_names() -> list[tuple[str, str]]:
    text = (ROOT / "CONTRIBUTING.md").read_text()
    table = text.split("### Where each equation of the paper lives", 1)[1].split("\n## ", 1)[0]
    out = []
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 2 or cells[1].startswith("---") or cells[1] == "function":
            continue
        names = re.findall(r"`([A-Za-z_][\w.]*)`", cells[1])
        if not names:
            continue
        # relative to the first name when it is a module (`control.identify` (`replay` ...)), else to its module
        try:
            importlib.import_module(names[0])
            base = names[0]
        except ImportError:
            base = names[0].rsplit(".", 1)[0]
        out.append((names[0], cells[0]))
        # the names after the first in a cell are relative to its module (`orifice_flow` for arrays)
        out += [(n if n.split(".")[0] in PACKAGES else f"{base}.{n}", cells[0]) for n in names[1:]]
    return out


def test_every_name_in_the_equation_table_resolves():
    names = _equation_table_names()
    assert len(names) >= 20
    missing = [f"{n} ({law})" for n, law in names if not resolve(n)]
    assert not missing, "CONTRIBUTING's equation table names what does not exist: " + "; ".join(missing)


def _modules():
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            if "data" in path.relative_to(ROOT).parts[:2] or path.name == "__main__.py":
                continue
            rel = path.relative_to(ROOT).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            yield ".".join(parts), path


def _docstrings(path: Path):
    tree = ast.parse(path.read_text())
    for node in [tree, *ast.walk(tree)]:
        if isinstance(node, ast.Module | ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            doc = ast.get_docstring(node, clean=False)
            if doc:
                yield doc


def _candidates(ref: str, module: str) -> list[str]:
    if ref.startswith("."):
        # relative to the module's package: '.mesh' in actuator_design.fem.model is actuator_design.fem.mesh
        dots = len(ref) - len(ref.lstrip("."))
        base = module.split(".")
        base = base[: len(base) - dots] if module.rsplit(".", 1)[-1] != "__init__" else base
        return [".".join([*base, ref.lstrip(".")])]
    # absolute; or relative to the module, a class of it (a method named in the class's own docstrings) or
    # its package; or a builtin (OSError)
    pkg = module.rsplit(".", 1)[0]
    mod = importlib.import_module(module)
    classes = [f"{module}.{k}.{ref}" for k, v in vars(mod).items() if isinstance(v, type) and v.__module__ == module]
    return [ref, f"{module}.{ref}", *classes, f"{pkg}.{ref}", f"builtins.{ref}"]


def test_every_docstring_cross_reference_resolves():
    bad = []
    n = 0
    for module, path in _modules():
        for doc in _docstrings(path):
            for ref in ROLE.findall(doc):
                n += 1
                if not any(resolve(c) for c in _candidates(ref, module)):
                    bad.append(f"{path.relative_to(ROOT)}: {ref}")
    assert n > 50
    assert not bad, f"{len(bad)} cross-reference(s) name nothing:\n" + "\n".join(sorted(set(bad)))


@pytest.mark.parametrize("dotted, ok", [("control.components.orifice.orifice_q", True), ("control.valve", False)])
def test_the_resolver_itself(dotted, ok):
    assert resolve(dotted) is ok
