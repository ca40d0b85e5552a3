"""The bad-input corpus (:mod:`tests.reliability.corpus`): every case ends in one clear line, nothing left
behind. Run ``python -m tests.reliability.corpus`` for the counts per class and the slowest cases."""

from __future__ import annotations

from tests.reliability.corpus import all_cases, make_files, run_all


def test_the_corpus_covers_every_command(tmp_path):
    from tests.reliability.corpus import _commands

    cases = all_cases(make_files(tmp_path))
    assert len(cases) >= 500
    covered = {tuple(c.argv[: len(p)]) for c in cases for p in _commands() if tuple(c.argv[: len(p)]) == p}
    # `materials list` and `rig ports` read nothing; `materials report` only points to `hea report materials`
    leaves = set(_commands()) - {("materials", "list"), ("materials", "report"), ("rig", "ports")}
    assert leaves <= covered, leaves - covered


def test_every_bad_input_gets_one_clear_line_and_leaves_nothing(tmp_path):
    res = run_all(tmp_path)
    bad = {k: v for k, v in res.items() if k != "clear"}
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
