"""Atomic writes leave either the old file or the new one, never a half-written one."""

import os

import pandas as pd
import pytest

from hea_core.atomic import atomic_path, write_table, write_text
from hea_core.errors import InputError


def test_failed_write_keeps_old_file_and_no_temp(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(p) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert p.read_text() == "old"
    assert os.listdir(tmp_path) == ["a.txt"]


def test_success_replaces_with_mode_0644(tmp_path):
    p = write_text(tmp_path / "sub" / "b.txt", "new")
    assert p.read_text() == "new"
    assert (p.stat().st_mode & 0o777) == 0o644


@pytest.mark.parametrize("name", ["t.csv", "t.parquet"])
def test_table_round_trip(tmp_path, name):
    df = pd.DataFrame({"pressure_kPa": [50.0, 100.0], "force_N": [0.1, 0.2]})
    p = write_table(df, tmp_path / name)
    back = pd.read_csv(p) if name.endswith(".csv") else pd.read_parquet(p)
    pd.testing.assert_frame_equal(back, df)


def test_table_suffix_checked(tmp_path):
    with pytest.raises(InputError, match="csv or .parquet"):
        write_table(pd.DataFrame(), tmp_path / "t.xlsx")


def test_pipeline_tables_are_written_atomically(tmp_path):
    # Context.add_table used to call df.to_csv on the destination: a failure mid-write left half a table
    from hea.context import Context, Section

    class FailsMidWrite:
        def to_csv(self, path, index=False):
            with open(path, "w") as fh:
                fh.write("a,b\n1,")
            raise OSError("disk full")

    ctx = Context(cfg={}, out=tmp_path, db=tmp_path / "x.db", progress=lambda m: None)
    (tmp_path / "control").mkdir()
    (tmp_path / "control" / "t.csv").write_text("a,b\n1,2\n")
    sec = Section("s")
    with pytest.raises(OSError):
        ctx.add_table(sec, "control", "t", FailsMidWrite(), "caption")
    assert (tmp_path / "control" / "t.csv").read_text() == "a,b\n1,2\n"
    assert sorted(p.name for p in (tmp_path / "control").iterdir()) == ["t.csv"]
    ctx.add_table(sec, "control", "t", pd.DataFrame({"a": [3], "b": [4]}), "caption")
    assert pd.read_csv(tmp_path / "control" / "t.csv").to_dict("list") == {"a": [3], "b": [4]}
    assert sec.tables[-1] == {"caption": "caption", "csv": "control/t.csv"}


def test_figure_save_is_atomic_and_keeps_format(tmp_path, monkeypatch):
    from hea_core import plotting

    fig, ax = plotting.new_figure()
    ax.plot([0, 1])
    svg = plotting.save(fig, tmp_path / "f.svg")
    assert svg.read_text().lstrip().startswith("<?xml")
    fig, ax = plotting.new_figure()

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(fig, "savefig", boom)
    with pytest.raises(RuntimeError):
        plotting.save(fig, tmp_path / "g.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.svg"]
