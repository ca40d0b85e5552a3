"""Fitting: exact recovery from model-generated data, recovery from noisy synthetic data, warnings,
and the real SRMD curves."""

from __future__ import annotations

import json

import numpy as np
import pytest

from elastomers import hyperelastic as hy
from elastomers.fitting import fit
from elastomers.readers import read_srmd_file, read_tensile
from hea_core.errors import InputError
from hea_core.paths import data_path

SYN = data_path("elastomers", "synthetic_ogden3.csv")


def _data(model, modes=hy.MODES, hi=3.0, n=12):
    return {m: (np.geomspace(1.05, hi, n), model.nominal_stress(np.geomspace(1.05, hi, n), m)) for m in modes}


@pytest.mark.parametrize(
    "truth,kw",
    [
        (hy.NeoHookean(2e5), {"model": "neo-hookean"}),
        (hy.MooneyRivlin(1.5e5, 3e4), {"model": "mooney-rivlin"}),
        (hy.Yeoh([1e5, -2e3, 80.0]), {"model": "yeoh", "terms": 3}),
        (hy.Gent(1e5, 30.0), {"model": "gent"}),
        (hy.ArrudaBoyce(1e5, 3.0), {"model": "arruda-boyce"}),
        (hy.Ogden([3e5, -2e3], [1.8, -3.0]), {"model": "ogden", "terms": 2}),
    ],
    ids=lambda v: getattr(v, "name", ""),
)
def test_exact_recovery_from_model_data(truth, kw):
    r = fit(_data(truth), **kw)
    assert r.model.mu0 == pytest.approx(truth.mu0, rel=1e-5)
    for m in hy.MODES:
        assert r.metrics[m]["mean_rel_error"] < 1e-5
        assert r.metrics[m]["r2"] > 1 - 1e-9
    if kw["model"] != "ogden":  # Ogden terms may come back in another order
        assert list(r.params.values()) == pytest.approx(list(truth.params.values()), rel=1e-4)
    else:
        order = np.argsort(r.model.alpha)
        np.testing.assert_allclose(r.model.alpha[order], np.sort(truth.alpha), rtol=1e-4)


def test_ogden3_recovers_parameters_from_noisy_synthetic_data():
    df = read_tensile(SYN)
    assert len(df) == 55 and set(df["mode"]) == set(hy.MODES)
    r = fit(df, "ogden", terms=3)
    o = r.model
    order = np.argsort(o.alpha)
    alpha, mu = o.alpha[order], o.mu[order]
    truth_alpha, truth_mu = np.array([-2.0, 1.3, 5.0]), np.array([-0.01e6, 0.63e6, 0.0012e6])
    np.testing.assert_allclose(alpha, truth_alpha, rtol=0.1)
    assert mu[1] == pytest.approx(truth_mu[1], rel=0.05)
    assert o.mu0 == pytest.approx(0.4225e6, rel=0.03)
    # the truth lies within 4 standard errors of the estimates (2 % noise)
    se = r.std_errors
    for k, (a_true) in zip(range(3), truth_alpha):
        name = f"alpha{order[k] + 1}"
        assert abs(alpha[k] - a_true) < 4 * se[name]
    assert r.stable and not r.warnings
    for m in hy.MODES:
        assert 0.005 < r.metrics[m]["mean_rel_error"] < 0.03  # the 2 % noise, not a perfect fit
    assert json.loads(json.dumps(r.to_dict()))["model"] == "ogden"


def test_noisy_neo_hookean_std_error_covers_truth():
    rng = np.random.default_rng(7)
    lam = np.linspace(1.1, 3.0, 40)
    P = hy.NeoHookean(3e5).nominal_stress(lam) * (1 + 0.03 * rng.standard_normal(lam.size))
    r = fit({"uniaxial": (lam, P)}, "neo-hookean")
    assert abs(r.params["mu"] - 3e5) < 4 * r.std_errors["mu"]
    assert 0 < r.std_errors["mu"] < 0.02 * 3e5


def test_uniaxial_only_mooney_rivlin_is_flagged_unstable():
    # the classic failure: an absolute least-squares MR fit to uniaxial data of a rubber that stiffens
    # to stretch 7 (Treloar-like) gets C10 + C01 < 0; the relative fit of the same data stays stable
    df = read_tensile(SYN)
    r = fit(df, "mooney-rivlin", modes="uniaxial", residual="absolute")
    assert r.params["C10"] + r.params["C01"] < 0
    assert not r.stable
    assert any("C10 + C01" in w for w in r.warnings) and any("Drucker-unstable" in w for w in r.warnings)
    assert fit(df, "mooney-rivlin", modes="uniaxial").stable


def test_modes_subset_and_errors():
    df = read_tensile(SYN)
    r = fit(df, "yeoh", terms=2, modes="uniaxial,planar", residual="absolute")
    assert set(r.metrics) == {"uniaxial", "planar"} and r.n_points == 40
    with pytest.raises(InputError, match="unknown mode 'torsion'"):
        fit(df, "yeoh", modes="torsion")
    uni = df[df["mode"] == "uniaxial"]
    with pytest.raises(InputError, match="mode 'planar' requested but the data has only uniaxial"):
        fit(uni, "yeoh", modes=["planar"])
    with pytest.raises(InputError, match="unknown model"):
        fit(df, "hookean")
    with pytest.raises(InputError, match="residual"):
        fit(df, "yeoh", residual="squared")


def test_dragon_skin_30_yeoh_fit_is_stable(srmd_dir):
    df = read_srmd_file(srmd_dir / "Dragon Skin 30.csv")
    r = fit(df, "yeoh", terms=3)
    assert r.stable, r.stability.summary()
    assert r.metrics["uniaxial"]["r2"] > 0.98
    # initial shear modulus of the fit (Pa): 2 C10, of the order of the supplier's 100 % modulus / 3
    assert 1.5e5 < r.model.mu0 < 3e5


def test_uniaxial_only_ogden3_of_real_data_is_ill_conditioned(srmd_dir):
    df = read_srmd_file(srmd_dir / "Ecoflex 00-30.csv").iloc[::5]
    r = fit(df, "ogden", terms=3, starts=2)
    assert any("ill-conditioned" in w for w in r.warnings)


def test_ogden_fit_is_deterministic_and_more_starts_do_not_hurt():
    df = read_tensile(SYN)
    a = fit(df, "ogden", terms=3, seed=3)
    b = fit(df, "ogden", terms=3, seed=3)
    assert a.params == b.params
    c = fit(df, "ogden", terms=3, seed=3, starts=8)
    assert c.cost <= a.cost * (1 + 1e-9)


def test_ogden_with_fewer_points_than_parameters_is_input_error():
    lam = np.array([1.1, 1.5, 2.0])
    P = hy.NeoHookean(1e5).nominal_stress(lam)
    with pytest.raises(InputError, match="3 data point\\(s\\) cannot determine the 4 parameters") as ei:
        fit({"uniaxial": (lam, P)}, "ogden", terms=2)
    assert ei.value.column == "terms"


def test_modulus_pinned_at_its_bound_is_warned():
    # stresses of the wrong sign (tension read as compression): the bounded fit returns mu ~ 0; say so
    lam = np.array([1.1, 1.5, 2.0])
    P = hy.NeoHookean(1e5).nominal_stress(lam)
    r = fit({"uniaxial": (lam, -P)}, "neo-hookean")
    assert r.params["mu"] < 1.0
    assert any("lower bound" in w for w in r.warnings)
    assert not any("lower bound" in w for w in fit({"uniaxial": (lam, P)}, "neo-hookean").warnings)


@pytest.mark.parametrize(
    "model,terms,n_par",
    [
        ("mooney-rivlin", 3, 2),
        ("yeoh", 3, 3),
        ("yeoh", 2, 2),
        ("ogden", 3, 6),
        ("gent", 3, 2),
        ("arruda-boyce", 3, 2),
    ],
)
def test_fewer_points_than_parameters_is_an_error_for_every_model(model, terms, n_par):
    # before: a 3-term Yeoh through one point wrote three parameters with exit 0 (only Ogden refused)
    one = {"uniaxial": (np.array([1.5]), np.array([1e5]))}
    with pytest.raises(InputError, match=f"1 data point\\(s\\) cannot determine the {n_par} parameters") as ei:
        fit(one, model, terms=terms)
    assert ei.value.column == ("terms" if model in ("yeoh", "ogden") else "model")
    # repeated points at one stretch are one equation
    same = {"uniaxial": (np.full(4, 1.5), np.full(4, 1e5))}
    with pytest.raises(InputError, match="4 data point\\(s\\) \\(1 distinct stretch/load-case pair\\(s\\)\\)"):
        fit(same, model, terms=terms)


def test_as_many_points_as_parameters_still_fits():
    lam = np.array([1.2, 1.8])
    P = hy.MooneyRivlin(1.5e5, 3e4).nominal_stress(lam)
    res = fit({"uniaxial": (lam, P)}, "mooney-rivlin")
    assert res.params["C10"] == pytest.approx(1.5e5, rel=1e-6) and "no standard errors" in " ".join(res.warnings)
    assert fit({"uniaxial": (lam[:1], P[:1])}, "neo-hookean").n_points == 1


def test_cli_fit_of_one_point_names_the_flag(tmp_path, capsys):
    from hea.cli import main

    p = tmp_path / "one.csv"
    p.write_text("mode,stretch,nominal_stress_kPa\nuniaxial,1.5,100\n")
    assert main(["materials", "fit", str(p), "--model", "yeoh", "--terms", "3", "--json"]) == 2
    cap = capsys.readouterr()
    assert (
        cap.out == "" and "--terms 3: 1 data point(s) cannot determine the 3 parameters of the 3-term yeoh" in cap.err
    )
