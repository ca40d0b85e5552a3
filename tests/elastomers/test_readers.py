"""Readers: the real SRMD files as published, the tidy CSV, and every kind of bad input (named)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from elastomers.readers import as_tidy, read_srmd_file, read_tensile, read_tidy_csv, srmd_path
from hea_core.errors import DataFormatError, InputError, ValidationError


def test_all_srmd_files_parse(srmd_dir):
    files = sorted(srmd_dir.glob("*.csv"))
    assert len(files) >= 19
    for f in files:
        df = read_tensile(f)
        assert df.attrs["format"] == "srmd" and (df["mode"] == "uniaxial").all()
        assert len(df) > 50 and np.isfinite(df["nominal_stress_Pa"]).all()
        np.testing.assert_allclose(df["stretch"], 1 + df["engineering_strain"])
        # the published true strain is ln(1 + engineering strain): checks we took the right columns
        np.testing.assert_allclose(df["true_strain"], np.log(df["stretch"]), atol=1e-4)
        assert df["nominal_stress_Pa"].iloc[-1] == df["nominal_stress_Pa"].max()


def test_dragon_skin_30_values(srmd_dir):
    df = read_srmd_file(srmd_dir / "Dragon Skin 30.csv")
    assert df.attrs["material"] == "DragonSkin30" and df.attrs["supplier"] == "Smooth-On"
    assert df.attrs["rows_read"] == 311 and df.attrs["rows_dropped_after_failure"] == 1
    assert df.attrs["thickness_m"] == pytest.approx(0.003) and df.attrs["gauge_length_m"] == pytest.approx(0.033)
    # first data row: 0.2;...;0.0446;0.01736 (engineering strain, MPa)
    assert df["stretch"].iloc[0] == pytest.approx(1.0446)
    assert df["nominal_stress_Pa"].iloc[0] == pytest.approx(17360.0)
    assert df["nominal_stress_Pa"].iloc[-1] == pytest.approx(4.15491e6)
    assert srmd_path(srmd_dir, "dragon skin 30").name == "Dragon Skin 30.csv"
    with pytest.raises(InputError, match="no SRMD file for material 'Unobtainium'"):
        srmd_path(srmd_dir, "Unobtainium")


def test_srmd_corrupted_row_named(srmd_dir, tmp_path):
    lines = (srmd_dir / "Dragon Skin 30.csv").read_text().splitlines()
    lines[30] = "1.3;0.25886;0.1684;abc;0.13"
    bad = tmp_path / "ds30.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValidationError) as ei:
        read_tensile(bad)
    assert ei.value.row == 31 and ei.value.column == "Engineering Strain"
    lines = (srmd_dir / "Dragon Skin 30.csv").read_text().splitlines()
    hdr = lines.index(next(l for l in lines if l.startswith("Time")))
    lines[hdr] = lines[hdr].replace("Engineering Stress (MPa)", "Stress")
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="missing column 'Engineering Stress \\(MPa\\)'"):
        read_tensile(bad)


def _write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "text,exc,pattern",
    [
        ("", DataFormatError, "empty file"),
        ("mode;stretch;nominal_stress_Pa\nuniaxial;1.5;1000\n", DataFormatError, "semicolons"),
        ("stretch,nominal_stress_Pa\n1.5,1000\n", InputError, "missing column 'mode'"),
        ("mode,nominal_stress_Pa\nuniaxial,1000\n", InputError, "missing column 'stretch' or 'strain'"),
        ("mode,stretch,stress\nuniaxial,1.5,1000\n", InputError, "missing stress column"),
        (
            "mode,stretch,nominal_stress_Pa\nuniaxial,1.5,1000\ntorsion,1.6,1100\n",
            ValidationError,
            ":3, column 'mode': unknown mode 'torsion'",
        ),
        (
            "mode,stretch,nominal_stress_Pa\nuniaxial,1.5,1000\nuniaxial,-0.2,1100\n",
            ValidationError,
            ":3, column 'stretch': stretch -0.2 <= 0",
        ),
        (
            "mode,strain,nominal_stress_kPa\nuniaxial,0.5,1\nuniaxial,-1.5,2\n",
            ValidationError,
            ":3, column 'strain': stretch -0.5 <= 0",
        ),
        (
            "mode,stretch,nominal_stress_Pa\nuniaxial,1.5,nan\n",
            ValidationError,
            ":2, column 'nominal_stress_Pa': nan is not a finite number",
        ),
        ("mode,stretch,nominal_stress_Pa\nuniaxial,,1000\n", ValidationError, ":2, column 'stretch': empty"),
        ("mode,stretch,nominal_stress_Pa\n", DataFormatError, "no data rows"),
    ],
)
def test_tidy_bad_input(tmp_path, text, exc, pattern):
    with pytest.raises(exc, match=pattern):
        read_tensile(_write(tmp_path, text))


def test_tidy_units_and_aliases(tmp_path):
    p = _write(tmp_path, "mode,strain,nominal_stress_MPa\nuniaxial,0.5,0.2\npure_shear,1.0,0.4\nbiaxial,0.1,0.05\n")
    df = read_tidy_csv(p)
    assert list(df["mode"]) == ["uniaxial", "planar", "equibiaxial"]
    np.testing.assert_allclose(df["stretch"], [1.5, 2.0, 1.1])
    np.testing.assert_allclose(df["nominal_stress_Pa"], [2e5, 4e5, 5e4])


rows = st.lists(
    st.tuples(
        st.sampled_from(["uniaxial", "equibiaxial", "planar"]),
        st.floats(0.05, 20.0, allow_nan=False),
        st.floats(-1e7, 1e7, allow_nan=False),
    ),
    min_size=1,
    max_size=30,
)


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows, st.sampled_from([("Pa", 1.0), ("kPa", 1e3), ("MPa", 1e6)]), st.booleans())
def test_tidy_round_trip(tmp_path, data, unit, as_strain):
    name, f = unit
    xcol = "strain" if as_strain else "stretch"
    lines = [f"mode,{xcol},nominal_stress_{name}"]
    for m, lam, p in data:
        x = lam - 1.0 if as_strain else lam
        lines.append(f"{m},{x!r},{p / f!r}")
    df = read_tensile(_write(tmp_path, "\n".join(lines) + "\n", "rt.csv"))
    assert list(df["mode"]) == [d[0] for d in data]
    np.testing.assert_allclose(df["stretch"], [d[1] for d in data], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(df["nominal_stress_Pa"], [d[2] for d in data], rtol=1e-12, atol=1e-9)


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows, st.data(), st.sampled_from(["nan", "-1.0", "0", "x", "inf"]))
def test_tidy_one_bad_cell_is_named(tmp_path, data, draw, bad):
    k = draw.draw(st.integers(0, len(data) - 1))
    lines = ["mode,stretch,nominal_stress_Pa"]
    for i, (m, lam, p) in enumerate(data):
        lines.append(f"{m},{bad if i == k else repr(lam)},{p!r}")
    with pytest.raises(ValidationError) as ei:
        read_tensile(_write(tmp_path, "\n".join(lines) + "\n", "bad.csv"))
    assert ei.value.row == k + 2 and ei.value.column == "stretch"
    assert f"bad.csv:{k + 2}" in str(ei.value)


def test_as_tidy_dataframe_checks():
    with pytest.raises(ValidationError, match="row 2, column 'stretch'"):
        as_tidy(pd.DataFrame({"mode": ["uniaxial"] * 2, "stretch": [1.2, np.nan], "nominal_stress_Pa": [1.0, 2.0]}))
    with pytest.raises(InputError, match="missing column 'mode'"):
        as_tidy(pd.DataFrame({"stretch": [1.2], "nominal_stress_Pa": [1.0]}))


def test_comment_lines_before_the_header_are_skipped(tmp_path):
    p = _write(tmp_path, "# synthetic: true\n# seed: 1\n\nmode,stretch,nominal_stress_Pa\nuniaxial,1.5,1000\n")
    df = read_tidy_csv(p)
    assert list(df["stretch"]) == [1.5] and list(df["nominal_stress_Pa"]) == [1000.0]
    with pytest.raises(DataFormatError, match="only comment lines"):
        read_tensile(_write(tmp_path, "# synthetic: true\n", "c.csv"))


def test_bundled_synthetic_tensile_file_says_so_and_is_reproducible():
    # honest data: the generated file itself names itself synthetic, its generator and its seed, and the
    # generator reproduces it byte for byte
    import importlib.util

    from hea_core.paths import data_path

    path = data_path("elastomers", "synthetic_ogden3.csv")
    text = path.read_text()
    head = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert any("synthetic: true" in ln for ln in head)
    assert any("make_synthetic_tensile.py" in ln for ln in head) and any("20261213" in ln for ln in head)
    script = Path(__file__).resolve().parents[2] / "scripts" / "make_synthetic_tensile.py"
    spec = importlib.util.spec_from_file_location("make_synthetic_tensile", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.text() == text
    assert len(read_tensile(path)) == 55


def test_srmd_bad_strain_row_counts_blank_lines(srmd_dir, tmp_path):
    # the row named for a strain <= -1 is the file's own line, also after a blank line in the data
    lines = (srmd_dir / "Dragon Skin 30.csv").read_text().splitlines()
    hdr = lines.index(next(l for l in lines if l.startswith("Time")))
    lines.insert(hdr + 3, "")
    k = hdr + 6
    parts = lines[k].split(";")
    parts[3] = "-1.5"
    lines[k] = ";".join(parts)
    bad = tmp_path / "ds30.csv"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValidationError) as ei:
        read_tensile(bad)
    assert ei.value.row == k + 1 and ei.value.column == "Engineering Strain"
