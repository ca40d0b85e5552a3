"""Materials library and Shore A -> modulus conversions (hand-worked values)."""

from __future__ import annotations

import warnings

import pytest
from hypothesis import given
from hypothesis import strategies as st

from elastomers import hardness, library
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError, ParameterError, RangeWarning


def test_paper_materials_and_geometry():
    df = library.load_materials()
    paper = df.set_index("name").loc[list(library.PAPER_MATERIALS)]
    assert list(paper["shore_a"]) == [85, 55, 45, 37]
    assert list(paper["supplier"][:2]) == ["Oy Toppi Ab", "Teknikum Oy"]
    assert (paper["length_m"] == 0.170).all()
    assert (paper["r_out_m"] == 0.008).all() and (paper["r_in_m"] == 0.005).all()
    assert paper.loc["NR", "cap_length_m"] == pytest.approx(0.015)
    assert paper.loc["PDMS", "cap_length_m"] == pytest.approx(0.0015)
    assert df["source"].str.len().min() > 10
    assert df["density_source"].str.len().min() > 10
    assert ((df["density_kg_per_m3"] > 800) & (df["density_kg_per_m3"] < 1500)).all()


def test_get_material():
    m = library.get_material("pdms")
    assert m.name == "PDMS" and m.shore_a == 37.0 and m.density_kg_per_m3 == 1030.0
    eco = library.get_material("Ecoflex 00-30")
    assert eco.shore_a is None and eco.hardness_scale == "00" and eco.srmd_file == "Ecoflex 00-30.csv"
    with pytest.raises(InputError, match="unknown material 'unobtainium'.*PDMS"):
        library.get_material("unobtainium")


def test_gent_hand_worked():
    # S = 45: 0.0981 * (56 + 343.0512) / (0.137505 * (254 - 114.3)) = 39.147 / 19.2094 = 2.0379 MPa
    e = hardness.shore_a_to_modulus(45, "gent")
    assert e.E_Pa == pytest.approx(2.0379e6, rel=1e-4)
    assert e.mu_Pa == pytest.approx(e.E_Pa / 3)
    assert e.in_range and e.warning is None


def test_loglinear_hand_worked():
    # S = 45: 10 ** (1.0575 - 0.6403) = 10 ** 0.4172 = 2.6134 MPa
    e = hardness.shore_a_to_modulus(45, "loglinear")
    assert e.E_Pa == pytest.approx(2.6134e6, rel=1e-4)


def test_bs903_hand_worked():
    # E = 1 MPa: S = 100 erf(0.3186) = 34.77; inverse of S = 45: erfinv(0.45) = 0.422680 -> 1.7600 MPa
    assert hardness.modulus_to_shore_a(1e6, "bs903") == pytest.approx(34.77, abs=0.01)
    e = hardness.shore_a_to_modulus(45, "bs903")
    assert e.E_Pa == pytest.approx(1.7600e6, rel=1e-4)


def test_out_of_range_warns_but_returns():
    with pytest.warns(RangeWarning, match="outside the gent range 40-95"):
        e = hardness.shore_a_to_modulus(37, "gent")
    assert not e.in_range and e.E_Pa > 0 and "extrapolation" in e.warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not hardness.shore_a_to_modulus(85, "loglinear", warn=False).in_range


@pytest.mark.parametrize("bad", [-1, 100, 120, float("nan"), "soft"])
def test_bad_shore(bad):
    with pytest.raises(ParameterError, match="shore_a"):
        hardness.shore_a_to_modulus(bad, "gent")


def test_unknown_method():
    with pytest.raises(InputError, match="unknown method 'vibes'"):
        hardness.shore_a_to_modulus(50, "vibes")


@given(st.floats(1.0, 98.0), st.sampled_from(hardness.METHODS))
def test_inverse_round_trip_and_monotone(s, method):
    e1 = hardness.shore_a_to_modulus(s, method, warn=False).E_Pa
    e2 = hardness.shore_a_to_modulus(s + 0.5, method, warn=False).E_Pa
    assert e2 > e1 > 0
    assert hardness.modulus_to_shore_a(e1, method) == pytest.approx(s, abs=1e-6)


def test_default_model_pdms_states_method():
    with pytest.warns(RangeWarning):
        m = hardness.default_model("PDMS")
    assert isinstance(m, NeoHookean)
    E = hardness.gent_E_Pa(37.0)
    assert m.mu == pytest.approx(E / 3)
    assert "gent" in m.source and "Shore A 37" in m.source
    m2 = hardness.default_model(55, method="loglinear")
    assert m2.mu == pytest.approx(1e6 * 10 ** (0.0235 * 55 - 0.6403) / 3)
    with pytest.raises(InputError, match="no Shore A"):
        hardness.default_model("Ecoflex 00-30")


@pytest.mark.parametrize("bad", ["x", None, float("nan"), -1.0, 0.0])
def test_modulus_to_shore_a_bad_modulus_is_parameter_error(bad):
    with pytest.raises(ParameterError, match="E_Pa"):
        hardness.modulus_to_shore_a(bad)
