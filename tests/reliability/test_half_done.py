"""Nothing half done: the pipeline checks its whole configuration before a stage writes, marks a run in
progress until it ends, and output places are checked before any work; FEM cache entries that are damaged
are computed again."""

from __future__ import annotations

import json
import os

import pytest

from hea import pipeline
from hea.cli import main
from hea.config import default_config, load_config
from hea_core.errors import InputError, OutputError
from hea_core.outpath import check_output


class Boom(Exception):
    pass


def fake_stages(monkeypatch, fail_at=None):
    """Stages that write one file each (the real ones take minutes); ``fail_at`` raises in that stage, as
    a kill would stop it."""
    ran = []

    def make(name):
        def run(ctx):
            if name == fail_at:
                raise Boom(name)
            (ctx.out / f"{name}.txt").write_text(name)
            ran.append(name)

        return type("M", (), {"run": staticmethod(run)})

    monkeypatch.setattr(pipeline, "STAGE_MODULES", {s: make(s) for s in pipeline.STAGES})
    monkeypatch.setattr(pipeline, "write_report", lambda ctx: (ctx.out / "index.html").write_text(_page(ctx)))
    return ran


def _page(ctx):
    from hea.report import write_report

    return write_report(ctx).read_text()


def test_an_interrupted_run_says_so_in_summary_and_page(tmp_path, monkeypatch):
    ran = fake_stages(monkeypatch, fail_at="control")
    with pytest.raises(Boom):
        pipeline.run_pipeline(default_config(), tmp_path, stages=("design", "control", "report"))
    s = json.loads((tmp_path / "summary.json").read_text())
    assert ran == ["design"]
    assert s["in_progress"]["done"] == ["design"] and s["in_progress"]["pid"] == os.getpid()
    assert "run" not in s  # no claim of a complete run
    assert "RUN IN PROGRESS" in (tmp_path / "index.html").read_text()


def test_a_finished_run_clears_the_mark(tmp_path, monkeypatch):
    fake_stages(monkeypatch)
    pipeline.run_pipeline(default_config(), tmp_path, stages=("design", "control", "report"))
    s = json.loads((tmp_path / "summary.json").read_text())
    assert "in_progress" not in s and s["run"]["stages_run"] == ["design", "control", "report"]
    assert "RUN IN PROGRESS" not in (tmp_path / "index.html").read_text()


def test_preflight_reports_every_problem_before_any_stage(tmp_path, monkeypatch):
    ran = fake_stages(monkeypatch)
    cfg = default_config()
    cfg["design"]["materials"] = ["PDMS", "Unobtainium"]
    cfg["bench"]["data"] = [str(tmp_path / "none*.csv")]
    cfg["camera"]["calibration"] = str(tmp_path / "cam.json")
    out = tmp_path / "out"
    with pytest.raises(InputError) as e:
        pipeline.run_pipeline(cfg, out)
    msg = str(e.value)
    assert "Unobtainium" in msg and "none*.csv" in msg and "cam.json" in msg
    assert ran == [] and not out.exists()


def test_a_config_with_many_problems_names_them_all(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text("[design]\nturns = [0, 1000000000, 1]\nfem_mesh = 'huge'\n[loop]\nfps = 1e9\nenabled = 1\n")
    with pytest.raises(InputError) as e:
        load_config(p)
    msg = str(e.value)
    for key in ("[design].turns", "[design].fem_mesh", "[loop].fps", "[loop].enabled", "3 more problems"):
        assert key in msg


def test_a_utf16_config_is_one_line(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text("[design]\nrule = 'paper'\n", encoding="utf-16")
    assert main(["pipeline", "--config", str(p), "--out", str(tmp_path / "o")]) == 2
    assert "not UTF-8" in capsys.readouterr().err


@pytest.mark.parametrize("stages", ["", ",", " "])
def test_no_stage_is_refused(stages, capsys, tmp_path):
    assert main(["pipeline", "--stages", stages, "--out", str(tmp_path)]) == 2
    assert "--stages" in capsys.readouterr().err


def test_output_places(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(OutputError, match="not a folder"):
        check_output(f, folder=True)
    with pytest.raises(OutputError, match="is a folder"):
        check_output(tmp_path, folder=False)
    with pytest.raises(OutputError, match="is a file, so no folder"):
        check_output(f / "sub" / "x.csv")
    with pytest.raises(OutputError, match="free"):
        check_output(tmp_path / "x.csv", need_bytes=1 << 62)
    assert check_output(tmp_path / "new" / "deeper", folder=True) == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # checked, nothing created


def test_a_write_that_fails_names_the_users_path_not_the_temporary_file(tmp_path, monkeypatch):
    from hea_core import atomic

    def full(src, dst):  # as os.replace fails on a full disk: naming the temporary file
        raise OSError(28, "No space left on device", str(src))

    monkeypatch.setattr(atomic.os, "replace", full)
    with pytest.raises(OutputError) as e:
        atomic.write_text(tmp_path / "x.csv", "a,b\n")
    assert str(e.value).startswith(str(tmp_path / "x.csv")) and "disk is full" in str(e.value)
    assert ".tmp" not in str(e.value) and list(tmp_path.iterdir()) == []


def test_a_read_only_file_system_is_refused_before_work(tmp_path, monkeypatch, capsys):
    import errno

    from hea_core import outpath

    def read_only(*a, **k):  # what creating the probe file meets on a read-only mount (EROFS)
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(outpath.os, "open", read_only)
    with pytest.raises(OutputError, match="read-only file system"):
        check_output(tmp_path / "x.csv")
    rc = main(["design", "sweep", "--turns", "0,240", "--materials", "PDMS", "--out", str(tmp_path / "sw.csv")])
    err = capsys.readouterr().err
    assert rc == 2 and "--out" in err and "read-only" in err and len(err.strip().splitlines()) == 1


def test_a_damaged_fem_cache_entry_is_computed_again(tmp_path, monkeypatch):
    from actuator_design.fem import simulate, sweep
    from actuator_design.geometry import Design

    calls = []

    class Result:
        def to_dict(self):
            return {"complete": True, "points": [], "stopped_at_kPa": None}

    def fake(design, pressures, **kw):
        calls.append(design.fiber_turns)
        return Result()

    monkeypatch.setattr(simulate, "simulate", fake)
    task = sweep.make_task(Design(fiber_turns=240), [0.0, 1e5], "tiny")
    key = sweep.task_key(task)
    entry = tmp_path / f"{key}.json"
    for damaged in ('{"complete": tr', "", "[1, 2]", json.dumps({"task_key": "another"})):
        entry.write_text(damaged)
        docs = sweep.run([task], cache_dir=tmp_path, progress=False)
        assert docs[0]["task_key"] == key and json.loads(entry.read_text())["task_key"] == key
    assert len(calls) == 4
    sweep.run([task], cache_dir=tmp_path, progress=False)  # a sound entry is read, not computed
    assert len(calls) == 4
