"""Command-line values: list-valued numeric options take negative values, and their errors name the flag
and its unit (never the SI column a value becomes inside)."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest

from hea.cli import build_parser, main
from hea_core.cliargs import MAX_VALUES, NEGATIVE_VALUE, number_list
from hea_core.errors import InputError


@pytest.mark.parametrize(
    "text,kw,want",
    [
        ("0:600:150", {}, [0, 150, 300, 450, 600]),
        ("5,7.5", {}, [5.0, 7.5]),
        ("-50,100", {}, [-50.0, 100.0]),
        ("-1e3:0:500", {}, [-1000.0, -500.0, 0.0]),
        ("0:400:20", {"integer": True}, list(range(0, 401, 20))),
        (" 10 , 20 ,", {}, [10.0, 20.0]),
    ],
)
def test_number_list_forms(text, kw, want):
    assert number_list(text, "--x", **kw) == want


@pytest.mark.parametrize(
    "text,kw,msg",
    [
        ("-50,100", {"unit": "kPa", "minimum": 0}, "--x '-50,100': -50 kPa is below the smallest allowed, 0 kPa"),
        ("0,5", {"unit": "mm", "above": 0}, "--x '0,5': 0 mm must be above 0 mm"),
        ("700", {"unit": "kPa", "maximum": 600}, "700 kPa is above the largest allowed, 600 kPa"),
        ("1.5", {"integer": True}, "1.5 is not a whole number"),
        ("abc", {}, "not numbers; expected a comma list"),
        ("", {}, "no value given"),
        ("0:1:0", {"unit": "kPa"}, "the step of start:stop:step must be > 0 kPa"),
        ("5:1:1", {}, "stop 1 is below start 5"),
        ("1:2", {}, "not numbers"),
        ("nan", {}, "is not a finite number"),
        (f"0:{MAX_VALUES}:0.5", {}, f"at most {MAX_VALUES}"),
    ],
)
def test_number_list_errors_name_the_flag(text, kw, msg):
    with pytest.raises(InputError, match=None) as ei:
        number_list(text, "--x", **kw)
    assert str(ei.value).startswith(f"--x {text!r}") and msg in str(ei.value)


def test_negative_value_pattern():
    for tok in ("-50", "-50,100", "-.5", "-1e3:0:100", "-20,50"):
        assert NEGATIVE_VALUE.match(tok), tok
    for tok in ("--json", "-h", "--pressure-kPa", "-x", "-", "--"):
        assert not NEGATIVE_VALUE.match(tok), tok


def _leaves(parser, path=()):
    """(argv prefix, parser) of every leaf command."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for name, p in subs[0].choices.items():
        yield from _leaves(p, (*path, name))


def test_no_option_takes_a_negative_value_for_a_flag():
    """Every option of every command that takes a value reads '-5,5' as that value."""
    parser = build_parser()
    checked = 0
    for path, leaf in _leaves(parser):
        for act in leaf._actions:
            if not act.option_strings or act.nargs not in (None, "?") or act.choices or act.const is not None:
                continue
            if isinstance(act, (argparse._HelpAction, argparse._VersionAction)) or act.nargs == 0:
                continue
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.suppress(SystemExit):
                parser.parse_args([*path, act.option_strings[-1], "-5,5"])
            assert "expected one argument" not in err.getvalue(), (path, act.option_strings)
            checked += 1
    assert checked > 40


@pytest.mark.parametrize(
    "argv,dest",
    [
        (["design", "evaluate", "--pressure-kPa", "-50,100"], "pressure_kPa"),
        (["design", "sweep", "--turns", "-20:40:20", "--out", "s.csv"], "turns"),
        (
            [
                "vision",
                "measure",
                "img.png",
                "--calib",
                "c.json",
                "--base-mm",
                "-20,50",
                "--axis-deg",
                "-90",
                "--plane-offset-mm",
                "20",
            ],
            "base_mm",
        ),
        (["vision", "render", "--base-mm", "-20,50", "--out", "f.png"], "base_mm"),
    ],
)
def test_list_options_take_negative_values(argv, dest):
    args = build_parser().parse_args(argv)
    assert getattr(args, dest) == argv[argv.index("--" + dest.replace("_", "-")) + 1]


@pytest.mark.parametrize(
    "argv,want",
    [
        (["design", "evaluate", "--pressure-kPa", "-50,100"], "--pressure-kPa '-50,100': -50 kPa is below"),
        (["design", "evaluate", "--pressure-kPa", "fifty"], "--pressure-kPa 'fifty': not numbers"),
        (["design", "sweep", "--turns", "-20:40:20", "--out", "s.csv"], "--turns '-20:40:20': -20 is below"),
        (["design", "sweep", "--pressure-kPa", "-10:600:10", "--out", "s.csv"], "--pressure-kPa '-10:600:10'"),
        (["design", "sweep", "--r-in-mm", "0", "--out", "s.csv"], "--r-in-mm '0': 0 mm must be above 0 mm"),
        (["design", "sweep", "--wall-mm", "-3", "--out", "s.csv"], "--wall-mm '-3': -3 mm must be above 0 mm"),
        (["design", "sweep", "--length-mm", "170,-1", "--out", "s.csv"], "--length-mm '170,-1'"),
        # scalar flags too: before, "parameter length_m=-0.005: expected a finite length > 0 m"
        (["design", "evaluate", "--length-mm", "-5"], "--length-mm -5: -5 mm must be above 0 mm"),
        (["design", "evaluate", "--r-in-mm", "9"], "--r-in-mm 9: the inner radius must be below --r-out-mm 8 mm"),
        (["design", "evaluate", "--turns", "-3"], "--turns -3: -3 is below the smallest allowed, 0"),
        (["design", "evaluate", "--payload-g", "-5"], "--payload-g -5: -5 g is below the smallest allowed, 0 g"),
        (["design", "evaluate", "--operating-pressure-kPa", "-5"], "--operating-pressure-kPa -5: -5 kPa must be above"),
        (["design", "mesh", "--pressure-kPa", "-50", "--out", "a.stl"], "--pressure-kPa -50: -50 kPa is below"),
    ],
)
def test_flag_errors_name_the_flag_and_unit(capsys, argv, want):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert want in err, err
    assert "pressure_Pa" not in err and "expected one argument" not in err and "column '" not in err
