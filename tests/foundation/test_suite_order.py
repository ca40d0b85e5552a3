"""The suite's scheduling list (tests/conftest.py SLOW_FIRST) names files that exist."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_slow_first_files_exist():
    tree = ast.parse((ROOT / "tests" / "conftest.py").read_text())
    (names,) = [
        ast.literal_eval(n.value)
        for n in tree.body
        if isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "SLOW_FIRST" for t in n.targets)
    ]
    assert len(names) >= 3 and [f for f in names if not (ROOT / f).is_file()] == []
