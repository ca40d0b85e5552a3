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
    from hea_core.errors import OutputError

    with pytest.raises(OutputError, match="t.csv: cannot write: disk full"):  # the user's path, one line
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


# --- left-over temporary files and durability ----------------------------------------------------------------
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WRITER = """
import sys, time
from pathlib import Path
from hea_core.atomic import atomic_path
with atomic_path(Path(sys.argv[1])) as tmp:
    tmp.write_bytes(b"half" * 1000)
    print(tmp, flush=True)
    time.sleep(120)
"""
NEXT_RUN = "import sys; from hea_core.atomic import write_text; write_text(sys.argv[1], 'new')"


def _python(code, *args, **kw):
    import subprocess
    import sys

    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], env=env, **kw)


def _killed_writer(dest):
    """A writer killed with SIGKILL inside the atomic block: returns its left-over temporary file."""
    import signal
    import subprocess

    proc = _python(WRITER, dest, stdout=subprocess.PIPE, text=True)
    tmp = proc.stdout.readline().strip()
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    return tmp


def test_kill_9_mid_write_leaves_a_temp_file_that_the_next_run_removes(tmp_path):
    dest = tmp_path / "summary.json"
    tmp = _killed_writer(dest)
    # what the kill leaves: a hidden temporary file, and no destination
    assert os.path.basename(tmp).startswith(".summary.json.") and tmp.endswith(".tmp")
    assert sorted(os.listdir(tmp_path)) == [os.path.basename(tmp)]
    # the next run (a new process writing anything into that folder) cleans it up
    assert _python(NEXT_RUN, tmp_path / "other.txt").wait(timeout=60) == 0
    assert sorted(os.listdir(tmp_path)) == ["other.txt"]


def test_a_live_writers_temp_file_is_not_touched(tmp_path):
    import signal
    import subprocess

    from hea_core.atomic import clean_stale

    proc = _python(WRITER, tmp_path / "a.csv", stdout=subprocess.PIPE, text=True)
    try:
        tmp = proc.stdout.readline().strip()
        assert _python(NEXT_RUN, tmp_path / "b.txt").wait(timeout=60) == 0
        assert clean_stale(tmp_path) == []
        assert os.path.exists(tmp)  # its writer still runs: kept
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stdout.close()
    assert [str(p) for p in clean_stale(tmp_path)] == [tmp]
    assert sorted(os.listdir(tmp_path)) == ["b.txt"]


def test_stale_bound_and_foreign_names(tmp_path):
    from hea_core import atomic

    live = tmp_path / f".a.txt.{atomic._HOST}-{os.getpid()}.abcdefgh.tmp"  # this process: alive
    other_host = tmp_path / f".a.txt.000000-{os.getpid()}.abcdefgh.tmp"  # pid unknowable: age only
    old_style = tmp_path / ".a.txt.k2j4h5g6.tmp"  # mkstemp's name before pids: ours beside a.txt
    orphan_style = tmp_path / ".b.txt.k2j4h5g6.tmp"  # no b.txt: not ours to judge
    foreign = [tmp_path / ".cache.tmp", tmp_path / "notes.tmp", tmp_path / ".a.txt.swp"]
    for p in [live, other_host, old_style, orphan_style, tmp_path / "a.txt", *foreign]:
        p.write_text("x")
    now = os.path.getmtime(live)
    assert atomic.clean_stale(tmp_path, now=now + 10) == []
    later = now + atomic.STALE_AFTER_S + 1
    assert sorted(p.name for p in atomic.clean_stale(tmp_path, now=later)) == sorted(
        p.name for p in (live, other_host, old_style)
    )
    assert sorted(os.listdir(tmp_path)) == sorted(["a.txt", orphan_style.name] + [p.name for p in foreign])


def test_durable_writes_fsync_file_and_folder(tmp_path, monkeypatch):
    calls = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: calls.append(fd) or real(fd))
    write_text(tmp_path / "plain.txt", "a")
    assert calls == []
    write_text(tmp_path / "kept.txt", "b", durable=True)
    assert len(calls) == 2 and (tmp_path / "kept.txt").read_text() == "b"


def test_store_export_and_design_json_are_durable(tmp_path, monkeypatch):
    from actuator_design.designfile import write_design
    from actuator_design.geometry import Design
    from bench.store import Store

    calls = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: calls.append(fd) or real(fd))
    with Store(tmp_path / "s.db") as st:
        st.tests()
        calls.clear()
        st.export(tmp_path / "points.csv")
    assert len(calls) == 2
    calls.clear()
    write_design(tmp_path / "design.json", Design(), n_pressures=3)
    assert len(calls) == 2 and (tmp_path / "design.json").stat().st_size > 0
