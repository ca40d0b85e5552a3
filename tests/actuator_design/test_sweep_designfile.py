"""Sweeps (executors agree, Pareto front, rules), design.json round trip and validation, the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from actuator_design import sweep
from actuator_design.bending import bending_angle
from actuator_design.designfile import load_design, write_design
from actuator_design.geometry import Design
from hea.cli import main
from hea_core.errors import InputError, ValidationError

P = np.linspace(0, 6e5, 13)


@pytest.fixture(scope="module")
def small_tasks():
    return sweep.make_tasks(["PDMS", "TPE"], [0, 20, 40, 240], P, r_in_m=(0.005, 0.0045))


@pytest.fixture(scope="module")
def serial_df(small_tasks):
    return sweep.run(small_tasks, "serial")


def test_sweep_rows_match_single_design_model(serial_df):
    row = serial_df[(serial_df.material == "PDMS") & (serial_df.fiber_turns == 240) & (serial_df.r_in_m == 0.005)]
    d = Design(material="PDMS", fiber_turns=240)
    assert np.allclose(row["angle_rad"], bending_angle(d, row["pressure_Pa"].to_numpy()), rtol=1e-12)
    assert len(serial_df) == 2 * 4 * 2 * P.size


def test_process_and_dask_executors_give_identical_sweeps(small_tasks, serial_df):
    distributed = pytest.importorskip("distributed")
    procs = sweep.run(small_tasks, "processes", workers=2)
    pd.testing.assert_frame_equal(procs, serial_df)
    with (
        distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        dask_df = sweep.run(small_tasks, client)
    pd.testing.assert_frame_equal(dask_df, serial_df)


def test_bad_scheduler_and_pressure_are_input_errors(small_tasks):
    with pytest.raises(InputError, match="executor"):
        sweep.run(small_tasks[:2], "ftp://nowhere")
    with pytest.raises(InputError, match="supply"):
        sweep.make_tasks(["PDMS"], [240], [7e5])


def test_summary_constraints_and_rules(serial_df):
    s = sweep.summarise(serial_df)
    assert len(s) == 16
    # zero turns balloons beyond the shell model before 600 kPa: infeasible
    assert not s[s.fiber_turns == 0]["feasible"].any()
    best = sweep.choose(s, "max-angle")
    feas = s[s.feasible]
    assert best["angle_op_rad"] == pytest.approx(feas["angle_op_rad"].max())
    assert best["pareto"]
    paper = sweep.choose(s, "paper")
    assert paper["material"] == "PDMS" and paper["fiber_turns"] == 240
    with pytest.raises(InputError):
        sweep.choose(s, "prettiest")


def test_chosen_row_keeps_every_swept_geometry_field():
    # a sweep off the paper's geometry (r_i 4.5 mm, wall 2.5 mm, L 120 mm, winding stiffening on): the
    # design of the chosen row is the one asked for, not the paper's defaults
    tasks = sweep.make_tasks(["NR"], [100, 200], P, r_in_m=(0.0045,), wall_thickness_m=(0.0025,), length_m=(0.12,),
                             winding_stiffening=True)  # fmt: skip
    summary, choice = sweep.chosen(sweep.run(tasks, "serial"), 2e5, 0.0, "max-force", sweep_name="t.parquet")
    assert len(summary) == 2
    assert choice["sweep"] == "t.parquet" and choice["operating_pressure_Pa"] == 2e5
    assert choice["required_payload_kg"] == 0.0
    d = sweep.design_of(choice)
    assert (d.length_m, d.r_out_m, d.r_in_m) == pytest.approx((0.12, 0.007, 0.0045), rel=1e-12)
    assert (d.material, d.winding_stiffening, d.fiber_turns in (100, 200)) == ("NR", True, True)
    # the same design is what the sweep evaluated: its angle at 200 kPa is the chosen row's
    assert bending_angle(d, 2e5) == pytest.approx(choice["angle_op_rad"], rel=1e-9)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10)), min_size=1, max_size=30))
def test_pareto_front_properties(points):
    obj = np.array(points)
    keep = sweep.pareto_mask(obj)
    assert keep.any()
    for i in range(len(obj)):
        dominated = np.any(np.all(obj <= obj[i], axis=1) & np.any(obj < obj[i], axis=1))
        assert keep[i] == (not dominated)


def test_parse_range():
    assert sweep.parse_range("0:400:100", "turns") == [0, 100, 200, 300, 400]
    assert sweep.parse_range("5,7.5", "x") == [5.0, 7.5]
    with pytest.raises(InputError):
        sweep.parse_range("0:1:0", "turns")


@pytest.fixture(scope="module")
def design_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("d") / "design.json"
    write_design(path, Design(material="PDMS", fiber_turns=240), n_pressures=7)
    return path


def test_design_json_round_trip(design_json):
    df = load_design(design_json)
    raw = json.loads(design_json.read_text())
    assert raw["schema"] == "hea-design/2" and raw["design"]["segments"] == [
        {"length_m": 0.17, "fiber_turns": 240, "kind": "bending"}
    ]
    for k in (
        "material",
        "length_m",
        "r_out_m",
        "r_in_m",
        "fiber_turns",
        "fiber_diameter_m",
        "winding_angle_deg",
        "cap",
    ):
        assert k in raw["design"]
    assert df.design == Design(material="PDMS", fiber_turns=240)
    t = df.tables
    assert t["pressure_Pa"][0] == 0 and np.all(np.diff(t["volume_m3"]) > 0)
    # p(V) inverts volume(p)
    assert df.pressure_from_volume(df.volume_from_pressure(1.5e5)) == pytest.approx(1.5e5, rel=1e-9)
    assert df.compliance_Pa_per_m3 == pytest.approx(2e5 / df.volume_from_pressure(2e5), rel=0.02)
    # the angle table is the model's bending angle, read back by pressure (the drive's interface)
    k = len(t["pressure_Pa"]) // 3
    pk = float(t["pressure_Pa"][k])
    assert df.angle_from_pressure(pk) == pytest.approx(bending_angle(df.design, pk), rel=1e-9)
    with pytest.raises(InputError, match="pressure outside the table"):
        df.angle_from_pressure(-1.0)
    pl = df.payload_tables["0.01"]
    assert np.array_equal(pl["pressure_Pa"], t["pressure_Pa"])  # aligned, as control requires
    assert np.all(pl["tip_y_m"] < t["tip_y_m"])  # the payload and self-weight lower the tip
    assert np.all(pl["tip_y_m"] < df.payload_tables["0"]["tip_y_m"])
    assert raw["material_model"]["model"] == "neo-hookean" and "Shore A 37" in raw["material_model"]["source"]


def test_design_json_validation_reports_all_problems(design_json, tmp_path):
    raw = json.loads(design_json.read_text())
    raw["schema"] = "hea-design/0"
    raw["tables"]["volume_m3"] = raw["tables"]["volume_m3"][::-1]
    del raw["design"]["cap"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(raw))
    with pytest.raises(ValidationError) as ei:
        load_design(bad)
    cols = {p.column for p in ei.value.problems}
    assert {"schema", "tables.volume_m3", "design.cap"} <= cols


def test_cli_evaluate_json(capsys):
    assert (
        main(["design", "evaluate", "--material", "PDMS", "--turns", "240", "--pressure-kPa", "50,100,200", "--json"])
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert [p["pressure_kPa"] for p in doc["points"]] == [50, 100, 200]
    pt = doc["points"][2]
    for k in ("pressure_kPa", "angle_deg", "curvature_1_per_m", "tip_x_mm", "tip_y_mm", "blocked_force_N", "volume_m3"):
        assert pt[k] is not None
    # held straight: (p pi r_o^3 - M_w(0)) / L, with the 240 turns nearly p pi r_o^3 / L
    assert pt["blocked_force_N"] == pytest.approx(2e5 * 3.14159265 * 0.008**3 / 0.17, rel=1e-3)
    assert doc["compliance_Pa_per_m3"] > 1e10


def test_cli_bad_input_exit_2():
    r = subprocess.run(
        [sys.executable, "-m", "hea", "design", "evaluate", "--r-in-mm", "9"], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "--r-in-mm 9" in r.stderr  # the flag, not the SI field r_in_m


def test_cli_sweep_choose_mesh(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert (
        main(
            [
                "design",
                "sweep",
                "--turns",
                "200:240:40",
                "--materials",
                "PDMS",
                "--pressure-kPa",
                "0:600:100",
                "--executor",
                "serial",
                "--out",
                str(out),
                "--json",
            ]
        )
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["n_points"] == 2 * 7
    dj = tmp_path / "design.json"
    assert (
        main(["design", "choose", str(out), "--rule", "paper", "--out", str(dj), "--n-pressures", "7", "--json"]) == 0
    )
    ch = json.loads(capsys.readouterr().out)["choice"]
    assert ch["fiber_turns"] == 240 and ch["rule"] == "paper"
    assert load_design(dj).design.fiber_turns == 240
    stl = tmp_path / "a.stl"
    assert main(["design", "mesh", "--turns", "20", "--pressure-kPa", "100", "--out", str(stl), "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["checks"]["ok"] and stl.stat().st_size > 0


def test_cli_sweep_through_scheduler_address(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    out_d, out_s = tmp_path / "dask.csv", tmp_path / "serial.csv"
    args = ["design", "sweep", "--turns", "20:60:20", "--materials", "NR", "--pressure-kPa", "0:600:150", "--json"]
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        assert main(args + ["--scheduler", cluster.scheduler_address, "--out", str(out_d)]) == 0
    assert json.loads(capsys.readouterr().out)["executor"] == "dask"
    assert main(args + ["--executor", "serial", "--out", str(out_s)]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(out_d), pd.read_csv(out_s))


@settings(max_examples=60, deadline=None)
@given(
    key=st.sampled_from(["pressure_Pa", "volume_m3", "angle_rad", "tip_x_m", "tip_y_m"]),
    values=st.one_of(
        st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=9),
        st.just("text"),
        st.just(None),
        st.lists(st.text(max_size=3), max_size=3),
    ),
)
def test_design_json_loader_rejects_bad_tables_with_project_errors(design_json, tmp_path_factory, key, values):
    raw = json.loads(design_json.read_text())
    raw["tables"][key] = values
    path = tmp_path_factory.mktemp("h") / "d.json"
    path.write_text(json.dumps(raw))
    try:
        df = load_design(path)
    except InputError as exc:
        assert "tables" in str(exc)
    else:  # accepted: then it really is a valid table
        a = df.tables[key]
        assert a.size == df.tables["pressure_Pa"].size and np.all(np.isfinite(a))


def test_load_design_missing_or_non_object_file_is_input_error(tmp_path):
    from actuator_design.designfile import load_design
    from hea_core.errors import InputError

    with pytest.raises(InputError, match="cannot read the design file") as ei:
        load_design(tmp_path / "nope.json")
    assert ei.value.file.endswith("nope.json")
    p = tmp_path / "list.json"
    p.write_text("[1, 2]")
    with pytest.raises(InputError, match="expected a JSON object"):
        load_design(p)


def test_cli_model_json_missing_or_not_an_object_exit_2(tmp_path, capsys):
    missing = tmp_path / "nope.json"
    assert main(["design", "evaluate", "--model-json", str(missing), "--json"]) == 2
    assert "nope.json" in capsys.readouterr().err
    lst = tmp_path / "list.json"
    lst.write_text("[1]")
    assert main(["design", "evaluate", "--model-json", str(lst), "--json"]) == 2
    assert "JSON object" in capsys.readouterr().err


def test_design_report_leaves_nothing_half_written(tmp_path, monkeypatch):
    # a write that dies midway must not leave a truncated table under its final name
    import pandas as pd

    from actuator_design import report

    def dying_to_csv(self, path, *a, **kw):
        with open(path, "w") as f:
            f.write("material,pressure_kPa\nPUR,")
        raise OSError("disk full")

    monkeypatch.setattr(pd.DataFrame, "to_csv", dying_to_csv)
    from hea_core.errors import OutputError

    with pytest.raises(OutputError, match="units_question.csv: cannot write: disk full"):  # the user's path
        report.write_report(tmp_path)
    assert not (tmp_path / "units_question.csv").exists()
    assert list(tmp_path.iterdir()) == []


def test_load_design_sections_that_are_not_objects_are_named(tmp_path):
    from actuator_design.designfile import load_design
    from hea_core.paths import data_path

    doc = json.loads(data_path("design", "design.json").read_text())
    doc["design"], doc["material_model"] = [1], "neo-hookean"
    p = tmp_path / "d.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(ValidationError) as ei:
        load_design(p)
    cols = {q.column for q in ei.value.problems}
    assert {"design", "material_model"} <= cols
