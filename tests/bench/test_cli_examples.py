"""Every `hea bench` and `hea materials` command shows examples under --help, and each example parses."""

from __future__ import annotations

import argparse
import shlex

import pytest

from bench.cli import EXAMPLES as BENCH
from elastomers.cli import EXAMPLES as MATERIALS
from hea.cli import build_parser


def _commands(group):
    p = build_parser()
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[group]
    return next(a for a in sub._actions if isinstance(a, argparse._SubParsersAction)).choices


@pytest.mark.parametrize("group,examples", [("bench", BENCH), ("materials", MATERIALS)])
def test_every_command_has_examples_that_parse(group, examples):
    commands = _commands(group)
    assert set(commands) == set(examples), "a command without examples, or examples of no command"
    for name, parser in commands.items():
        assert parser.epilog.startswith("examples:\n"), name
        lines = [ln.strip() for ln in parser.epilog.splitlines()[1:] if ln.strip()]
        assert lines == examples[name] and len(lines) >= 1
        for line in lines:
            argv = shlex.split(line)
            assert argv[:3] == ["hea", group, name], line
            args = build_parser().parse_args(argv[1:])  # SystemExit(2) if an example is wrong
            assert callable(args.func)
        assert "examples:" in parser.format_help()
