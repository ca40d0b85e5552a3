"""The bundled synthetic reference set ingests whole and says it is synthetic; its files come from the FEM,
so the reduced model's fits measure that model's form error: small for bending (the fits come close to the
moduli that generated it), large for force (the FEM's point-stop load cell pushes harder than the reduced
model's arc, so the fitted moduli fall below the generating ones); the real SRMD tensile files ingest as
material tests."""

from __future__ import annotations

import json

import pytest

from bench.fit import fit_group
from bench.store import Store
from hea.cli import main
from hea_core.paths import data_path

TRUE_MU = {"PUR": 3.5e6, "TPE": 1.15e6, "NR": 0.80e6, "PDMS": 0.42e6}  # data/bench/README.md


@pytest.fixture(scope="module")
def ref_store(tmp_path_factory):
    db = tmp_path_factory.mktemp("ref") / "ref.db"
    st = Store(db)
    rep = st.ingest([data_path("bench")])
    assert not rep.rejected, [f.problems for f in rep.rejected]
    yield st
    st.close()


def test_reference_set_is_complete_and_labelled(ref_store):
    tests = ref_store.tests()
    assert len(tests) == 18 and tests["synthetic"].all()
    assert set(tests["format"]) == {"csv", "lvm", "tdms"}
    assert (tests["generator"] == "scripts/make_bench_reference.py").all() and (tests["seed"] == 20161).all()
    pdms = tests[tests["material"] == "PDMS"]
    assert sorted(pdms["fiber_turns"].unique()) == [0, 60, 120, 180, 240, 300]
    for p in data_path("bench").iterdir():
        if p.suffix in (".csv", ".lvm", ".yaml", ".md"):
            assert "synthetic" in p.read_text().lower(), p
    readme = data_path("bench", "README.md").read_text()
    assert "20161" in readme and "make_bench_reference.py" in readme
    # the paper's step pattern: 0.5..5 bar in 0.5 bar steps, ten steps
    t = tests[tests["test_id"] == "TPE-240-force"].iloc[0]
    assert (t["step_start_Pa"], t["step_stop_Pa"], t["step_Pa"]) == (0.5e5, 5e5, 0.5e5)
    pts = ref_store.points(test_id="TPE-240-force")
    assert sorted(pts["step"].unique()) == list(range(10)) and pts["repeat"].max() == 3


def test_lvm_direction_inferred_like_the_generator(ref_store):
    pts = ref_store.points(test_id="NR-240-bending")
    counts = pts.groupby(["repeat", "direction"]).size()
    # 3 samples x (10 steps up, 9 down) per repeat
    assert set(counts.loc[(slice(None), "load")]) == {30} and set(counts.loc[(slice(None), "unload")]) == {27}


@pytest.mark.parametrize(
    "test_id,material",
    [("PDMS-240-bending", "PDMS"), ("NR-240-bending", "NR"), ("PUR-240-bending", "PUR")],
)
def test_fitted_bending_modulus_recovers_the_generating_value(ref_store, test_id, material):
    # bending files come from the FEM: the reduced model's form error (validated within 2.2 %) plus noise
    g = fit_group(ref_store.points(test_id=test_id), "bending", TRUE_MU[material])
    assert g.mu_Pa == pytest.approx(TRUE_MU[material], rel=0.03)
    lo, hi = g.ci_Pa
    # the repeat-clustered 95 % interval covers the generating value, and is not uselessly wide
    assert lo < TRUE_MU[material] < hi and lo < g.mu_Pa < hi and 0 < g.rel_se < 0.1
    # residuals are noise-sized: angle within 3 % of the largest angle rms (2 % repeat scatter)
    assert g.rmse < 0.03 * float(max(g.observed))


#: force tests whose data bound the modulus (the stiff PUR tube, the unreinforced PDMS tube), and those
#: whose 95 % interval is wider than the fit's own search range (a factor 10 either side)
IDENTIFIED_FORCE = ["PUR-240-force", "PDMS-0-force"]
UNIDENTIFIED_FORCE = ["TPE-240-force", "NR-240-force", "PDMS-240-force", "PDMS-120-force"]


@pytest.mark.parametrize("test_id", IDENTIFIED_FORCE)
def test_force_fits_measure_the_reduced_models_form_error(ref_store, test_id):
    # force files come from the FEM's load cell: a point stop on the tip, met after a free bend to 10 deg,
    # with the tube free to take an S shape under it. The reduced model's cell holds a constant-curvature
    # arc, which (like a clamped beam, 1 against 3/2 of M/L for a point stop) pushes less at the same
    # modulus: to push as hard the fit softens the wall, so the fitted modulus lies below the generating one
    material = test_id.split("-")[0]
    g = fit_group(ref_store.points(test_id=test_id), "force", TRUE_MU[material])
    assert g.mu_Pa is not None and 0.1 * TRUE_MU[material] < g.mu_Pa < TRUE_MU[material]


@pytest.mark.parametrize("test_id", UNIDENTIFIED_FORCE)
def test_soft_tube_force_fits_say_the_modulus_is_not_identified(ref_store, test_id):
    # the soft reinforced tubes meet the cell at 15-43 kPa; above it the force is mostly the pressure's
    # moment, and the arc model cannot follow the FEM for any modulus: the interval is wider than a factor
    # 10 either side, and the fit says so rather than report a number
    material = test_id.split("-")[0]
    g = fit_group(ref_store.points(test_id=test_id), "force", TRUE_MU[material])
    assert g.mu_Pa is None and g.ci_Pa is None and any("not identifiable" in n for n in g.notes)
    assert g.rmse > 10 * 0.004  # residuals many times the 0.004 N load-cell noise


def test_force_form_error_is_not_noise(ref_store):
    # the stiff PUR tube meets the cell late (136 kPa), where the wall moment dominates: a well-determined
    # fit whose 95 % interval excludes the generating modulus (form error beyond the repeat scatter)
    g = fit_group(ref_store.points(test_id="PUR-240-force"), "force", TRUE_MU["PUR"])
    assert g.ci_Pa[1] < TRUE_MU["PUR"]
    # the soft reinforced tubes: no modulus lets the arc model follow the FEM's forces, residuals are
    # many times the 0.004 N load-cell noise
    for test_id in ("PDMS-240-force", "TPE-240-force"):
        g = fit_group(ref_store.points(test_id=test_id), "force", TRUE_MU[test_id.split("-")[0]])
        assert g.rmse > 10 * 0.004


def test_force_files_follow_the_fem_contact(ref_store):
    # PUR's free tip reaches 10 deg at 136 kPa (FEM): below it the cell reads noise, above it the force rises
    pts = ref_store.points(test_id="PUR-240-force")
    load = pts[pts["direction"] == "load"].groupby("step")["force_N"].mean()
    assert abs(load[0]) < 0.02 and abs(load[1]) < 0.02  # 0.5 and 1 bar: not touching
    assert load[2] > 0.05 and (load.diff().iloc[2:] > 0).all()


def test_unidentifiable_modulus_is_said_not_faked(ref_store):
    # held straight (contact angle 0) the model's force p pi r_o^3 / L does not depend on the material
    pts = ref_store.points(test_id="TPE-240-force").assign(contact_angle_rad=0.0)
    g = fit_group(pts, "force")
    assert g.mu_Pa is None and g.ci_Pa is None and any("not identifiable" in n for n in g.notes)


def test_cli_fit_json_one_material(ref_store, capsys):
    capsys.readouterr()
    assert main(["bench", "fit", "--db", str(ref_store.path), "--material", "TPE", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    rows = {r["kind"]: r for r in doc["fits"]}
    assert set(rows) == {"bending", "force"}
    b = rows["bending"]
    assert b["mu_Pa"] == pytest.approx(1.15e6, rel=0.03) and b["true_mu_Pa"] == 1.15e6
    # Shore A 55 by Gent 1958: E = 2.967 MPa, mu = 0.989 MPa
    assert b["shore_mu_Pa"] == pytest.approx(0.989e6, rel=0.01)
    assert b["fit_over_shore"] == pytest.approx(b["mu_Pa"] / b["shore_mu_Pa"])


def test_srmd_files_ingest_as_material_tests(tmp_path, srmd_dir):
    files = sorted(srmd_dir.glob("*.csv"))[:3]
    with Store(tmp_path / "m.db") as st:
        rep = st.ingest(files)
        assert [f.status for f in rep.files] == ["ingested"] * 3
        tests = st.tests(kind="tensile")
        assert len(tests) == 3 and not tests["synthetic"].any()
        mp = st.material_points(tests["test_id"].iloc[0])
        assert (mp["strain"] > -1).all() and mp["stress_Pa"].max() > 1e5
        # cut after rupture (elastomers' reader): the last point is the highest stress
        assert mp["stress_Pa"].iloc[-1] == mp["stress_Pa"].max()
        assert st.ingest(files[:1]).files[0].status == "duplicate"
        assert len(st.points()) == 0  # no actuator points from tensile files


def test_fit_results_are_cached_by_fingerprint(tmp_path, monkeypatch):
    import bench.fit as bf

    from .conftest import force_frame, write_force

    with Store(tmp_path / "c.db") as st:
        st.ingest([data_path("bench", "bending_TPE.lvm")])
        first = bf.fit_all(st)
        calls = []
        real = bf.fit_group
        monkeypatch.setattr(bf, "fit_group", lambda *a, **k: calls.append(1) or real(*a, **k))
        again = bf.fit_all(st)
        assert calls == [] and again.equals(first)
        # a new test in another group fits only that group; the cached one is not refitted
        meta = {
            "material": "TPE",
            "fiber_turns": 240,
            "steps": {"start": 0.5, "stop": 2.0, "step": 0.5, "unit": "bar"},
            "contact_angle_deg": 10,
        }
        st.ingest([write_force(tmp_path / "f.csv", "csv", force_frame(), meta=meta)])
        third = bf.fit_all(st)
        assert calls == [1] and len(third) == 2
        assert third[third["kind"] == "bending"].reset_index(drop=True).equals(first)


def test_group_with_no_point_inside_the_model_gives_no_numbers_not_nan():
    # 0 turns at 5 MPa: the wall balloons beyond the shell model for every modulus searched
    import json

    import pandas as pd

    from bench.fit import fit_group
    from hea_core.output import dumps

    n = 6
    pts = pd.DataFrame(
        {
            "test_id": "t",
            "repeat": [1, 1, 1, 2, 2, 2],
            "step": [0, 1, 2] * 2,
            "direction": "load",
            "pressure_Pa": [4e6, 5e6, 6e6] * 2,
            "angle_rad": [1.0] * n,
            "material": "PDMS",
            "fiber_turns": 0,
            "length_m": 0.17,
            "r_out_m": 0.008,
            "r_in_m": 0.005,
            "contact_angle_rad": 0.0,
        }
    )
    g = fit_group(pts, "bending")
    assert g.n_excluded == n and g.mu_Pa is None and g.rmse is None
    assert json.loads(dumps(g.row()))["rmse"] is None
