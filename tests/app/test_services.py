"""The app's numbers are the CLI's: each page action of hea.app.services against ``hea ... --json``.

Each test runs the CLI in this process (``hea.cli.main``) and the service on the same inputs and compares
the documents; timings (``sim_wall_s``, ``realtime_factor``, ``elapsed_s``) are the only fields left out.
"""

from __future__ import annotations

import json
import shutil
import zipfile
from io import BytesIO
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest

from bench.store import Store
from hea.app.messages import error_line
from hea.app.services import bench as bench_services
from hea.app.services import common as common_services
from hea.app.services import design as design_services
from hea.app.services import drive as drive_services
from hea.app.services import inverse as inverse_services
from hea.app.services import materials as materials_services
from hea.app.services import store as store_services
from hea.app.services import vision as vision_services
from hea.cli import main
from hea_core.errors import InputError
from hea_core.output import to_jsonable
from hea_core.paths import data_path
from tests.app.helpers import write_bad, write_good

TIMINGS = {"sim_wall_s", "realtime_factor", "elapsed_s"}


def cli_json(capsys, *argv):
    capsys.readouterr()
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, (json.loads(out) if out.strip() else None), err


def plain(obj):
    """What the CLI's JSON would hold for ``obj`` (tuples -> lists, numpy -> Python)."""
    return json.loads(json.dumps(to_jsonable(obj)))


def drop(d, keys=TIMINGS):
    return {k: v for k, v in d.items() if k not in keys}


# ------------------------------------------------------------------------------------------------- store
def test_create_store_fills_it_and_leaves_no_temporary_file(tmp_path, srmd_dir):
    db = tmp_path / "hea.db"
    rep = store_services.create_store(db)
    assert rep["rejected"] == 0 and rep["ingested"] >= 10
    c = store_services.store_counts(db)
    assert c["force"] == 9 and c["bending"] == 9 and c["tensile"] == len(list(srmd_dir.glob("*.csv")))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hea.db"]
    with pytest.raises(InputError, match="exists"):
        store_services.create_store(db)


def test_ingest_matches_cli_and_a_bad_file_changes_nothing(tmp_path, capsys):
    up = tmp_path / "upload"
    up.mkdir()
    write_good(up / "good_app.csv")
    bad, line = write_bad(up / "bad_app.csv")
    db_cli, db_app = tmp_path / "cli.db", tmp_path / "app.db"
    for db in (db_cli, db_app):
        Store(db).close()
    with Store(db_app) as st:
        before = (st.tests().to_json(), st.sources().to_json())
    res = bench_services.ingest(db_app, [bad], display_root=up)
    with Store(db_app) as st:
        assert (st.tests().to_json(), st.sources().to_json()) == before
        assert st.integrity() == "ok"
    # the CLI run beside the files names them as the app shows them
    import os

    cwd = os.getcwd()
    os.chdir(up)
    try:
        rc, doc, err = cli_json(capsys, "bench", "ingest", "bad_app.csv", "--db", str(db_cli), "--json")
    finally:
        os.chdir(cwd)
    assert rc == 2
    assert res["report"] == doc
    assert f"bad_app.csv:{line}" in res["message"]
    assert err.strip().splitlines()[-1] == "hea bench: " + res["message"]
    ok = bench_services.ingest(db_app, [up / "good_app.csv"], display_root=up)
    assert ok["message"] is None and ok["report"]["ingested"] == 1
    assert ok["report"]["files"][0]["path"] == "good_app.csv"


def test_an_upload_is_stored_under_the_users_file_name_with_its_content_hash(tmp_path, capsys):
    import base64

    from hea.app.uploads import Uploads
    from hea_core.paths import data_path

    src = tmp_path / "lab"
    src.mkdir()
    good = write_good(src / "run 3 (PDMS).csv")
    for name in ("bending_NR.lvm", "bending_NR.yaml"):
        shutil.copy(data_path("bench", name), src / name)
    files = [good, src / "bending_NR.lvm", src / "bending_NR.yaml"]
    up = Uploads(limit_mb=5, root=tmp_path)
    urls = ["data:;base64," + base64.b64encode(p.read_bytes()).decode() for p in files]
    # as a browser sends them: names only, one of them as a Windows browser might give it
    batch = up.save(urls, ["C:\\Users\\lab\\run 3 (PDMS).csv", "bending_NR.lvm", "bending_NR.yaml"])
    db_app, db_cli = tmp_path / "app.db", tmp_path / "cli.db"
    res = bench_services.ingest(db_app, batch.files, display_root=batch.folder, source_names=batch.source_names)
    assert res["message"] is None and res["report"]["ingested"] == 2
    rc, _, _ = cli_json(capsys, "bench", "ingest", *map(str, files), "--db", str(db_cli), "--json")
    assert rc == 0
    with Store(db_app, create=False) as st:
        app_src = st.sources().sort_values("sha256").reset_index(drop=True)
        listed = st.tests()["source"].tolist()
    with Store(db_cli, create=False) as st:
        cli_src = st.sources().sort_values("sha256").reset_index(drop=True)
    # the user's file names, never the upload's temporary folder
    assert sorted(app_src["path"]) == ["bending_NR.lvm", "run 3 (PDMS).csv"]
    assert not any(str(batch.folder) in s or str(up.root) in s for s in listed)
    # the content hash is the one the CLI stores for the same files (data file and sidecar together)
    assert app_src["sha256"].tolist() == cli_src["sha256"].tolist()
    assert [Path(p).name for p in cli_src["path"]] == app_src["path"].tolist()
    # uploading it again is a duplicate named by the user's file name
    again = up.save(urls[:1], ["run 3 (PDMS).csv"])
    dup = bench_services.ingest(db_app, again.files, display_root=again.folder, source_names=again.source_names)
    assert dup["report"]["duplicates"] == 1
    assert "as run 3 (PDMS).csv, already in the store" in dup["report"]["files"][0]["problems"][0]
    up.close()


def test_ingest_of_a_data_file_with_its_sidecar_matches_cli(tmp_path, capsys):
    import os

    from hea_core.paths import data_path

    up = tmp_path / "upload"
    up.mkdir()
    for name in ("bending_NR.lvm", "bending_NR.yaml"):
        shutil.copy(data_path("bench", name), up / name)
    res = bench_services.ingest(tmp_path / "app.db", sorted(up.iterdir()), display_root=up)
    cwd = os.getcwd()
    os.chdir(up)
    try:
        rc, doc, _ = cli_json(
            capsys, "bench", "ingest", "bending_NR.lvm", "bending_NR.yaml", "--db", str(tmp_path / "c.db"), "--json"
        )
    finally:
        os.chdir(cwd)
    assert rc == 0 and res["message"] is None
    assert res["report"] == doc
    assert [f["status"] for f in doc["files"]] == ["ingested", "skipped"]


@pytest.mark.usefixtures("shared_data")  # the store's tensile tests come from ../shared
def test_list_show_and_fit_match_cli(app_store, capsys):
    rc, doc, _ = cli_json(capsys, "bench", "list", "--db", str(app_store), "--json")
    assert rc == 0 and bench_services.list_tests(app_store) == doc
    for tid in ("NR-240-force", "SRMD:Dragon Skin 30"):
        rc, doc, _ = cli_json(capsys, "bench", "show", tid, "--db", str(app_store), "--json")
        mine, pts = bench_services.show_test(app_store, tid)
        assert plain(mine) == doc and len(pts) == doc["summary"]["n_points"]
    rc, doc, _ = cli_json(capsys, "bench", "fit", "--db", str(app_store), "--material", "NR", "--json")
    assert plain(bench_services.bench_fits(app_store, "NR")) == doc


def test_comparison_is_the_reports(small_store, tmp_path, capsys):
    rc, doc, _ = cli_json(
        capsys, "report", "materials", "--db", str(small_store), "--out", str(tmp_path / "r"), "--json"
    )
    assert rc == 0
    c = materials_services.material_comparison(small_store)
    conc = json.loads((tmp_path / "r" / "conclusions.json").read_text())["conclusions"]
    assert c.conclusions == conc and len(conc) >= 3
    fits = pd.read_csv(tmp_path / "r" / "fits.csv")
    np.testing.assert_allclose(c.fit_table["mu_Pa"].astype(float), fits["mu_Pa"], rtol=1e-12)
    assert materials_services.material_comparison(small_store) is c  # kept per store content


@pytest.mark.parametrize("model,terms", [("yeoh", 3), ("mooney-rivlin", 2)])
def test_tensile_fit_matches_cli_on_the_file(app_store, srmd_dir, capsys, tmp_path, model, terms):
    f = srmd_dir / "Dragon Skin 30.csv"
    save = tmp_path / "m.json"
    rc, doc, _ = cli_json(
        capsys, "materials", "fit", str(f), "--model", model, "--terms", str(terms), "--json", "--save", str(save)
    )
    res = materials_services.fit_tensile(app_store, "SRMD:Dragon Skin 30", model, terms)
    assert plain(res["fit"]) == doc
    assert plain(res["model_json"]) == json.loads(save.read_text())
    assert len(res["curve"]) == 300 and res["stability"]["stable"] == doc["stable"]


def test_tensile_fit_refuses_an_actuator_test(app_store):
    with pytest.raises(InputError, match="not a tensile test"):
        materials_services.fit_tensile(app_store, "NR-240-force", "yeoh", 3)


def test_inverse_panel_matches_cli_on_a_small_problem(tmp_path, capsys):
    """The Inverse panel's service and ``hea design inverse --json`` on one small problem (NR, one angle, one
    section, a short search, no FEM check): the same document (chosen design, target errors, probabilities,
    candidates) and the same design.json tables; the search's timings and the output path are left out."""
    form = {
        "target_angle_deg": "30",
        "at_kPa": "100",
        "min_force_N": "0.05",
        "force_angle_deg": "10",
        "payload_g": "2",
        "payload_height_mm": "0",
        "payload_at_kPa": "100",
        "materials": ["NR"],
        "fem_check": 0,
        "length_mm": "80:120",
        "wall_mm": "3:3",
        "r_in_mm": "4.5:4.5",
        "pop_size": 8,
        "generations": 4,
        "samples": 8,
    }
    argv = ["design", "inverse", "--target-angle-deg", "30", "--at-kPa", "100", "--materials", "NR"]
    argv += ["--min-force-N", "0.05", "--force-angle-deg", "10"]
    argv += ["--payload-g", "2", "--payload-height-mm", "0", "--payload-at-kPa", "100"]
    argv += ["--fem-check", "0", "--length-mm", "80:120", "--wall-mm", "3:3", "--r-in-mm", "4.5:4.5"]
    argv += ["--pop-size", "8", "--generations", "4", "--samples", "8"]
    rc, cli, _ = cli_json(capsys, *argv, "--out", str(tmp_path / "cli.json"), "--json")
    assert rc == 0
    app = plain(inverse_services.inverse(form, tmp_path / "app.json", executor="serial"))
    for doc in (cli, app):
        assert doc.pop("out").endswith(".json")
        doc["search"] = drop(doc["search"], {"search_s", "robustness_s", "total_s"})
    assert app == cli
    assert cli["chosen"]["model"]["met"] and cli["chosen"]["fem"] is None
    # the load cell's angle and the payload reached the targets, from the form as from the flags
    assert cli["targets"]["min_force"]["angle_deg"] == pytest.approx(10.0) and cli["targets"]["payload"]["mass_g"] == 2
    mine, theirs = (json.loads((tmp_path / f).read_text()) for f in ("app.json", "cli.json"))
    assert mine["design"] == theirs["design"] and mine["tables"] == theirs["tables"]


def test_sweep_choice_design_and_meshes_match_cli(tmp_path, capsys):
    args = dict(materials="NR,PDMS", turns="0:400:100", pressure_kPa="0:600:50")
    df = design_services.run_sweep(args["materials"], args["turns"], args["pressure_kPa"])
    out = tmp_path / "s.parquet"
    rc, doc, _ = cli_json(
        capsys, "design", "sweep", "--materials", args["materials"], "--turns", args["turns"],
        "--pressure-kPa", args["pressure_kPa"], "--out", str(out), "--json",
    )  # fmt: skip
    cli = pd.read_parquet(out)
    pd.testing.assert_frame_equal(df, cli, check_dtype=False)
    summary, choice = design_services.choose(df, 200.0, 30.0, "max-angle")
    dj = tmp_path / "design.json"
    rc, doc, _ = cli_json(capsys, "design", "choose", str(out), "--out", str(dj), "--n-pressures", "7", "--json")
    assert rc == 0
    # both choose through actuator_design.sweep.chosen; checked here against the rule applied by hand: the
    # feasible design of the largest angle at 200 kPa, and the sweep's geometry (r_i 5 mm, wall 3 mm, 170 mm)
    feas = summary[summary["feasible"]]
    best = feas.loc[feas["angle_op_rad"].idxmax()]
    for c in (choice, doc["choice"]):
        assert (c["material"], c["fiber_turns"]) == (best["material"], best["fiber_turns"])
        assert (c["r_in_m"], c["r_out_m"], c["length_m"]) == pytest.approx((0.005, 0.008, 0.17))
        assert c["operating_pressure_Pa"] == 2e5 and c["required_payload_kg"] == pytest.approx(0.03)
    assert choice["sweep"] == "hea app" and doc["choice"]["sweep"] == str(out)
    mine = design_services.design_json(choice, n_pressures=7)
    theirs = json.loads(dj.read_text())
    assert drop(plain(mine), {"choice"}) == drop(theirs, {"choice"})
    d = design_services.chosen_design(choice)
    stl = tmp_path / "actuator.stl"
    rc, doc, _ = cli_json(
        capsys, "design", "mesh", "--design", str(dj), "--pressure-kPa", "200", "--mould", "--out", str(stl), "--json"
    )
    name, data = design_services.mesh_file(d, "stl", 200e3)
    assert name == "actuator_stl_mm.zip"  # STL in millimetres, as slicers read it
    parts = [Path(w).name for w in doc["written"] if "mould" not in w and "core" not in w]
    with zipfile.ZipFile(BytesIO(data)) as z:
        assert sorted(z.namelist()) == sorted(parts)
        for n in z.namelist():
            assert z.read(n) == (tmp_path / n).read_bytes()
    name, data = design_services.mesh_file(d, "glb", 200e3)
    assert name == "actuator.glb" and data[:4] == b"glTF"
    name, data = design_services.mesh_file(d, "stl", mould=True)
    with zipfile.ZipFile(BytesIO(data)) as z:
        for part in ("mould_top", "mould_bottom", "core"):
            assert z.read(f"actuator_{part}.stl") == (tmp_path / f"actuator_{part}.stl").read_bytes()
    # the Drive page runs a scenario on this design.json as `hea control simulate --design` does
    rc, sim, _ = cli_json(
        capsys, "control", "simulate", "--scenario", "chirp", "--design", str(dj), "--duration-s", "1", "--json"
    )
    assert drop(plain(drive_services.simulate("chirp", dj, 1.0)[0])) == drop(sim)
    assert "design" in sim["actuator"] or "design.json" in sim["actuator"] or sim["actuator"] != ""
    curves = design_services.design_curves(df, choice)
    assert len(curves) == 13 and curves["pressure_Pa"].is_monotonic_increasing
    view = design_services.mesh_view(d, 200e3)
    assert view["angle_rad"] == pytest.approx(doc["angle_rad"], rel=1e-12)


def test_sweep_bad_range_is_a_named_input_error():
    with pytest.raises(InputError, match="turns"):
        design_services.run_sweep("PDMS", "0:400:-1")
    with pytest.raises(InputError, match="supply"):
        design_services.run_sweep("PDMS", "0:400:100", "0:700:100")


@pytest.mark.parametrize("name", ["chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion"])
def test_scenarios_match_cli(name, capsys):
    rc, doc, _ = cli_json(capsys, "control", "simulate", "--scenario", name, "--duration-s", "1.5", "--json")
    mine, res = drive_services.simulate(name, None, 1.5)
    assert drop(plain(mine)) == drop(doc)
    assert len(res.log) > 0


def test_scenario_options_are_parsed_and_checked():
    # the page's default position request is the library's statistics (50 runs), other defaults left out
    assert drive_services.scenario_options("position", {}) == {"repeats": 50}
    got = drive_services.scenario_options("position", {"threshold_mm": "0.8", "duty": 0.2, "repeats": ""})
    assert got == {"threshold_mm": 0.8}
    assert drive_services.scenario_options(
        "position", {"schedule": "spread", "noise_mm": " 0.2 ", "fps": "60", "latency_ms": "20", "repeats": "7"}
    ) == {"schedule": "spread", "noise_mm": 0.2, "fps": 60.0, "latency_ms": 20.0, "repeats": 7}
    with pytest.raises(InputError, match="threshold_mm"):
        drive_services.scenario_options("position", {"threshold_mm": "abc"})
    with pytest.raises(InputError, match="scenario"):
        drive_services.scenario_options("nope", {})


def test_drive_offers_the_control_librarys_knobs_not_the_old_period():
    keys = [o.key for o in drive_services.SCENARIO_OPTIONS["position"]]
    assert "pwm_period_s" not in keys
    for k in ("schedule", "duty", "noise_mm", "fps", "latency_ms", "repeats", "seed", "threshold_mm"):
        assert k in keys, k
    sched = next(o for o in drive_services.SCENARIO_OPTIONS["position"] if o.key == "schedule")
    assert sched.choices == ("block", "spread", "pwm")
    # every option of the page is a keyword the library takes (its units in the name)
    import inspect

    from control.scenarios.registry import scenario_module

    for name, opts in drive_services.SCENARIO_OPTIONS.items():
        params = set(inspect.signature(scenario_module(name).run).parameters) | (
            set(inspect.signature(scenario_module("position").run).parameters) if name == "loaded" else set()
        )
        for o in opts:
            assert o.key in params, (name, o.key)
            if o.unit in ("mm", "ms", "kPa", "s", "kg"):
                assert o.key.endswith("_" + o.unit), (name, o.key)


@pytest.mark.parametrize(
    "values, message",
    [
        ({"repeats": "abc"}, "parameter repeats='abc': expected an integer 1..1000 (or blank"),
        ({"repeats": "0"}, "parameter repeats='0': expected an integer 1..1000"),
        ({"repeats": "2.5"}, "parameter repeats='2.5': expected an integer 1..1000"),
        ({"repeats": "1001"}, "parameter repeats='1001': expected an integer 1..1000"),
        ({"noise_mm": "-0.1"}, "parameter noise_mm='-0.1': expected a number 0..10 mm"),
        ({"fps": "0"}, "parameter fps='0': expected a number > 0 and <= 1000 frames/s"),
        ({"latency_ms": ""}, "parameter latency_ms='': expected a number 0..1000 ms"),
        ({"schedule": "sine"}, "parameter schedule='sine': expected one of block, spread, pwm"),
        # refused by the library's own checks, named by the page's field and unit
        ({"schedule": "pwm", "pwm_period_ms": "30"}, "parameter pwm_period_ms=30.0: expected a divisor of the 0.1 s"),
        ({"schedule": "spread", "duty": "0.01"}, "parameter duty=0.01: expected >= 0.05 (one 5 ms pulse)"),
    ],
)
def test_drive_bad_options_get_a_message_naming_the_field(values, message):
    with pytest.raises(InputError) as exc:
        drive_services.scenario_options("position", values)
    assert error_line(exc.value).startswith("error: " + message)


def test_drive_repeats_are_bounded_in_simulated_time():
    assert drive_services.scenario_options("position", {"repeats": "1000"}, 8) == {"repeats": 1000}
    with pytest.raises(InputError, match=r"repeats x simulated time per run <= 8000 s .*1000 x 10 s = 10000 s"):
        drive_services.scenario_options("position", {"repeats": "1000"}, "10")


def test_drive_statistics_match_cli_and_state_the_noise_model(capsys):
    from hea.app.pages.drive import statistics_rows

    argv = ["--scenario", "position", "--repeats", "12", "--noise-mm", "0.2", "--schedule", "spread", "--json"]
    rc, cli, _ = cli_json(capsys, "control", "simulate", *argv)
    opts = drive_services.scenario_options("position", {"repeats": "12", "noise_mm": "0.2", "schedule": "spread"})
    doc, res = drive_services.simulate("position", None, None, opts)
    assert rc == 0 and drop(plain(doc)) == drop(cli)
    runs = res.tables["runs"]
    assert len(runs) == 12 and "runs" not in doc
    assert doc["final_error_mm_p50"] == pytest.approx(float(np.median(runs["final_error_mm"])), rel=1e-12)
    assert doc["final_error_mm_p95"] == pytest.approx(float(np.percentile(runs["final_error_mm"], 95)), rel=1e-12)
    assert doc["settled_fraction"] == pytest.approx(float(runs["settled"].mean()), rel=1e-12)
    assert "Gaussian noise of 0.2 mm RMS" in doc["noise_model"] and "30 frames/s" in doc["noise_model"]
    shown = statistics_rows(doc).set_index("quantity")["simulation"]
    assert shown["final position error, median (mm)"] == doc["final_error_mm_p50"]
    assert shown["final position error, 95th percentile (mm)"] == doc["final_error_mm_p95"]
    assert shown["settled fraction (no valve switch in the last 0.5 s)"] == doc["settled_fraction"]


def test_drive_chirp_controller_options_match_the_cli_flags(capsys):
    # the page's three chirp fields have CLI flags: the same numbers either way
    argv = ["--scenario", "chirp", "--duration-s", "2", "--tol-kPa", "20", "--ideal-valves", "--json"]
    rc, cli, _ = cli_json(capsys, "control", "simulate", *argv)
    opts = drive_services.scenario_options("chirp", {"tol_kPa": "20", "ideal_valves": True}, duration_s=2.0)
    doc, _ = drive_services.simulate("chirp", None, 2.0, opts)
    assert rc == 0 and drop(plain(doc)) == drop(cli)
    default = cli_json(capsys, "control", "simulate", "--scenario", "chirp", "--duration-s", "2", "--json")[1]
    assert default["rms_error_kPa"] != cli["rms_error_kPa"]  # the flags reach the controller
    rc, _, err = cli_json(capsys, "control", "simulate", "--scenario", "position", "--tol-kPa", "5")
    assert rc == 2 and "--tol-kPa" in err


def test_bench_map_form_writes_the_sidecar_the_cli_writes(tmp_path, capsys):
    # the page's channel -> (quantity, unit) choices give the sidecar `hea bench sidecar --map` writes
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        d.mkdir()
        shutil.copy(data_path("bench", "bending_PDMS.lvm"), d / "run.lvm")
    mapping = {"Pressure (bar)": ("pressure", "bar"), "Tip X (mm)": ("tip_x", "mm"), "Tip Y (mm)": ("tip_y", "mm")}
    res = bench_services.map_channels(a / "run.lvm", mapping, "PDMS", "240", ("0.5:5:0.5", "bar"), display_root=a)
    argv = ["bench", "sidecar", str(b / "run.lvm"), "--material", "PDMS", "--turns", "240", "--steps", "0.5:5:0.5"]
    argv += ["--steps-unit", "bar", "--map", "Pressure (bar)=pressure_bar", "--map", "Tip X (mm)=tip_x_mm"]
    rc, cli, _ = cli_json(capsys, *argv, "--map", "Tip Y (mm)=tip_y_mm", "--json")
    assert rc == 0 and res["keys"] == cli["keys"] and res["bench"]["ingestible"] is True
    assert (a / "run.yaml").read_text() == (b / "run.yaml").read_text() == res["yaml"]
    assert str(a) not in json.dumps(res)  # the upload folder is not shown
    doc = bench_services.inspect(a / "run.lvm", display_root=a)
    assert doc["first_rows"][1].startswith("0\t0.499376")


def test_render_and_measure_match_cli(tmp_path, capsys):
    png = tmp_path / "f.png"
    rc, truth, _ = cli_json(capsys, "vision", "render", "--angle-deg", "45", "--seed", "3", "--out", str(png), "--json")
    img, mine = vision_services.render_frame(45, 3)
    assert drop(plain(mine), {"image"}) == drop(truth, {"image"})
    assert np.array_equal(cv2.imread(str(png)), img)
    cam = tmp_path / "cam.json"
    vision_services.rig().calib.save(cam)
    rc, doc, _ = cli_json(
        capsys, "vision", "measure", str(png), "--calib", str(cam), "--base-mm", "70,50", "--axis-deg", "0",
        "--plane-offset-mm", "20", "--json",
    )  # fmt: skip
    calib = vision_services.calibration_from_file(cam)
    m, overlay = vision_services.measure_image(png, calib, (70, 50), 0, 20, where=str(png))
    assert m.to_dict() == doc and overlay.shape == img.shape
    # the video path: three frames as an MJPG AVI
    vid = tmp_path / "v.avi"
    w = cv2.VideoWriter(str(vid), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (img.shape[1], img.shape[0]))
    for a in (20, 40, 60):
        w.write(vision_services.render_frame(a, 0)[0])
    w.release()
    rc, doc, _ = cli_json(
        capsys, "vision", "measure", str(vid), "--calib", str(cam), "--base-mm", "70,50", "--axis-deg", "0",
        "--plane-offset-mm", "20", "--json",
    )  # fmt: skip
    seen = []
    frames, df, stats, overlay = vision_services.track_video(
        vid, calib, (70, 50), 0, 20, progress=lambda f, t: seen.append(f)
    )
    assert frames == doc and len(frames) == 3 and stats["frames"] == 3
    assert seen[-1] == pytest.approx(1.0) and overlay is not None


def test_calibration_matches_cli(chessboard_dir, tmp_path, capsys):
    imgs = sorted(chessboard_dir.glob("left0*.jpg"))[:6]
    up = tmp_path / "up"
    up.mkdir()
    for p in imgs:
        shutil.copy(p, up / p.name)
    cam = tmp_path / "cam.json"
    rc, doc, _ = cli_json(capsys, "vision", "calibrate", *map(str, imgs), "--out", str(cam), "--json")
    c = vision_services.calibrate(sorted(up.iterdir()), (9, 6), 25.0, display_root=up)
    d = plain(c.to_dict())
    for k in ("camera_matrix", "dist_coeffs", "rvec", "tvec_mm", "rms_px", "image_size"):
        assert d[k] == doc[k], k
    assert [v["file"] for v in d["views"]] == [p.name for p in imgs]


def test_parse_pair_names_the_parameter():
    assert vision_services.parse_pair("70,50", "base-mm") == (70.0, 50.0)
    with pytest.raises(InputError, match="base-mm"):
        vision_services.parse_pair("70", "base-mm")


def test_records_turn_missing_values_into_none():
    df = pd.DataFrame({"a": [1.0, float("nan")], "b": pd.array([1, None], dtype="Int64")})
    assert common_services.records(df) == [{"a": 1.0, "b": 1}, {"a": None, "b": None}]


def test_the_drive_page_offers_the_registered_scenarios_each_described():
    from control.scenarios.registry import SCENARIOS
    from hea.app.pages.drive import DESCRIPTIONS

    assert set(DESCRIPTIONS) == set(SCENARIOS)
