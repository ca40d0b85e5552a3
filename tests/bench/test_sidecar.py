"""A lab's own file gets in through a sidecar: ``hea bench sidecar`` maps its channels, the file then ingests;
``hea bench inspect`` shows the first data lines as written (a decimal comma is seen there)."""

from __future__ import annotations

import json
import shutil

import pytest
import yaml

from bench.fileinfo import inspect_file
from bench.sidecar import parse_map, parse_steps, sidecar_doc
from bench.validate import load_file
from hea.cli import main
from hea_core.errors import InputError, ParameterError
from hea_core.paths import data_path, shared_dir


def test_parse_map_splits_at_the_last_equals_and_checks_the_column():
    assert parse_map(["a=b=force_N", "Temp (C)=-", "P=pressure_bar"]) == {
        "a=b": "force_N",
        "Temp (C)": None,
        "P": "pressure_bar",
    }
    with pytest.raises(ParameterError, match="--map"):
        parse_map(["Load"])
    with pytest.raises(ParameterError, match="unknown force unit 'kg'"):
        parse_map(["Load=force_kg"])
    assert parse_steps("0.5:5:0.5", "bar") == {"start": 0.5, "stop": 5.0, "step": 0.5, "unit": "bar"}
    with pytest.raises(ParameterError, match="--steps"):
        parse_steps("5:1:1", "bar")


def test_a_sidecar_written_from_the_map_makes_a_bare_labview_file_ingest(tmp_path, capsys):
    # the bundled PDMS bending file without its sidecar: LabVIEW's channel names, refused as they stand
    lvm = tmp_path / "run1.lvm"
    shutil.copy(data_path("bench", "bending_PDMS.lvm"), lvm)
    with pytest.raises(InputError, match="docs/bench_files.md"):
        load_file(lvm)
    argv = ["bench", "sidecar", str(lvm), "--map", "Pressure (bar)=pressure_bar", "--map", "Tip X (mm)=tip_x_mm"]
    argv += ["--map", "Tip Y (mm)=tip_y_mm", "--material", "PDMS", "--turns", "240", "--steps", "0.5:5:0.5"]
    assert main([*argv, "--steps-unit", "bar", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["bench"]["ingestible"] is True
    side = yaml.safe_load((tmp_path / "run1.yaml").read_text())
    assert side["column_map"] == {"Pressure (bar)": "pressure_bar", "Tip X (mm)": "tip_x_mm", "Tip Y (mm)": "tip_y_mm"}
    _, tests = load_file(lvm)
    (t,) = tests
    assert (t.kind, t.meta["material"], t.meta["fiber_turns"]) == ("bending", "PDMS", 240)
    # the bar column is stored in Pa: the file's first pressure 0.499376 bar
    assert t.points["pressure_Pa"].iloc[0] == pytest.approx(0.499376e5)
    # a second run does not replace the lab's sidecar
    assert main(argv) == 2
    assert "exists already" in capsys.readouterr().err


def test_unmapped_channels_are_listed_as_ignored_and_unknown_names_refused(tmp_path):
    lvm = tmp_path / "run1.lvm"
    shutil.copy(data_path("bench", "bending_PDMS.lvm"), lvm)
    info = inspect_file(lvm, bench_check=False)
    doc = sidecar_doc(info, {"Pressure (bar)": "pressure_bar"}, material="PDMS")
    assert doc["column_map"] == {"Pressure (bar)": "pressure_bar", "Tip X (mm)": None, "Tip Y (mm)": None}
    with pytest.raises(InputError, match="no channel 'Load'"):
        sidecar_doc(info, {"Load": "force_N"})


def test_inspect_shows_the_first_rows_as_written(capsys):
    shared = shared_dir()
    if shared is None or not (shared / "data" / "labview-lvm").is_dir():
        pytest.skip("../shared/data not present")
    short = shared / "data" / "labview-lvm" / "short.lvm"  # Decimal_Separator ','
    info = inspect_file(short, rows=3)
    assert len(info.first_rows) == 4 and info.first_rows[0].startswith("X_Value")
    assert "0,914018" in info.first_rows[1]
    assert main(["bench", "inspect", str(short), "--rows", "2"]) == 0
    assert "first rows as written:" in capsys.readouterr().out
