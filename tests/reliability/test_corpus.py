"""The bad-input corpus (:mod:`tests.reliability.corpus`): every case ends in one clear line, nothing left
behind. Run ``python -m tests.reliability.corpus`` for the counts per class and the slowest cases."""

from __future__ import annotations

import pytest

from tests.reliability.corpus import FIGURE, all_cases, make_files, run_all, size_cases, sized_options


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """Every case run once: ``{class: [(case name, stderr), ...]}``."""
    return run_all(tmp_path_factory.mktemp("corpus"))


def test_the_corpus_covers_every_command(tmp_path):
    from tests.reliability.corpus import _commands

    cases = all_cases(make_files(tmp_path))
    assert len(cases) >= 500
    covered = {tuple(c.argv[: len(p)]) for c in cases for p in _commands() if tuple(c.argv[: len(p)]) == p}
    # `materials list` and `rig ports` read nothing; `materials report` only points to `hea report materials`
    leaves = set(_commands()) - {("materials", "list"), ("materials", "report"), ("rig", "ports")}
    assert leaves <= covered, leaves - covered


def test_every_bad_input_gets_one_clear_line_and_leaves_nothing(corpus):
    bad = {k: v for k, v in corpus.items() if k != "clear"}
    report = "\n".join(f"{k}: {name}: {msg}" for k, v in bad.items() for name, msg in v[:20])
    assert not bad, f"{sum(len(v) for v in bad.values())} cases not clear:\n{report}"


def test_every_numeric_option_declares_its_bounds():
    from tests.reliability.corpus import _commands

    bare = [
        f"{' '.join(path)} {a.option_strings[-1]}"
        for path, p in _commands().items()
        for a in p._actions
        if a.type in (int, float)
    ]
    assert not bare, f"numeric options without declared bounds (hea_core.cliargs.bounded): {bare}"


def test_every_refused_size_names_its_option_and_what_it_would_take(corpus, tmp_path):
    """A size above its bound (and a product of sizes, a mesh, an image past the parser) is refused naming the
    option or field, with the memory, disk or time the request would take (hea_core.sizes)."""
    said = dict(corpus.get("clear", []))
    expected = [(c.name, flag) for c, flag in size_cases(make_files(tmp_path))]
    expected += [(name, flag) for name, flag in sized_options() if name in said]
    assert len(expected) >= 20
    wrong = [f"{name}: {said.get(name)}" for name, flag in expected
             if name not in said or flag not in said[name] or not FIGURE.search(said[name])]  # fmt: skip
    assert not wrong, "\n".join(wrong)
