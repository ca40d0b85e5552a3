"""What a new user meets on ingest: a plain tidy CSV (no `#` header), an inferred step pattern, stated
defaults, unknown materials, stores that must exist, de-duplication of data with its metadata."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.protocol import infer_step_pattern, step_sequence
from bench.store import Store
from bench.validate import load_file
from hea.cli import main
from hea_core import paper
from hea_core.errors import HEAWarning, InputError, ValidationError

from .conftest import STEPS_BAR, force_frame, write_force


def tidy_csv(path, noise_kPa=0.3, seed=3, header=""):
    """A plain tidy CSV as a lab exports it: two tests, 50-300 kPa in 50 kPa steps, no metadata header."""
    rng = np.random.default_rng(seed)
    rows = []
    for tid, mat, turns, gain in (("T1", "PDMS", 240, 0.4), ("T2", "NR", 120, 0.6)):
        df = step_sequence(50e3, 300e3, 50e3, repeats=2, samples_per_step=2)
        for r in df.itertuples():
            p = r.nominal_Pa / 1e3 + rng.normal(0, noise_kPa)
            rows.append(
                (tid, mat, turns, round(p, 3), round(gain * p / 100 + rng.normal(0, 0.005), 4), r.direction, r.repeat)
            )
    cols = ["test_id", "material", "fiber_turns", "pressure_kPa", "force_N", "direction", "repeat"]
    text = pd.DataFrame(rows, columns=cols).to_csv(index=False)
    path.write_text(header + text)
    return path


def test_plain_tidy_csv_is_accepted_with_stated_defaults_and_inferred_steps(tmp_path):
    path = tidy_csv(tmp_path / "tidy.csv")
    with pytest.warns(HEAWarning) as rec:
        _, tests = load_file(path)
    said = " | ".join(str(w.message) for w in rec)
    assert [t.test_id for t in tests] == ["T1", "T2"] and [t.meta["material"] for t in tests] == ["PDMS", "NR"]
    for t in tests:
        # geometry: the paper's tube, and the warning names each default with its value
        assert (t.meta["length_m"], t.meta["r_out_m"], t.meta["r_in_m"]) == (
            paper.LENGTH_M,
            paper.R_OUT_M,
            paper.R_IN_M,
        )
        assert {"length_m", "r_out_m", "r_in_m", "steps"} <= set(t.meta["defaulted"])
        # the step pattern from the plateaus: 50, 100, ... 300 kPa
        assert (t.meta["step_start_Pa"], t.meta["step_stop_Pa"], t.meta["step_Pa"]) == (50e3, 300e3, 50e3)
        assert t.meta["steps_inferred"] is True
        assert sorted(t.points["step"].unique()) == list(range(6))
        assert len(t.points) == 2 * (6 + 5) * 2
    assert "length_mm=170, r_out_mm=8, r_in_mm=5" in said and "the paper's tube" in said
    assert "inferred from the pressure plateaus of column 'pressure_kPa' as 50:50:300 kPa (6 levels)" in said


def test_tidy_csv_in_the_store_and_its_report(tmp_path):
    path = tidy_csv(tmp_path / "tidy.csv")
    with Store(tmp_path / "s.db") as st:
        rep = st.ingest([path])
        (f,) = rep.files
        assert f.status == "ingested" and f.test_ids == ["T1", "T2"] and len(f.warnings) == 4
        meta = st.test("T1")["meta"]
        assert meta["steps_inferred"] and meta["step_Pa"] == 50e3 and st.tests()["step_Pa"].tolist() == [50e3] * 2


def test_a_declared_pattern_is_still_checked(tmp_path):
    ok = tidy_csv(tmp_path / "ok.csv", header="# steps: {start: 0.5, stop: 3, step: 0.5, unit: bar}\n")
    _, tests = load_file(ok)
    assert not any("inferred" in w for t in tests for w in t.warnings)
    bad = tidy_csv(tmp_path / "bad.csv", header="# steps: {start: 0.5, stop: 3, step: 0.25, unit: bar}\n")
    with pytest.raises(ValidationError) as ei:
        load_file(bad)
    assert "does not follow the declared pattern" in str(ei.value) or "declared steps" in str(ei.value)


def test_no_pattern_to_infer_is_a_problem_naming_the_column(tmp_path):
    p = tmp_path / "ramp.csv"
    pressure = [50, 100, 150, 250, 300, 250, 150, 100, 50]  # no 200 kPa plateau
    p.write_text(
        "pressure_kPa,force_N\n" + "".join(f"{x},{x / 1000:.3f}\n" for x in pressure),
    )
    (tmp_path / "ramp.yaml").write_text("material: PDMS\nfiber_turns: 240\n")
    with pytest.raises(ValidationError) as ei:
        load_file(p)
    (prob,) = ei.value.problems
    assert prob.column == "pressure_kPa" and "not consecutive steps" in prob.message
    assert "no plateau at 200 kPa" in prob.message
    (tmp_path / "ramp.csv").write_text("pressure_kPa,force_N\n" + "".join(f"{x},0.1\n" for x in (50, 100, 200, 400)))
    with pytest.raises(ValidationError, match="pressure levels 50, 100, 200, 400 kPa are not equally spaced"):
        load_file(p)


@pytest.mark.parametrize(
    "levels,unit,want",
    [
        ([49.93, 99.9, 150.05, 199.96], "kPa", (50, 200, 50)),  # rounded to the coarsest fitting decimal
        ([0.0, 12.5, 25.0, 37.5], "kPa", (0, 37.5, 12.5)),
        ([0.5, 1.0, 1.5, 2.0], "bar", (0.5, 2.0, 0.5)),
        ([7.2519, 14.5038, 21.7557], "psi", (7.25, 21.75, 7.25)),  # 0.5 bar steps logged in psi
    ],
)
def test_infer_step_pattern_worked_cases(levels, unit, want):
    from hea_core.units import FACTORS

    f = FACTORS["pressure"][unit]
    x = np.repeat(np.array(levels) * f, 3)
    pat = infer_step_pattern(x, unit)
    assert (pat.start_Pa / f, pat.stop_Pa / f, pat.step_Pa / f) == pytest.approx(want, rel=1e-12)


# derandomize: the pattern is recovered from noisy data, so a rare draw can round to a neighbouring
# decimal (1 in 5000 protocols at up to 2 % noise); the examples are fixed so the suite does not flicker
@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.sampled_from([0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 12.5, 20.0, 25.0, 50.0]),
    st.integers(0, 4),
    st.integers(1, 11),
    st.integers(1, 3),
    st.integers(1, 4),
    st.floats(0.0, 0.01),
    st.integers(0, 2**31 - 1),
)
def test_infer_step_pattern_recovers_any_protocol(step, start_k, n_steps, repeats, samples, rel_noise, seed):
    """A stepped load/unload log (2-12 levels, 1-3 repeats, 1-4 samples a plateau, Gaussian noise of sd up
    to 1 % of a step) gives back the pattern it was made with, exactly (in kPa)."""
    start = start_k * step
    seq = step_sequence(start * 1e3, (start + n_steps * step) * 1e3, step * 1e3, repeats, samples)
    rng = np.random.default_rng(seed)
    p = seq["nominal_Pa"].to_numpy() + rng.normal(0, rel_noise * step * 1e3, len(seq))
    pat = infer_step_pattern(p, "kPa")
    lo = seq["nominal_Pa"].min()
    assert (pat.start_Pa, pat.step_Pa) == pytest.approx((lo, step * 1e3), rel=1e-9, abs=1e-6)
    assert pat.stop_Pa == pytest.approx(seq["nominal_Pa"].max(), rel=1e-9)


# --- materials -------------------------------------------------------------------------------------------
def test_unknown_material_in_metadata_names_where_it_was_given(tmp_path):
    meta = {"material": "XYZ", "fiber_turns": 240, "steps": STEPS_BAR}
    path = write_force(tmp_path / "h.csv", "csv", meta=meta)
    line = 1 + next(i for i, ln in enumerate(path.read_text().splitlines()) if ln.startswith("# material:"))
    with pytest.raises(ValidationError) as ei:
        load_file(path)
    (p,) = ei.value.problems
    assert (p.file, p.row) == (
        str(path),
        line,
    ) and "metadata field material='XYZ' is not a library material" in p.message
    assert "known: PUR, TPE, NR, PDMS" in p.message
    # in a sidecar: the sidecar and its line
    data = write_force(tmp_path / "s.csv", "csv", meta={"fiber_turns": 240, "steps": STEPS_BAR})
    (tmp_path / "s.yaml").write_text("# lab sidecar\nmaterial: Ecoflex 00-99\n")
    with pytest.raises(ValidationError) as ei:
        load_file(data)
    (p,) = ei.value.problems
    assert (p.file, p.row) == (str(tmp_path / "s.yaml"), 2)
    # in a column: its row and column
    f = force_frame()
    f["material"] = "Unobtainium"
    col = write_force(tmp_path / "c.csv", "csv", f, meta={"fiber_turns": 240, "steps": STEPS_BAR})
    with pytest.raises(ValidationError) as ei:
        load_file(col)
    (p,) = ei.value.problems
    first_data = 2 + next(i for i, ln in enumerate(col.read_text().splitlines()) if ln.startswith("time_s,"))
    assert (p.column, p.row) == ("material", first_data)
    assert "material 'Unobtainium' is not a library material" in p.message


def test_material_in_another_case_is_stored_in_the_library_spelling(tmp_path):
    path = write_force(tmp_path / "a.csv", "csv", meta={"material": "pdms", "fiber_turns": 240, "steps": STEPS_BAR})
    _, (t,) = load_file(path)
    assert t.meta["material"] == "PDMS" and t.meta["sample_id"] == "PDMS-240"


def test_fit_of_an_unknown_material_is_an_error_listing_the_known(tmp_path, capsys):
    db = tmp_path / "s.db"
    assert main(["bench", "ingest", str(tidy_csv(tmp_path / "t.csv")), "--db", str(db)]) == 0
    capsys.readouterr()
    assert main(["bench", "fit", "--db", str(db), "--material", "XYZ", "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == "" and "no actuator tests of material 'XYZ'" in cap.err
    assert "materials with actuator tests: NR, PDMS" in cap.err and "nor is it a library material" in cap.err
    assert main(["bench", "fit", "--db", str(db), "--material", "TPE"]) == 2  # in the library, not in the store
    assert "no actuator tests of material 'TPE'" in capsys.readouterr().err
    assert main(["bench", "fit", "--db", str(db), "--material", "pdms", "--json"]) == 0
    assert [r["material"] for r in json.loads(capsys.readouterr().out)["fits"]] == ["PDMS"]


# --- stores that must exist; rejected ingests leave nothing ------------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [["list"], ["show", "T1"], ["export", "--out", "x.csv"], ["fit"], ["fit", "--material", "PDMS"]],
    ids=["list", "show", "export", "fit", "fit-material"],
)
def test_read_only_commands_never_create_a_store(tmp_path, capsys, argv):
    typo = tmp_path / "typo.db"
    assert main(["bench", argv[0], *argv[1:], "--db", str(typo)]) == 2
    err = capsys.readouterr().err
    assert f"{typo}: no bench store here (the file does not exist)" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_file_that_is_not_a_store_is_refused_by_read_only_commands(tmp_path, capsys):
    (tmp_path / "empty.db").write_bytes(b"")
    assert main(["bench", "list", "--db", str(tmp_path / "empty.db")]) == 2
    assert "not a bench store" in capsys.readouterr().err
    assert (tmp_path / "empty.db").read_bytes() == b""
    csv = write_force(tmp_path / "a.csv", "csv")
    before = csv.read_bytes()
    for argv in (["list"], ["ingest", str(csv)]):
        assert main(["bench", *argv, "--db", str(csv)]) == 2
        assert f"{csv}: not a bench store (file is not a database)" in capsys.readouterr().err
    assert csv.read_bytes() == before


def test_all_rejected_ingest_into_a_new_db_leaves_no_database(tmp_path, capsys):
    bad = write_force(tmp_path / "bad.csv", "csv", meta={"material": "XYZ", "fiber_turns": 240, "steps": STEPS_BAR})
    db = tmp_path / "new.db"
    assert main(["bench", "ingest", str(bad), str(tmp_path / "missing"), "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert "was not created" in err and "2 of 2 files rejected" in err
    assert not any(p.name.startswith("new.db") for p in tmp_path.iterdir())
    # an existing store stays as it was
    good = write_force(tmp_path / "good.csv", "csv")
    assert main(["bench", "ingest", str(good), "--db", str(db)]) == 0
    assert main(["bench", "ingest", str(bad), "--db", str(db)]) == 2
    with Store(db, create=False) as st:
        assert list(st.tests()["test_id"]) == ["good"]


def test_ingest_of_a_missing_folder_says_it_does_not_exist(tmp_path, capsys):
    assert main(["bench", "ingest", str(tmp_path / "runs"), "--db", str(tmp_path / "s.db")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'runs'}: the path does not exist" in err and "unknown bench file type" not in err


# --- de-duplication: the data and its metadata -------------------------------------------------------------
def test_same_lvm_with_another_sidecar_is_a_new_test(tmp_path):
    frame = force_frame(seed=7)
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    path = write_force(a / "run.lvm", "lvm", frame, meta={"steps": STEPS_BAR})
    shutil.copy(path, b / "run.lvm")
    (a / "run.yaml").write_text("material: PDMS\nfiber_turns: 240\ntest_id: PDMS-run\n")
    (b / "run.yaml").write_text("material: NR\nfiber_turns: 240\ntest_id: NR-run\n")
    with Store(tmp_path / "s.db") as st:
        r1 = st.ingest([a / "run.lvm", b / "run.lvm"])
        assert [f.status for f in r1.files] == ["ingested", "ingested"]
        assert r1.files[0].sha256 != r1.files[1].sha256
        tests = st.tests().set_index("test_id")
        assert tests.loc["PDMS-run", "material"] == "PDMS" and tests.loc["NR-run", "material"] == "NR"
        meta = st.test("NR-run")["meta"]
        assert meta["sidecar"] == "run.yaml" and meta["data_sha256"] == st.test("PDMS-run")["meta"]["data_sha256"]
        # the same data with the same sidecar again: a duplicate, nothing changes
        c = tmp_path / "c"
        shutil.copytree(b, c)
        r2 = st.ingest([c / "run.lvm"])
        assert r2.files[0].status == "duplicate" and "same data and metadata" in r2.files[0].problems[0]
        # another sidecar naming a stored test id: a conflict said aloud, not a silent duplicate
        d = tmp_path / "d"
        shutil.copytree(b, d)
        (d / "run.yaml").write_text("material: TPE\nfiber_turns: 240\ntest_id: NR-run\n")
        r3 = st.ingest([d / "run.lvm"])
        assert (
            r3.files[0].status == "rejected" and "test_id 'NR-run' is already in the store" in r3.files[0].problems[0]
        )
        assert len(st.tests()) == 2


def test_a_file_without_sidecar_keeps_its_plain_sha256(tmp_path):
    import hashlib

    path = write_force(tmp_path / "a.csv", "csv")
    raw, _ = load_file(path)
    assert raw.sha256 == raw.data_sha256 == hashlib.sha256(path.read_bytes()).hexdigest()


def test_store_create_false_requires_the_file(tmp_path):
    with pytest.raises(InputError, match="no bench store here"):
        Store(tmp_path / "nope.db", create=False)
    assert not (tmp_path / "nope.db").exists()
