"""CONTRIBUTING's worked example of a new parameter and component runs as written."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

CONTRIBUTING = Path(__file__).resolve().parents[2] / "CONTRIBUTING.md"
TITLE = "## How to add a parameter, a component, a law (control)"


def section() -> str:
    text = CONTRIBUTING.read_text(encoding="utf-8")
    start = text.index(TITLE)
    end = text.index("\n## ", start + len(TITLE))
    return text[start:end]


def test_the_worked_example_runs():
    text = section()
    # the examples sit in fenced, indented list items: strip the indent so doctest reads them
    body = "\n".join(line[3:] if line.startswith("   ") else line for line in text.splitlines())
    body = re.sub(r"^```\w*$", "", body, flags=re.M)
    test = doctest.DocTestParser().get_doctest(body, {}, "CONTRIBUTING", str(CONTRIBUTING), 0)
    assert len(test.examples) >= 8
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0


def test_the_files_it_names_exist():
    root = CONTRIBUTING.parent
    for rel in re.findall(r"`((?:control|tests)/[\w/]+\.py)`", section()):
        assert (root / rel).exists(), rel
