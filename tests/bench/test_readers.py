"""Each format round-trips; column maps, sidecars, header metadata and units work."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.validate import load_file
from bench.writers import write_csv, write_lvm
from hea_core.errors import DataFormatError, ValidationError

from .conftest import STEPS_BAR, force_frame, write_force


@pytest.mark.parametrize("fmt", ["csv", "lvm", "tdms"])
def test_round_trip_each_format(tmp_path, fmt):
    frame = force_frame(seed=3)
    path = write_force(tmp_path / f"t.{fmt}", fmt, frame)
    raw, tests = load_file(path)
    assert raw.format == fmt and len(tests) == 1
    t = tests[0]
    assert t.kind == "force" and t.meta["material"] == "PDMS" and t.meta["fiber_turns"] == 240
    pts = t.points
    # 6 significant digits written: relative error below 1e-5
    np.testing.assert_allclose(pts["pressure_Pa"], frame["pressure_Pa"], rtol=1e-5)
    np.testing.assert_allclose(pts["force_N"], frame["force_N"], rtol=1e-5, atol=1e-9)
    assert list(pts["direction"]) == list(frame["direction"])
    assert list(pts["repeat"]) == list(frame["repeat"])
    # steps 0.5, 1.0, 1.5, 2.0 bar -> index 0..3; 2 repeats x (4 up + 3 down) x 2 samples
    assert sorted(pts["step"].unique()) == [0, 1, 2, 3] and len(pts) == 28
    np.testing.assert_allclose(sorted(pts["nominal_Pa"].unique()), [0.5e5, 1e5, 1.5e5, 2e5])


@pytest.mark.parametrize("fmt", ["lvm", "tdms"])
def test_direction_and_repeat_inferred_when_not_logged(tmp_path, fmt):
    frame = force_frame(seed=4, repeats=3)
    path = write_force(
        tmp_path / f"t.{fmt}", fmt, frame[["time_s", "pressure_Pa", "force_N"]].assign(direction="load", repeat=1)
    )
    # rewrite without direction/repeat channels: LabVIEW logs only pressure and force
    from bench.writers import with_units, write_tdms

    f = with_units(frame[["time_s", "pressure_Pa", "force_N"]], {"pressure": "kPa"})
    meta = {"material": "PDMS", "fiber_turns": 240, "steps": STEPS_BAR}
    (write_lvm if fmt == "lvm" else write_tdms)(path, f, meta)
    _, (t,) = load_file(path)
    assert list(t.points["direction"]) == list(frame["direction"])
    assert list(t.points["repeat"]) == list(frame["repeat"])


def test_lvm_rows_are_file_lines(tmp_path):
    frame = force_frame()
    frame.loc[5, "force_N"] = 25.0  # over the 10 N cell
    path = write_force(tmp_path / "t.lvm", "lvm", frame)
    lines = path.read_text().splitlines()
    with pytest.raises(ValidationError) as ei:
        load_file(path)
    (prob,) = ei.value.problems
    assert "over the load cell range" in prob.message
    # the row named is the line that holds the value (1-based)
    assert lines[prob.row - 1].split("\t")[2] == "25"


def test_column_map_and_units_in_sidecar(tmp_path):
    frame = force_frame()
    lab = pd.DataFrame(
        {
            "Zeit": frame["time_s"],
            "Druck (psi)": frame["pressure_Pa"] / 6894.757293168361,
            "Kraft (gf)": frame["force_N"] / 9.80665e-3,
            "Richtung": frame["direction"],
            "Wdh": frame["repeat"],
        }
    )
    path = write_csv(tmp_path / "lab.csv", lab, None, float_format="%.9g")
    (tmp_path / "lab.json").write_text(
        json.dumps(
            {
                "material": "NR",
                "fiber_turns": 120,
                "test_id": "NR-1",
                "operator": "ab",
                "steps": {"start": 0.5, "stop": 2.0, "step": 0.5, "unit": "bar"},
                "length_mm": 170,
                "column_map": {
                    "Zeit": "time_s",
                    "Druck (psi)": "pressure_psi",
                    "Kraft (gf)": "force_gf",
                    "Richtung": "direction",
                    "Wdh": "repeat",
                },
            }
        )
    )
    _, (t,) = load_file(path)
    assert t.test_id == "NR-1" and t.meta["material"] == "NR" and t.meta["operator"] == "ab"
    assert t.meta["length_m"] == pytest.approx(0.170)
    np.testing.assert_allclose(t.points["force_N"], frame["force_N"], rtol=1e-8)
    np.testing.assert_allclose(t.points["pressure_Pa"], frame["pressure_Pa"], rtol=1e-8)


def test_header_and_sidecar_mismatch_is_reported(tmp_path):
    path = write_force(tmp_path / "t.csv", "csv")
    (tmp_path / "t.yaml").write_text("material: NR\nfiber_turns: 240\n")
    with pytest.raises(ValidationError) as ei:
        load_file(path)
    assert any("mismatched metadata 'material'" in p.message for p in ei.value.problems)


def test_not_a_file_of_its_type(tmp_path):
    p = tmp_path / "x.lvm"
    p.write_text("time,pressure_kPa\n1,2\n")
    with pytest.raises(DataFormatError, match="not an LVM file"):
        load_file(p)
    q = tmp_path / "x.tdms"
    q.write_bytes(b"garbage" * 10)
    with pytest.raises(DataFormatError, match="cannot read TDMS"):
        load_file(q)
    r = tmp_path / "x.csv"
    r.write_text("# steps: {start: 0.5, stop: 2, step: 0.5, unit: bar}\npressure_bar;force_N\n0.5;1\n")
    with pytest.raises(ValidationError, match="unknown column 'pressure_bar;force_N'"):
        load_file(r)


@pytest.mark.parametrize("bad,line", [("0.5,1,load\n", 4), ("0.5,1,load,1,9\n", 4)])
def test_csv_wrong_field_count_names_the_line(tmp_path, bad, line):
    p = tmp_path / "x.csv"
    p.write_text(
        "# steps: {start: 0.5, stop: 2, step: 0.5, unit: bar}\npressure_bar,force_N,direction,repeat\n"
        "0.5,0.1,load,1\n" + bad + "1.0,0.2,load,1\n"
    )
    with pytest.raises(DataFormatError) as ei:
        load_file(p)
    assert ei.value.row == line and "header has 4" in str(ei.value)


@settings(max_examples=15, deadline=None)
@given(
    st.lists(st.floats(min_value=0.0, max_value=9.99, allow_nan=False), min_size=7, max_size=7),
    st.sampled_from(["N", "gf", "mN"]),
    st.sampled_from(["kPa", "bar", "psi", "Pa"]),
)
def test_csv_round_trip_property(tmp_path_factory, forces, funit, punit):
    """Any in-range forces in any unit come back in SI (within the 9 significant digits written)."""
    tmp = tmp_path_factory.mktemp("rt")
    frame = force_frame(repeats=1, samples=1)
    frame["force_N"] = forces
    path = write_force(tmp / "t.csv", "csv", frame, units={"pressure": punit, "force": funit}, float_format="%.9g")
    _, (t,) = load_file(path)
    np.testing.assert_allclose(t.points["force_N"], forces, rtol=2e-6, atol=1e-9)
    np.testing.assert_allclose(t.points["pressure_Pa"], frame["pressure_Pa"], rtol=2e-6)


@settings(max_examples=20, deadline=None)
@given(st.integers(1, 4), st.integers(1, 4), st.integers(1, 9))
def test_inferred_direction_and_repeat_property(tmp_path_factory, repeats, samples, n_steps):
    """Without logged direction/repeat, any stepped protocol with equal dwell is recovered exactly."""
    from bench.protocol import step_sequence
    from bench.writers import write_tdms

    seq = step_sequence(0.5e5, 0.5e5 * (n_steps + 1), 0.5e5, repeats=repeats, samples_per_step=samples)
    frame = pd.DataFrame({"pressure_kPa": seq["nominal_Pa"] / 1e3, "force_N": 0.1 + 0.0 * seq["nominal_Pa"]})
    meta = {
        "material": "PDMS",
        "fiber_turns": 240,
        "steps": {"start": 0.5, "stop": 0.5 * (n_steps + 1), "step": 0.5, "unit": "bar"},
    }
    path = write_tdms(tmp_path_factory.mktemp("inf") / "t.tdms", frame, meta)
    _, (t,) = load_file(path)
    assert list(t.points["direction"]) == list(seq["direction"])
    assert list(t.points["repeat"]) == list(seq["repeat"])
