"""Hyperelastic models: hand-worked stresses, identities between models, energy consistency, stability."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from elastomers import hyperelastic as hy
from hea_core.errors import InputError, ModelError, ParameterError

MODELS = [
    hy.NeoHookean(1e5),
    hy.MooneyRivlin(1e5, 2e4),
    hy.Yeoh([1e5, -1e3, 50.0]),
    hy.Ogden(mu=[0.63e6, 0.0012e6, -0.01e6], alpha=[1.3, 5.0, -2.0]),
    hy.Gent(1e5, 10.0),
    hy.ArrudaBoyce(1e5, 2.0),
]
IDS = [m.name for m in MODELS]

# hand-worked nominal stresses at stretch 2 (Pa); formulas in the comments
HAND = [
    (hy.NeoHookean(1e5), "uniaxial", 1e5 * (2 - 0.25)),  # mu (l - l^-2)
    (hy.NeoHookean(1e5), "equibiaxial", 1e5 * (2 - 1 / 32)),  # mu (l - l^-5)
    (hy.NeoHookean(1e5), "planar", 1e5 * (2 - 0.125)),  # mu (l - l^-3)
    (hy.MooneyRivlin(1e5, 2e4), "uniaxial", 385000.0),  # 2 (l - l^-2)(C10 + C01/l)
    (hy.MooneyRivlin(1e5, 2e4), "equibiaxial", 708750.0),  # 2 (l - l^-5)(C10 + C01 l^2)
    (hy.MooneyRivlin(1e5, 2e4), "planar", 450000.0),  # 2 (l - l^-3)(C10 + C01)
    (hy.Yeoh([1e5, -1e3, 50.0]), "uniaxial", 338100.0),  # 2 (l - l^-2)(C1 + 2 C2 x + 3 C3 x^2), x = 2
    (hy.Ogden([1e5], [3.0]), "uniaxial", 1e5 * (4 - 2**-2.5)),  # mu (l^(a-1) - l^(-a/2-1))
    (hy.Ogden([1e5], [3.0]), "equibiaxial", 1e5 * (4 - 2**-7)),  # mu (l^(a-1) - l^(-2a-1))
    (hy.Ogden([1e5], [3.0]), "planar", 1e5 * (4 - 2**-4)),  # mu (l^(a-1) - l^(-a-1))
    (hy.Gent(1e5, 10.0), "uniaxial", 218750.0),  # mu (l - l^-2) / (1 - (I1-3)/Jm), I1 = 5
    # Arruda-Boyce, lm = 2, I1 = 5: dW/dI1 / mu = 0.5 + 0.125 + 0.0491071 + 0.0212054 + 0.0094033
    (hy.ArrudaBoyce(1e5, 2.0), "uniaxial", 2 * 1.75 * 1e5 * 0.7047158),
]


@pytest.mark.parametrize("model,mode,expected", HAND, ids=[f"{m.name}-{k}" for m, k, _ in HAND])
def test_hand_worked_stress(model, mode, expected):
    assert model.nominal_stress(2.0, mode) == pytest.approx(expected, rel=1e-6)


def test_ogden_1972_treloar_initial_modulus():
    # Ogden (1972) fit of Treloar's rubber: mu0 = (0.63*1.3 + 0.0012*5 + 0.01*2)/2 MPa = 0.4225 MPa
    assert MODELS[3].mu0 == pytest.approx(0.4225e6)


@given(st.floats(0.3, 6.0), st.sampled_from(hy.MODES), st.floats(1e3, 1e7))
def test_ogden_alpha2_and_mr_c01_0_equal_neo_hookean(lam, mode, mu):
    nh = hy.NeoHookean(mu).nominal_stress(lam, mode)
    assert hy.Ogden([mu], [2.0]).nominal_stress(lam, mode) == pytest.approx(nh, rel=1e-10)
    assert hy.MooneyRivlin(mu / 2, 0.0).nominal_stress(lam, mode) == pytest.approx(nh, rel=1e-10)
    assert hy.Yeoh([mu / 2]).nominal_stress(lam, mode) == pytest.approx(nh, rel=1e-10)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_small_strain_slope_is_3_mu0(model):
    h = 1e-6
    slope = (model.nominal_stress(1 + h) - model.nominal_stress(1 - h)) / (2 * h)
    assert slope == pytest.approx(3 * model.mu0, rel=1e-6)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
@pytest.mark.parametrize("mode", hy.MODES)
def test_stress_is_energy_derivative(model, mode):
    # along each load path the nominal stress is dW/dl (the other in-plane stress does no work:
    # it is zero in uniaxial, l2 is fixed in planar, and in equibiaxial W(l,l) gives 2 P)
    lam = np.array([0.8, 1.3, 1.9, 2.5])
    h = 1e-6
    l2 = {"uniaxial": lambda l: l**-0.5, "equibiaxial": lambda l: l, "planar": lambda l: np.ones_like(l)}[mode]
    dW = (model.energy(lam + h, l2(lam + h)) - model.energy(lam - h, l2(lam - h))) / (2 * h)
    factor = 2.0 if mode == "equibiaxial" else 1.0
    np.testing.assert_allclose(dW, factor * model.nominal_stress(lam, mode), rtol=1e-6)


@pytest.mark.parametrize("model", MODELS, ids=IDS)
def test_dict_round_trip(model):
    again = hy.model_from_dict(model.to_dict())
    assert type(again) is type(model) and again.params == pytest.approx(model.params)
    np.testing.assert_allclose(again.nominal_stress([1.2, 2.0], "planar"), model.nominal_stress([1.2, 2.0], "planar"))


def test_ogden_abaqus_conversion():
    o = MODELS[3]
    muA, a = o.to_abaqus()
    assert muA.sum() == pytest.approx(o.mu0)  # Abaqus: mu0 = sum mu_i
    back = hy.Ogden.from_abaqus(muA, a)
    np.testing.assert_allclose(back.mu, o.mu)
    d = {"model": "ogden", "convention": "abaqus", "params": {"mu1": 2e5, "alpha1": 2.0}}
    assert hy.model_from_dict(d).mu0 == pytest.approx(2e5)


def test_model_from_dict_errors():
    with pytest.raises(InputError, match="unknown model 'rubbery'"):
        hy.model_from_dict({"model": "rubbery", "params": {}})
    with pytest.raises(InputError, match="missing \\['C01'\\]"):
        hy.model_from_dict({"model": "mooney-rivlin", "params": {"C10": 1.0}})
    with pytest.raises(ParameterError, match="alpha1"):
        hy.Ogden([1e5], [0.0])


def test_gent_beyond_limit_raises():
    with pytest.raises(ModelError, match="extensibility limit"):
        hy.Gent(1e5, 3.0).nominal_stress(3.0)  # I1 - 3 = 9 + 2/3 - 3 > 3


def test_bad_mode_and_stretch():
    with pytest.raises(InputError, match="unknown mode 'shear-ish'"):
        hy.NeoHookean(1e5).nominal_stress(1.5, "shear-ish")
    with pytest.raises(InputError, match="stretch"):
        hy.NeoHookean(1e5).nominal_stress([1.0, -0.5])


def test_drucker_stability():
    assert hy.NeoHookean(1e5).drucker_stability().stable
    assert MODELS[3].drucker_stability((0.2, 8.0)).stable
    # C10 + C01 < 0: unstable already at the undeformed state
    rep = hy.MooneyRivlin(1e5, -1.5e5).drucker_stability((0.5, 3.0))
    assert not rep.stable
    assert any(u["stretch_from"] <= 1.0 <= u["stretch_to"] for u in rep.unstable)
    # Yeoh with a strongly negative C20 softens and becomes unstable at moderate stretch, not at 1
    rep = hy.Yeoh([1e5, -2e4, 1e3]).drucker_stability((0.5, 5.0))
    assert not rep.stable and "uniaxial" in rep.summary()
    assert all(not (u["stretch_from"] <= 1.0 <= u["stretch_to"]) for u in rep.unstable)
    # the Gent limit is reported as outside the domain, not as instability
    rep = hy.Gent(1e5, 5.0).drucker_stability((0.5, 5.0))
    assert rep.stable and rep.outside_domain


@settings(max_examples=30)
@given(st.floats(0.3, 4.0), st.floats(0.3, 4.0))
def test_biaxial_symmetry(l1, l2):
    for m in MODELS[:4]:
        a1, a2 = m.cauchy_stress_biaxial(l1, l2)
        b1, b2 = m.cauchy_stress_biaxial(l2, l1)
        assert a1 == pytest.approx(b2, rel=1e-9, abs=1e-6) and a2 == pytest.approx(b1, rel=1e-9, abs=1e-6)


@pytest.mark.parametrize(
    "make,name",
    [
        (lambda: hy.NeoHookean("soft"), "mu"),
        (lambda: hy.NeoHookean(None), "mu"),
        (lambda: hy.MooneyRivlin(None, 1.0), "C10"),
        (lambda: hy.Yeoh(["a", 1.0]), "C"),
        (lambda: hy.Ogden(["a"], [2.0]), "mu"),
        (lambda: hy.Gent(1e5, "x"), "Jm"),
        (lambda: hy.ArrudaBoyce("x", 2.0), "mu"),
    ],
)
def test_non_numeric_parameters_are_parameter_errors(make, name):
    # not a bare TypeError/ValueError from numpy: the project's error, naming the parameter
    with pytest.raises(ParameterError) as ei:
        make()
    assert ei.value.name == name


@pytest.mark.parametrize("l1,l2", [(0.0, 1.0), (1.2, -1.0), (float("nan"), 1.0), ([1.1, 0.0], 1.0)])
def test_biaxial_stress_and_energy_refuse_bad_stretch_instead_of_nan(l1, l2):
    for m in MODELS:
        with pytest.raises(InputError, match="stretch"):
            m.cauchy_stress_biaxial(l1, l2)
        with pytest.raises(InputError, match="stretch"):
            m.nominal_stress_biaxial(l1, l2)
        with pytest.raises(InputError, match="stretch"):
            m.energy(l1, l2)
