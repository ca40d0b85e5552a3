"""Real files that nobody here wrote: LabVIEW's LVM variants (../shared/data/labview-lvm, from lvm_read's
test data) and NI's TDMS files shipped with npTDMS. Validation: `hea bench inspect` is checked against
each library's own reading of the same bytes (values equal), and against values read off the files by eye."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import lvm_read
import numpy as np
import pytest

from bench.fileinfo import inspect_file
from bench.readers import read_raw
from bench.store import Store
from bench.validate import load_file
from hea.cli import main
from hea_core.errors import DataFormatError, ValidationError

from .conftest import force_frame, write_force

LVM_FILES = [
    "short.lvm",
    "short_new_line_end.lvm",
    "with_comments.lvm",
    "with_empty_fields.lvm",
    "no_decimal_separator.lvm",
    "multi_time_column.lvm",
    "long_single_header_multi_ch.lvm",
]


@pytest.fixture(scope="session")
def lvm_dir(shared_data) -> Path:
    d = shared_data / "labview-lvm"
    if not d.is_dir():
        pytest.skip("../shared/data/labview-lvm not present")
    return d


def _ascii(s: str) -> str:
    # lvm_read opens files as UTF-8 with errors='ignore': it drops the Windows-1252 bytes (é, °) we decode
    return s.encode("ascii", "ignore").decode()


def test_every_shared_lvm_file_is_listed(lvm_dir):
    assert sorted(p.name for p in lvm_dir.glob("*.lvm")) == sorted(LVM_FILES)


@pytest.mark.parametrize("name", LVM_FILES)
def test_inspect_matches_lvm_reads_own_reading(lvm_dir, name, capsys):
    path = lvm_dir / name
    info = inspect_file(path)
    assert main(["bench", "inspect", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [(c["name"], c["samples"]) for c in doc["channels"]] == [(c.name, c.samples) for c in info.channels]
    theirs = lvm_read.read(str(path), read_from_pickle=False, dump_file=False)
    assert info.format == "lvm" and len(info.segments) == theirs["Segments"]
    for s in range(theirs["Segments"]):
        seg = theirs[s]
        data = np.asarray(seg["data"], dtype=float)
        names = [n for n in seg["Channel names"] if n != "Comment"]
        ours = [c for c in info.channels if c.group in (None, f"segment {s + 1}")]
        assert [_ascii(c.name) for c in ours] == [_ascii(n) or "X_Value" for n in names]
        multi = theirs.get("X_Columns") == "Multi"
        k = 0
        for j, c in enumerate(ours):
            col = data[:, j] if j < data.shape[1] else np.full(data.shape[0], np.nan)
            # values equal, empty cells (NaN) in the same places
            np.testing.assert_array_equal(np.asarray(c.values, dtype=float), col)
            assert c.samples == int(np.isfinite(col).sum()) and c.rows == data.shape[0]
            if c.kind == "x":
                continue
            h = 2 * k if multi else k
            want = seg["Samples"][h]
            assert c.declared_samples == (None if want != want else int(want))
            if "Y_Unit_Label" in seg:
                assert _ascii(c.unit) == _ascii(seg["Y_Unit_Label"][h])
            k += 1
    # the JSON document is plain JSON (no NaN), whatever the file holds
    json.loads(json.dumps(info.to_dict(), allow_nan=False))


def test_lvm_variants_read_by_eye(lvm_dir):
    """Values read off the files in a text editor."""
    short = inspect_file(lvm_dir / "short.lvm")  # Decimal_Separator ',': "0,914018"
    exc, resp = short.channels
    assert (exc.name, exc.unit, resp.unit) == ("Excitation (Trigger)", "Newtons", "m/s^2")
    assert exc.values[0] == 0.914018 and resp.values[-1] == 1.212775 and exc.samples == 10
    assert short.header["Decimal_Separator"] == "," and short.header["Operator"] == "JS"
    # the same data without the final newline
    np.testing.assert_array_equal(inspect_file(lvm_dir / "short_new_line_end.lvm").channels[0].values, exc.values)

    com = inspect_file(lvm_dir / "with_comments.lvm")  # Windows-1252 text: 0xE3 = ã, 0xB0 = °
    assert com.encoding == "cp1252"
    assert [c.name for c in com.channels] == ["X_Value", "Pressão ABS. (MPa)", "Temperatura (°C)", "Volume (ml)"]
    assert [c.unit for c in com.channels[1:]] == ["MPa", "°C", "ml"]
    assert com.comments["values"] == {"OK": 6, "LOST COMMUNICATION": 3}
    # the header says Samples 1 while 9 rows follow: reported, not hidden
    assert com.channels[1].declared_samples == 1 and com.channels[1].samples == 9
    assert any("declares 1 sample(s), the file holds 9" in n for n in com.notes)

    empty = inspect_file(lvm_dir / "with_empty_fields.lvm")
    by = {c.name: c for c in empty.channels}
    assert by["Untitled"].samples == 0 and by["Untitled"].declared_samples == 0 and by["Dev0/Ai0"].samples == 7
    assert empty.segments[0]["Notes"] == "X values guaranteed valid only for Dev0/Ai0"

    multi = inspect_file(lvm_dir / "multi_time_column.lvm")  # X_Columns Multi: a time column per channel
    assert [c.name for c in multi.channels] == ["X_Value", "Voltage", "X_Value", "Acceleration"]
    assert multi.channels[2].properties["x_of"] == "Acceleration" and multi.channels[3].unit == "g"
    assert multi.channels[2].values[1] == 1.953125e-5

    nodec = inspect_file(lvm_dir / "no_decimal_separator.lvm")
    assert "Decimal_Separator" not in nodec.header and any("'.' assumed" in n for n in nodec.notes)
    assert [c.name for c in nodec.channels if c.kind != "x"] == ["ax", "ay", "az"]

    long = inspect_file(lvm_dir / "long_single_header_multi_ch.lvm")  # Writer_Version 0.92, one header
    assert long.header["Writer_Version"] == "0.92" and [c.unit for c in long.channels] == ["g", "m/s^2", "m/s^2"]
    assert [c.samples for c in long.channels] == [16384] * 3 and long.channels[0].declared_samples == 8192


def test_cp1252_lvm_is_read_not_refused(lvm_dir):
    # before: "not a text LVM file (invalid start byte)"; now read, and judged on its columns
    raw = read_raw(lvm_dir / "with_comments.lvm")
    assert raw.encoding == "cp1252" and "Pressão ABS. (MPa)" in raw.columns and len(raw.rows) == 9
    with pytest.raises(ValidationError) as ei:
        load_file(lvm_dir / "with_comments.lvm")
    assert "unknown column 'Pressão ABS. (MPa)'" in str(ei.value)
    multi = read_raw(lvm_dir / "multi_time_column.lvm")  # the two equal time columns become one
    assert list(multi.columns) == ["X_Value", "Voltage", "Acceleration"]


def test_cp1252_bench_lvm_with_a_column_map_ingests(tmp_path):
    """A LabVIEW log written in the Windows code page (degree sign in a channel name) ingests whole."""
    path = write_force(tmp_path / "t.lvm", "lvm", force_frame(seed=5))
    text = path.read_text(encoding="utf-8").replace("\tforce_N\t", "\tKraft (N) bei 20 °C\t")
    path.write_bytes(text.encode("cp1252"))
    (tmp_path / "t.yaml").write_text('column_map: {"Kraft (N) bei 20 °C": force_N}\n', encoding="utf-8")
    raw, (t,) = load_file(path)
    assert raw.encoding == "cp1252" and t.kind == "force" and len(t.points) == 28
    np.testing.assert_allclose(t.points["force_N"], force_frame(seed=5)["force_N"], rtol=1e-5, atol=1e-9)


def test_cli_inspect_json_and_text(lvm_dir, capsys):
    assert main(["bench", "inspect", str(lvm_dir / "with_comments.lvm"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["encoding"] == "cp1252" and doc["header"]["Operator"] == "LaGEsc"
    press = doc["channels"][1]
    assert press["unit"] == "MPa" and press["samples"] == 9 and press["max"] == pytest.approx(1.89337)
    assert doc["bench"]["ingestible"] is False and "unknown column" in doc["bench"]["problems"][0]
    assert main(["bench", "inspect", str(lvm_dir / "short.lvm")]) == 0
    out = capsys.readouterr().out
    assert "Excitation (Trigger)" in out and "Newtons" in out and "not ingestible" in out


def test_cli_inspect_a_bench_file_says_it_ingests(tmp_path, capsys):
    path = write_force(tmp_path / "t.tdms", "tdms")
    assert main(["bench", "inspect", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {c["name"]: c["unit"] for c in doc["channels"]}["pressure"] == "kPa"
    assert doc["bench"]["tests"] == [{"test_id": "t", "kind": "force", "n_points": 28}]
    assert doc["header"]["material"] == "PDMS"


# --- an LVM with a header and no data ----------------------------------------------------------------------
HEAD = "LabVIEW Measurement\t\nWriter_Version\t2\nSeparator\tTab\nDecimal_Separator\t.\n***End_of_Header***\t\n"
CHAN = "\nChannels\t2\t\t\nSamples\t0\t0\t\n***End_of_Header***\t\t\t\n"


@pytest.mark.parametrize(
    "text",
    [HEAD, HEAD + CHAN, HEAD + CHAN + "X_Value\tpressure_kPa\tforce_N\tComment\n"],
    ids=["file-header-only", "channel-header-no-x-row", "x-row-no-data"],
)
def test_lvm_header_without_data_is_a_clear_error(tmp_path, text):
    p = tmp_path / "empty.lvm"
    p.write_text(text)
    # lvm_read itself fails here with KeyError: 'data' or a separator hint
    with pytest.raises(DataFormatError, match="LVM header but no data"):
        read_raw(p)
    with pytest.raises(DataFormatError, match="LVM header but no data"):
        inspect_file(p)


def test_folder_ingest_reports_the_empty_lvm_and_goes_on(tmp_path, capsys):
    folder = tmp_path / "runs"
    folder.mkdir()
    (folder / "a_empty.lvm").write_text(HEAD + CHAN)
    write_force(folder / "b_good.csv", "csv")
    db = tmp_path / "s.db"
    with Store(db) as st:
        rep = st.ingest([folder])
    assert [(Path(f.path).name, f.status) for f in rep.files] == [
        ("a_empty.lvm", "rejected"),
        ("b_good.csv", "ingested"),
    ]
    assert "LVM header but no data" in rep.files[0].problems[0]
    capsys.readouterr()
    assert main(["bench", "ingest", str(folder), "--db", str(tmp_path / "t.db")]) == 2
    err = capsys.readouterr().err
    assert "rejected" in err and "LVM header but no data" in err and "Traceback" not in err
    with Store(tmp_path / "t.db", create=False) as st:
        assert list(st.tests()["test_id"]) == ["b_good"]


# --- NI's TDMS files from npTDMS's test data ---------------------------------------------------------------
def _nptdms_data() -> Path | None:
    spec = importlib.util.find_spec("nptdms")
    d = Path(spec.origin).parent / "test" / "data" if spec and spec.origin else None
    return d if d is not None and any(d.glob("*.tdms")) else None


NPTDMS_DATA = _nptdms_data()


@pytest.mark.skipif(
    NPTDMS_DATA is None,
    reason="the installed npTDMS has no nptdms/test/data/*.tdms (its wheel ships them; a build without its "
    "tests does not)",
)
def test_inspect_reads_every_nptdms_test_file_as_nptdms_does():
    from nptdms import TdmsFile

    files = sorted(NPTDMS_DATA.glob("*.tdms"))
    assert len(files) >= 4  # Digital_Input, big_endian, raw1 (DAQmx raw), raw_timestamps in npTDMS 1.14
    for f in files:
        info = inspect_file(f)
        tdms = TdmsFile.read(f)
        theirs = [(g.name, ch) for g in tdms.groups() for ch in g.channels()]
        assert len(info.channels) == len(theirs), f
        for c, (g, ch) in zip(info.channels, theirs):
            values = ch[:]
            assert (c.group, c.name, c.rows) == (g, ch.name, len(values)), f
            assert c.unit == (ch.properties.get("unit_string") or None)
            if values.dtype.kind == "f":
                np.testing.assert_array_equal(c.values, values)
            else:
                assert np.array_equal(c.values, values), f
        json.loads(json.dumps(info.to_dict(), allow_nan=False))
    raw1 = inspect_file(NPTDMS_DATA / "raw1.tdms")
    assert [c.unit for c in raw1.channels] == ["Volts"] * 7 and {c.samples for c in raw1.channels} == {2000}


def test_inspect_csv_files(tmp_path, srmd_dir):
    tidy = write_force(tmp_path / "t.csv", "csv")
    info = inspect_file(tidy)
    assert [(c.name, c.unit, c.kind) for c in info.channels] == [
        ("time_s", "s", "numeric"),
        ("pressure_kPa", "kPa", "numeric"),
        ("force_N", "N", "numeric"),
        ("direction", None, "text"),
        ("repeat", None, "numeric"),
    ]
    assert info.header["material"] == "PDMS" and info.channels[1].samples == 28 and info.bench["ingestible"]
    assert info.channels[3].properties["distinct"] == ["load", "unload"]
    # a European export: ';' between fields, a decimal comma, an empty cell
    eu = tmp_path / "eu.csv"
    eu.write_text("Zeit (s);Druck (bar);Kraft (N)\n0;0,5;0,21\n1;1,0;\n", encoding="cp1252")
    info = inspect_file(eu)
    assert [(c.name, c.unit, c.samples) for c in info.channels] == [
        ("Zeit (s)", "s", 2),
        ("Druck (bar)", "bar", 2),
        ("Kraft (N)", "N", 1),
    ]
    assert info.channels[1].values.tolist() == [0.5, 1.0] and any("delimiter ';'" in n for n in info.notes)
    # a real SRMD tensile file: its metadata block is the header
    real = sorted(srmd_dir.glob("*.csv"))[0]
    info = inspect_file(real)
    assert info.format == "srmd-csv" and info.bench["as"] == "tensile material test"
    stress = info.channel("nominal_stress_Pa")
    assert stress.unit == "Pa" and stress.samples > 10


def test_decimal_comma_lvm_ingests_with_the_same_values(tmp_path):
    """LabVIEW on a German or Slovenian Windows writes "0,914018" (Decimal_Separator ','), as short.lvm."""
    frame = force_frame(seed=11)
    path = write_force(tmp_path / "t.lvm", "lvm", frame)
    lines = path.read_text().splitlines()
    x = lines.index(next(ln for ln in lines if ln.startswith("X_Value")))
    lines = [
        "Decimal_Separator\t," if ln.startswith("Decimal_Separator") else ln.replace(".", ",") if i > x else ln
        for i, ln in enumerate(lines)
    ]
    path.write_text("\n".join(lines) + "\n")
    assert "," in lines[x + 1] and "." not in lines[x + 1]
    _, (t,) = load_file(path)
    np.testing.assert_allclose(t.points["pressure_Pa"], frame["pressure_Pa"], rtol=1e-5)
    np.testing.assert_allclose(t.points["force_N"], frame["force_N"], rtol=1e-5, atol=1e-9)
