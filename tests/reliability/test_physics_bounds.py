"""Silently wrong physics made impossible: the yarn compliance bounded to the range its first-order law holds
for, winding turns bounded by their layers, identification refusing factors the log does not bound,
tensile files read from one column each."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.bending import DELTA_MAX, layer_compliance
from actuator_design.geometry import Design, max_turns
from bench.metadata import check_ranges
from control.identify.kv import MAX_LN_HALF_WIDTH, MIN_R2, check_identified
from elastomers.fitting import fit
from elastomers.readers import read_tidy_csv
from hea.cli import main
from hea_core.errors import InputError, ParameterError


def test_the_yarn_compliance_is_refused_just_past_its_bound():
    # delta scales with mu0 and as 1 / d_f^2 (E_f A_f = E_f phi pi d_f^2 / 4): the paper's tube has delta =
    # 0.010525 at mu = 0.5 MPa and d_f = 0.45 mm (tests/actuator_design/test_core.py); PDMS's Shore-A model has
    # mu0 = 0.50233 MPa, so delta = 0.010574, and delta = 0.5 at d_f = 0.45 sqrt(0.010574 / 0.5) = 0.06544 mm
    d0 = Design(fiber_turns=240)
    assert layer_compliance(d0) == pytest.approx(0.010525 * d0.model().mu0 / 0.5e6, rel=1e-3)
    assert DELTA_MAX == 0.5
    d_edge = 0.45e-3 * math.sqrt(layer_compliance(d0) / DELTA_MAX)
    assert d_edge == pytest.approx(0.06544e-3, rel=1e-3)
    assert layer_compliance(d0.replace(fiber_diameter_m=d_edge * 1.01)) == pytest.approx(0.5 / 1.0201, rel=1e-9)
    with pytest.raises(InputError, match=r"delta = 0\.51.* 0 <= delta <= 0\.5"):
        layer_compliance(d0.replace(fiber_diameter_m=d_edge * 0.99))


def test_the_design_that_bent_the_wrong_way_is_refused(capsys):
    argv = "design evaluate --material PUR --turns 148 --length-mm 89.16 --r-out-mm 9.937 --r-in-mm 4.529"
    rc = main([*argv.split(), "--fiber-diameter-mm", "0.111", "--pressure-kPa", "200"])
    err = capsys.readouterr()
    assert rc == 2 and err.out == "" and "delta = 3.85" in err.err and len(err.err.strip().splitlines()) == 1


def test_turns_are_bounded_by_ten_layers_of_yarn():
    assert max_turns(0.17, 4.5e-4) == 3777  # 10 x 0.17 / 0.45e-3 = 3777.8
    Design(fiber_turns=3777)
    with pytest.raises(ParameterError, match="fiber_turns"):
        Design(fiber_turns=3778)
    probs = check_ranges({"fiber_turns": 1_000_000_000, "length_m": 0.17}, "t.csv")
    assert len(probs) == 1 and "<= 3777" in str(probs[0])


def test_identification_needs_a_response_and_bounded_intervals():
    # y = 0, 1, 2, 3 kPa: sum of squares about the mean 1.5^2 + 0.5^2 + 0.5^2 + 1.5^2 = 5 kPa^2
    y = np.array([0.0, 1e3, 2e3, 3e3])
    se_ok = np.array([0.01, 0.01, 0.1])
    check_identified(y, np.array([math.sqrt(0.45), 0, 0, 0]), se_ok)  # R^2 = 1 - 0.45 / 5 = 0.91
    assert MIN_R2 == 0.9
    with pytest.raises(InputError, match=r"R\^2 = 0\.89"):
        check_identified(y, np.array([math.sqrt(0.55), 0, 0, 0]), se_ok)
    edge = MAX_LN_HALF_WIDTH / 1.96
    check_identified(y, np.zeros(4), np.array([edge * 0.99, edge * 0.99, 1.0]))
    with pytest.raises(InputError, match="LP factor's 95 % interval is a factor 2.0"):
        check_identified(y, np.zeros(4), np.array([0.01, edge * 1.01, 1.0]))
    with pytest.raises(InputError, match="HP factor's 95 % interval is unbounded"):
        check_identified(y, np.zeros(4), np.array([np.inf, 0.01, 1.0]))


@pytest.mark.parametrize(
    "text,needle",
    [
        ("mode,stretch,stretch,nominal_stress_Pa\nuniaxial,1.1,1.2,1000\n", "'stretch' appears 2 times"),
        ("mode,stretch,strain,nominal_stress_Pa\nuniaxial,1.1,0.1,1000\n", "both 'stretch' and 'strain'"),
        ("mode,stretch,nominal_stress_Pa\nuniaxial,1000000000,1000\n", "above 20"),
    ],
)
def test_a_tensile_file_is_read_from_one_column_of_each(tmp_path, text, needle):
    p = tmp_path / "t.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=needle):
        read_tidy_csv(p)


def test_ogden_starts_are_bounded():
    data = {"uniaxial": (np.array([1.1, 1.3, 1.6, 2.0, 2.5]), np.array([1e5, 2.6e5, 4.5e5, 6.5e5, 9e5]))}
    for starts in (0, -1, 100_000_000):
        with pytest.raises(ParameterError, match="starts"):
            fit(data, model="ogden", terms=1, starts=starts)
