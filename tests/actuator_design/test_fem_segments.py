"""The FEM of segmented tubes: the bundled reference set (``scripts/make_fem_segments.py``, its FEM version in
the header) re-run at one point, and the reduced model against it (the 5 % goal of ``hea design validate``).
Agreement with the project's own FEM (self-consistency for the two calibration tubes), not validation."""

from __future__ import annotations

import numpy as np
import pytest

from actuator_design import junction, validation
from actuator_design.fem.sweep import FEM_VERSION
from hea_core.paths import data_path


@pytest.fixture(scope="module")
def table():
    return validation.compare_segments(validation.load_segment_reference())


def _header(name):
    return dict(
        line[2:].split(": ", 1)
        for line in data_path("design", name).read_text().splitlines()
        if line.startswith("# ") and ": " in line
    )


def test_bundled_tables_name_the_fem_that_made_them():
    """Both tables name the FEM version and mesh that made them (the re-run below checks that today's FEM,
    :data:`~actuator_design.fem.sweep.FEM_VERSION`, still gives their numbers)."""
    heads = [_header(name) for name in ("fem_segments.csv", "fem_segments_reference.csv")]
    for head in heads:
        assert head["fem_version"].startswith("hea-fem/") and head["mesh"].startswith("coarse")
        assert int(head["fem_version"].split("/")[1]) <= int(FEM_VERSION.split("/")[1])
    assert heads[0]["fem_version"] == heads[1]["fem_version"] and heads[0]["felupe"] == heads[1]["felupe"]


def test_one_point_re_run_matches_the_bundled_table(tmp_path, capsys):
    """PDMS extend-then-bend at 25 kPa, coarse mesh, re-run here through ``hea design fem --design``: the
    table's angle, tip and volume, and the design file's error against this FEM stated."""
    import json

    pytest.importorskip("felupe")  # the FEM is the optional extra hea-toolkit[fem]
    from actuator_design.designfile import write_design
    from hea.cli import main

    ref = validation.load_segment_reference()
    row = ref[(ref["name"] == "PDMS extend-bend") & (ref["pressure_Pa"] == 25e3)].iloc[0]
    d = validation.segmented_design(row["material"], row["segments"])
    write_design(tmp_path / "d.json", d, n_pressures=21)
    argv = ["design", "fem", "--design", str(tmp_path / "d.json"), "--pressure-kPa", "25", "--mesh", "coarse"]
    assert main([*argv, "--no-cache", "--out", str(tmp_path / "fem"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    pt = doc["points"][0]
    assert np.radians(pt["angle_deg"]) == pytest.approx(row["angle_rad"], rel=1e-5)
    assert pt["volume_added_m3"] == pytest.approx(row["volume_m3"], rel=1e-5)
    assert pt["tip_x_mm"] * 1e-3 == pytest.approx(row["tip_x_m"], rel=1e-6)
    check = doc["design_file_against_fem"]
    assert check["n_points"] == 1 and abs(check["max_abs_err_angle"]) <= validation.GOAL
    assert doc["design"]["segments"][0]["kind"] == "extending"


def test_reduced_model_within_the_goal_on_held_out_segmented_tubes(table):
    """Angle within 5 % on all seven held-out tubes (3.0 %), volume within 2.5 % on all but the tube without
    a bending segment; that one checks the extension law alone, with the end zones of the clamp and the
    cap (actuator_design.extension.end_zone_length): its extension within 2.1 %, its volume 4.4 % high (without
    the end zones 3.0 % and 5.4 %; of what is left, about 2.3 % of the volume is the coarse mesh's, which the
    default mesh fills, perf/RESULTS.md)."""
    s = validation.summary(table)
    held = s["held-out"]
    assert held["n_designs"] == 7 and held["max_abs_err_angle"] <= validation.GOAL
    ext = table["name"] == "PDMS extending"
    ok = ~table["beyond_full_turn"] & (table["role"] == "held-out")
    assert np.max(np.abs(table.loc[ok & ~ext, "err_volume"])) <= 0.025  # 2.4 % measured
    assert np.max(np.abs(table.loc[ext, "err_extension"])) <= 0.021  # 2.0 % measured
    assert 0.035 < np.max(table.loc[ext, "err_volume"]) <= 0.045  # 4.4 % measured
    assert s["beyond_goal"] == []  # the extending-only tube was the one beyond the 5 % goal


def test_end_zone_losses_reproduce_their_calibration_tubes(table):
    """Self-consistency: the two calibration tubes agree within the table's interpolation; without the loss
    they would not (the end zone is doing work)."""
    cal = table[(table["role"] == "calibration") & ~table["beyond_full_turn"]]
    assert np.max(np.abs(cal["err_angle"])) < 1e-6 and np.max(np.abs(cal["err_volume"])) <= 0.033  # 3.2 %
    q, dp, dd, _ = junction.table()
    assert np.all(dp > 0) and np.all(dd > 0)
    assert junction.end_loss(q[3], True, True) == pytest.approx(dp[3] + dd[3], rel=1e-12)
    assert junction.free_ends(
        validation.segmented_design("PDMS", "bending:60:80,extending:50:70,bending:60:80").segments, 2
    ) == (True, False)
