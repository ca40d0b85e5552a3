"""The shell: CLI registry, exit codes, errors that name where, units at the edge, bundled data."""

import subprocess
import sys

import numpy as np
import pytest

from hea_core import units
from hea_core.errors import InputError, ParameterError, Problem, ValidationError
from hea_core.paths import data_dir


def run_hea(*args):
    return subprocess.run([sys.executable, "-m", "hea", *args], capture_output=True, text=True)


def test_help_lists_every_command():
    r = run_hea("--help")
    assert r.returncode == 0
    for cmd in ("materials", "bench", "design", "control", "vision", "report", "pipeline"):
        assert cmd in r.stdout


def test_usage_error_is_one_line_exit_2():
    r = run_hea("no-such-command")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args", [("materials", "list", "--json"), ("materials", "list")])
def test_a_closed_stdout_ends_quietly_with_141(args):
    # `hea ... | head -1`: the reader is gone before (or while) hea writes; deterministic here by closing
    # the pipe's read end before the child writes anything
    p = subprocess.Popen([sys.executable, "-m", "hea", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read().decode()
    p.stderr.close()
    assert p.wait(timeout=60) == 141
    assert err == ""  # no BrokenPipeError traceback, no "Exception ignored" from the final flush


def test_a_reader_that_reads_one_line_is_fine():
    r = subprocess.run(
        f"{sys.executable} -m hea materials list --json | head -1", shell=True, capture_output=True, text=True
    )
    assert r.returncode == 0 and r.stdout == "{\n" and "Traceback" not in r.stderr


def test_parameter_error_names_parameter_and_is_valueerror():
    e = ParameterError("r_in", 0.009, "< r_out = 0.008 m")
    assert isinstance(e, ValueError) and isinstance(e, InputError)
    assert "r_in" in str(e) and "0.008" in str(e)


def test_validation_error_carries_all_problems():
    probs = [Problem("NaN", file="a.csv", row=3, column="force_N"), Problem("dup", file="a.csv", row=9)]
    e = ValidationError(probs, file="a.csv")
    assert e.problems == probs
    assert "a.csv:3" in str(e) and "a.csv:9" in str(e)


@pytest.mark.parametrize(
    "value,unit,quantity,si",
    [
        (5.0, "kPa", "pressure", 5000.0),
        (1.0, "bar", "pressure", 1e5),
        (1.0, "psi", "pressure", 6894.757293168361),
        (100.0, "gf", "force", 0.980665),
        (170.0, "mm", "length", 0.17),
        (180.0, "deg", "angle", np.pi),
    ],
)
def test_units_worked(value, unit, quantity, si):
    assert units.to_si(value, unit, quantity) == pytest.approx(si, rel=1e-12)
    assert units.from_si(si, unit, quantity) == pytest.approx(value, rel=1e-12)


def test_unknown_unit_names_it():
    with pytest.raises(InputError, match="furlong"):
        units.to_si(1.0, "furlong", "length")


def test_split_unit():
    assert units.split_unit("pressure_kPa") == ("pressure", "kPa")
    assert units.split_unit("tip_x_mm") == ("tip_x", "mm")
    assert units.split_unit("material") == ("material", None)
    # compound units of the flow table used to split at their last underscore ("l_per", "min")
    assert units.split_unit("pump_flow_l_per_min") == ("pump_flow", "l_per_min")
    assert units.split_unit("q_m3_per_s") == ("q", "m3_per_s")


def test_bundled_data_found():
    assert (data_dir() / "__init__.py").exists() or data_dir().is_dir()
