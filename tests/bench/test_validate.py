"""Every kind of bad file is rejected with file:row, all problems at once, and the store is unchanged."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from bench.store import Store
from bench.validate import load_file
from bench.writers import with_units, write_csv
from hea.cli import main
from hea_core.errors import ValidationError

from .conftest import STEPS_BAR, force_frame, write_force

META = {"material": "PDMS", "fiber_turns": 240, "steps": STEPS_BAR}
HEADER_LINES = 4  # 3 metadata lines + the header row: data row i (0-based) is on line i + 5


def _csv(tmp_path, frame, meta=META, name="bad.csv", text=None):
    """Write ``frame`` (SI) with pressure in bar; ``text`` = {(row, column): raw cell} edits after."""
    u = with_units(frame, {"pressure": "bar"})
    if text:
        u = u.astype(object)
        for (i, c), v in text.items():
            u.loc[i, c] = v
    return write_csv(tmp_path / name, u, meta)


def _problems(path):
    with pytest.raises(ValidationError) as ei:
        load_file(path)
    return ei.value.problems


def _row(i):
    return i + HEADER_LINES + 1


def test_nan_inf_and_text(tmp_path):
    probs = _problems(
        _csv(tmp_path, force_frame(), text={(3, "force_N"): "nan", (7, "force_N"): "inf", (9, "force_N"): "abc"})
    )
    assert [(p.row, p.column) for p in probs] == [(_row(3), "force_N"), (_row(7), "force_N"), (_row(9), "force_N")]
    assert "NaN/inf" in probs[0].message and "'abc' is not a number" in probs[2].message


def test_pressure_out_of_range_and_off_pattern(tmp_path):
    f = force_frame()
    f.loc[2, "pressure_Pa"] = 3.0e5  # 3 bar > 2 bar top step (+0.05 tolerance)
    f.loc[4, "pressure_Pa"] = 1.2e5  # between steps 1.0 and 1.5 bar
    probs = _problems(_csv(tmp_path, f))
    msgs = {p.row: p.message for p in probs}
    assert "outside the declared range [0.45, 2.05] bar" in msgs[_row(2)]
    assert "does not follow the declared steps 0.5:0.5:2 bar within 0.05 bar" in msgs[_row(4)]


def test_negative_and_over_range_force(tmp_path):
    f = force_frame()
    f.loc[0, "force_N"] = -0.02  # -0.02 N is within 3 x 0.01 N noise: accepted
    f.loc[1, "force_N"] = -0.5
    f.loc[6, "force_N"] = 10.5
    probs = _problems(_csv(tmp_path, f))
    assert [p.row for p in probs] == [_row(1), _row(6)]
    assert "negative force -0.5 N" in probs[0].message and "over the load cell range (10 N)" in probs[1].message


def test_duplicate_and_skipped_steps(tmp_path):
    f = force_frame(samples=1, repeats=1)  # rows: 0.5 1 1.5 2 | 1.5 1 0.5
    g = f.copy()
    g.loc[2, "pressure_Pa"] = 1.0e5  # load 0.5 1 1 2: skips 1.5 (row 3 -> 2 then 2 after 1)
    probs = _problems(_csv(tmp_path, g))
    assert any(p.row == _row(3) and "step 3 after step 1" in p.message for p in probs)
    h = f.copy()
    h.loc[5, "pressure_Pa"] = 1.5e5  # unload 1.5 1.5 0.5: ok run, then a jump
    h.loc[4, "pressure_Pa"] = 1.0e5  # unload 1 1.5 0.5 -> 1.5 revisits? (unload: 1 then up)
    probs = _problems(_csv(tmp_path, h, name="h.csv"))
    assert all(p.file.endswith("h.csv") for p in probs) and probs


def test_duplicate_step_named(tmp_path):
    f = force_frame(samples=1, repeats=1)
    f = f.iloc[[0, 1, 2, 3, 4, 5, 6]].copy()
    f.loc[6, "direction"] = "load"  # a load sample at 0.5 bar after the load run went past it
    probs = _problems(_csv(tmp_path, f))
    assert any(
        p.row == _row(6) and f"duplicate step 0 (repeat 1, load): already measured at row {_row(0)}" in p.message
        for p in probs
    )


def test_missing_unknown_columns_and_units(tmp_path):
    f = with_units(force_frame(), {"pressure": "bar"}).rename(columns={"force_N": "force_lb", "repeat": "rep"})
    path = write_csv(tmp_path / "c.csv", f, META)
    probs = _problems(path)
    text = " | ".join(p.message for p in probs)
    assert "unknown force unit 'lb'" in text and "unknown column 'rep'" in text
    assert all(p.row == HEADER_LINES for p in probs[:2])  # the header row
    g = with_units(force_frame(), {}).drop(columns=["pressure_Pa"])
    probs = _problems(write_csv(tmp_path / "d.csv", g, META))
    assert any("missing column pressure_<unit>" in p.message for p in probs)


def test_metadata_problems(tmp_path):
    f = force_frame()
    f["material"] = "NR"
    probs = _problems(_csv(tmp_path, f, name="m.csv"))
    assert any("mismatched metadata: rows say material='NR', metadata says 'PDMS'" in p.message for p in probs)
    probs = _problems(_csv(tmp_path, force_frame(), {**META, "length": 170}, name="n.csv"))
    assert any("'length' needs a length unit suffix" in p.message for p in probs)


def test_all_problems_at_once(tmp_path):
    f = force_frame()
    f.loc[3, "pressure_Pa"] = 9e5
    f.loc[5, "force_N"] = 50.0
    f.loc[8, "direction"] = "sideways"
    probs = _problems(_csv(tmp_path, f, text={(1, "force_N"): "nan"}))
    assert [p.row for p in probs] == [_row(1), _row(3), _row(5), _row(8)]


def test_bad_file_via_cli_exits_2_naming_the_row_and_store_unchanged(tmp_path, capsys):
    db = tmp_path / "s.db"
    good = write_force(tmp_path / "good.csv", "csv")
    assert main(["bench", "ingest", str(good), "--db", str(db)]) == 0
    before = sqlite3.connect(db).execute("SELECT count(*) FROM points").fetchone()[0]
    f = force_frame()
    f.loc[4, "force_N"] = 11.0
    bad = _csv(tmp_path, f)
    capsys.readouterr()
    assert main(["bench", "ingest", str(bad), "--db", str(db)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len([ln for ln in err if ln.startswith("hea bench: error:")]) == 1
    assert f"bad.csv:{_row(4)}" in err[-1] and "over the load cell range" in err[-1]
    with Store(db) as st:
        assert len(st.points()) == before and len(st.tests()) == 1 and st.integrity() == "ok"


def test_unreachable_tip_names_the_row(tmp_path):
    from actuator_design.kinematics import tip_from_angle

    f = force_frame(samples=1, repeats=1).drop(columns=["force_N"])
    theta = np.linspace(0.2, 1.4, len(f))
    x, y = tip_from_angle(theta, 0.17)
    f["tip_x_m"], f["tip_y_m"] = x, y
    f.loc[2, "tip_x_m"] = 0.30  # farther than a 170 mm arc can reach
    probs = _problems(_csv(tmp_path, f))
    (p,) = probs
    assert p.row == _row(2) and "no constant-curvature arc of length 170 mm reaches it" in p.message
    f.loc[2, "tip_x_m"] = x[2]
    _, (t,) = load_file(_csv(tmp_path, f, name="ok.csv"))
    assert t.kind == "bending"
    np.testing.assert_allclose(t.points["angle_rad"], theta, rtol=1e-5)


def test_declared_pressure_range_and_bad_step_unit(tmp_path):
    f = force_frame()
    meta = {**META, "pressure_range": {"min": 0.4, "max": 1.8, "unit": "bar"}}
    probs = _problems(_csv(tmp_path, f, meta))
    # the 2 bar top step (2 samples x 2 repeats) lies above the declared 1.8 bar
    top = [p for p in probs if "outside the declared range [0.4, 1.8] bar" in p.message]
    assert len(top) == 4 and all(p.column == "pressure_bar" for p in top)
    probs = _problems(_csv(tmp_path, f, {**META, "steps": {**STEPS_BAR, "unit": "bars"}}, name="u.csv"))
    assert any("steps.unit='bars'" in p.message for p in probs)


def test_angle_column_in_degrees(tmp_path):
    f = force_frame(samples=1, repeats=1).drop(columns=["force_N"])
    f["angle_rad"] = np.linspace(0.1, 0.7, len(f))
    u = with_units(f, {"pressure": "bar", "angle": "deg"})
    assert "angle_deg" in u.columns
    _, (t,) = load_file(write_csv(tmp_path / "a.csv", u, META, float_format="%.9g"))
    assert t.kind == "bending"
    np.testing.assert_allclose(t.points["angle_rad"], f["angle_rad"], rtol=1e-8)


def _bad_files():
    """(name, builder(tmp_path) -> path, row that must be named (0-based data row or 'header'), text)."""

    def edit(**cells):
        def build(tmp_path):
            f = force_frame()
            text = {}
            for key, v in cells.items():
                i, col = key.split("__")
                if isinstance(v, str):
                    text[(int(i[1:]), col)] = v
                else:
                    f.loc[int(i[1:]), col] = v
            return _csv(tmp_path, f, text=text or None)

        return build

    def unknown_column(tmp_path):
        u = with_units(force_frame(), {"pressure": "bar"}).rename(columns={"repeat": "rpt"})
        return write_csv(tmp_path / "bad.csv", u, META)

    def unknown_unit(tmp_path):
        u = with_units(force_frame(), {"pressure": "bar"}).rename(columns={"force_N": "force_kp"})
        return write_csv(tmp_path / "bad.csv", u, META)

    def mismatched(tmp_path):
        f = force_frame()
        f["fiber_turns"] = 120
        return _csv(tmp_path, f)

    return [
        ("nan", edit(r3__force_N="nan"), 3, "NaN/inf"),
        ("inf", edit(r3__pressure_bar="inf"), 3, "NaN/inf"),
        ("range", edit(r5__pressure_Pa=4e5), 5, "outside the declared range"),
        ("pattern", edit(r5__pressure_Pa=1.25e5), 5, "does not follow the declared steps"),
        ("negative", edit(r2__force_N=-1.0), 2, "negative force"),
        ("over-range", edit(r2__force_N=12.0), 2, "over the load cell range"),
        ("duplicate", edit(r6__pressure_Pa=0.5e5), 6, "duplicate step"),
        ("unknown column", unknown_column, "header", "unknown column 'rpt'"),
        ("unknown unit", unknown_unit, "header", "unknown force unit 'kp'"),
        ("mismatched metadata", mismatched, 0, "mismatched metadata: rows say fiber_turns=120"),
    ]


@pytest.mark.parametrize("name,build,row,text", _bad_files(), ids=[b[0] for b in _bad_files()])
def test_every_kind_of_bad_file_exits_2_naming_the_row(tmp_path, capsys, name, build, row, text):
    db = tmp_path / "s.db"
    assert main(["bench", "ingest", str(write_force(tmp_path / "good.csv", "csv")), "--db", str(db)]) == 0
    path = build(tmp_path)
    capsys.readouterr()
    assert main(["bench", "ingest", str(path), "--db", str(db), "--json"]) == 2
    cap = capsys.readouterr()
    err = [ln for ln in cap.err.splitlines() if ln.startswith("hea bench: error:")]
    assert len(err) == 1
    line = HEADER_LINES if row == "header" else _row(row)
    assert f"bad.csv:{line}" in err[0] and text in err[0]
    doc = __import__("json").loads(cap.out)
    assert doc["rejected"] == 1 and doc["files"][0]["status"] == "rejected"
    with Store(db) as st:
        assert list(st.tests()["test_id"]) == ["good"] and len(st.points()) == 28 and st.integrity() == "ok"


@pytest.mark.parametrize(
    "extra,what",
    [
        ({"length_mm": -170}, "length_m=-0.17 out of range"),
        ({"r_in_mm": 9}, "r_in_m=0.009 must be below r_out_m=0.008"),
        ({"fiber_turns": -5}, "fiber_turns=-5 out of range"),
        ({"load_cell_noise_N": -0.01}, "load_cell_noise_N=-0.01 out of range"),
        ({"load_cell_capacity_N": 0}, "load_cell_capacity_N=0.0 out of range"),
        ({"contact_angle_deg": 400}, "contact_angle_rad"),
    ],
)
def test_metadata_outside_the_physical_domain_is_refused_at_ingest(tmp_path, extra, what):
    # before, these were stored and only failed later (a Design error in bench fit) or gave nonsense checks
    probs = _problems(_csv(tmp_path, force_frame(), {**META, **extra}))
    assert any(what in p.message for p in probs), [p.message for p in probs]
    assert all(p.file is not None for p in probs)
