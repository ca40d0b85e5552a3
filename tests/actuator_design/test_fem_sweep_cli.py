"""FEM sweeps (serial and Dask give the same documents; the cache makes a repeated task free) and the
``hea design fem`` / ``hea design validate`` commands."""

import json

import numpy as np
import pytest

fem = pytest.importorskip("felupe")

from actuator_design.fem import sweep  # noqa: E402
from actuator_design.geometry import Design  # noqa: E402
from elastomers.hyperelastic import NeoHookean  # noqa: E402
from hea.cli import main  # noqa: E402


def _tasks():
    return [
        sweep.make_task(Design(fiber_turns=n, material_model=NeoHookean(0.5e6)), [0.0, 10e3], "tiny") for n in (40, 240)
    ]


def test_task_key_is_a_hash_of_the_inputs():
    a, b = _tasks()
    assert sweep.task_key(a) != sweep.task_key(b)
    assert sweep.task_key(a) == sweep.task_key(json.loads(json.dumps(a)))


def test_serial_and_dask_give_the_same_results_and_the_cache_makes_repeats_free(tmp_path, monkeypatch):
    pytest.importorskip("distributed")
    tasks = _tasks()
    serial = sweep.run(tasks, "serial", cache_dir=False, progress=False)
    on_dask = sweep.run(tasks, "dask", cache_dir=tmp_path, progress=False, n_workers=2)
    for s, d in zip(serial, on_dask):
        assert [p["angle_deg"] for p in s["points"]] == pytest.approx([p["angle_deg"] for p in d["points"]], rel=1e-9)
        assert [p["volume_added_m3"] for p in s["points"]] == pytest.approx(
            [p["volume_added_m3"] for p in d["points"]], rel=1e-9
        )
    assert serial[1]["points"][-1]["angle_deg"] > serial[0]["points"][-1]["angle_deg"] > 0
    assert len(list(tmp_path.glob("*.json"))) == 2

    def no_fem(*a, **k):  # a cached task must not run the FEM again
        raise AssertionError("the FEM ran for a cached task")

    monkeypatch.setattr("actuator_design.fem.simulate.simulate", no_fem)
    again = sweep.run(tasks, "serial", cache_dir=tmp_path, progress=False)
    assert [d["task_key"] for d in again] == [d["task_key"] for d in on_dask]


def test_unknown_executor_is_an_input_error():
    from hea_core.errors import InputError

    with pytest.raises(InputError, match="unknown executor"):
        sweep.run(_tasks()[:1], "threads", cache_dir=False, progress=False)


def test_cli_fem_one_design_writes_json_vtu_xdmf(tmp_path, capsys):
    import meshio

    out = tmp_path / "fem"
    rc = main(
        [
            "design",
            "fem",
            "--turns",
            "240",
            "--pressure-kPa",
            "0,20",
            "--mesh",
            "coarse",
            "--out",
            str(out),
            "--no-cache",
            "--json",
        ]
    )
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p["pressure_kPa"] for p in doc["points"]] == [0.0, 20.0]
    assert doc["points"][1]["angle_deg"] > 5 and doc["points"][1]["volume_added_ml"] > 0
    saved = json.loads((out / "fem.json").read_text())
    assert saved["schema"] == "hea-fem/1" and saved["complete"] is True and "felupe" in saved["generator"]
    m = meshio.read(out / "fem.vtu")
    assert m.point_data["displacement_m"].shape == (len(m.points), 3)
    with meshio.xdmf.TimeSeriesReader(out / "fem.xdmf") as r:
        r.read_points_cells()
        assert r.num_steps == 2


def test_cli_fem_bad_input_exits_2(tmp_path, capsys):
    assert main(["design", "fem", "--pressure-kPa", "0:700:100", "--out", str(tmp_path)]) == 2
    assert main(["design", "fem", "--material", "Unobtainium", "--out", str(tmp_path)]) == 2
    assert "Unobtainium" in capsys.readouterr().err


def test_cli_validate_writes_table_and_figure(tmp_path, capsys):
    assert main(["design", "validate", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert (tmp_path / "validation.csv").exists() and (tmp_path / "validation.png").exists()
    assert doc["goal"] == 0.05 and doc["held-out"]["n_points"] > 20
    table = np.genfromtxt(tmp_path / "validation.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(table) == doc["n_points"]
