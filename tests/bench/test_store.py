"""The SQLite store: de-duplication, WAL, concurrent writers, kill -9 mid-ingest, exports."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from bench.protocol import step_sequence
from bench.store import Store
from bench.writers import with_units, write_csv
from hea.cli import main

from .conftest import STEPS_BAR, force_frame, write_force

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_duplicate_ingest_is_a_no_op(tmp_path):
    path = write_force(tmp_path / "a.csv", "csv")
    with Store(tmp_path / "s.db") as st:
        r1 = st.ingest([path])
        assert [f.status for f in r1.files] == ["ingested"] and r1.files[0].n_points == 28
        n = len(st.points())
        r2 = st.ingest([path])
        assert [f.status for f in r2.files] == ["duplicate"]
        assert "already in the store" in r2.files[0].problems[0]
        assert len(st.points()) == n and len(st.sources()) == 1
        # the same bytes under another name are still the same file
        copy = tmp_path / "copy.csv"
        copy.write_bytes(path.read_bytes())
        assert st.ingest([copy]).files[0].status == "duplicate"


def test_wal_and_schema(tmp_path):
    with Store(tmp_path / "s.db") as st:
        st.ingest([write_force(tmp_path / "a.lvm", "lvm")])
    con = sqlite3.connect(tmp_path / "s.db")
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"samples", "tests", "points", "sources", "material_points"} <= tables
    sample = con.execute("SELECT * FROM samples").fetchone()
    assert sample == ("PDMS-240", "PDMS", 240, 0.17, 0.008, 0.005)


def test_same_test_id_from_another_file_is_rejected(tmp_path):
    a = write_force(tmp_path / "a.csv", "csv")
    b = write_force(
        tmp_path / "b.csv",
        "csv",
        force_frame(seed=9),
        meta={"material": "PDMS", "fiber_turns": 240, "steps": STEPS_BAR, "test_id": "a"},
    )
    with Store(tmp_path / "s.db") as st:
        st.ingest([a])
        rep = st.ingest([b])
        assert rep.files[0].status == "rejected"
        assert "test_id 'a' is already in the store from" in rep.files[0].problems[0]
        c = write_force(
            tmp_path / "c.csv",
            "csv",
            force_frame(seed=10),
            meta={"material": "NR", "fiber_turns": 240, "steps": STEPS_BAR, "sample_id": "PDMS-240"},
        )
        rep = st.ingest([c])
        assert "sample 'PDMS-240' is stored with material='PDMS', this file says 'NR'" in rep.files[0].problems[0]
        assert len(st.tests()) == 1


def test_queries_and_exports_round_trip(tmp_path):
    db = tmp_path / "s.db"
    with Store(db) as st:
        st.ingest(
            [
                write_force(tmp_path / f"t{i}.{fmt}", fmt, force_frame(seed=i))
                for i, fmt in enumerate(["csv", "lvm", "tdms"])
            ]
        )
        tests = st.tests()
        assert list(tests["test_id"]) == ["t0", "t1", "t2"] and set(tests["format"]) == {"csv", "lvm", "tdms"}
        pts = st.points(test_id="t1")
        assert len(pts) == 28 and (pts["material"] == "PDMS").all()
        assert len(st.points(material="PDMS")) == 84 and len(st.points(material="NR")) == 0
        all_pts = st.points()
    assert main(["bench", "export", "--db", str(db), "--format", "parquet", "--out", str(tmp_path / "p.parquet")]) == 0
    assert main(["bench", "export", "--db", str(db), "--format", "csv", "--out", str(tmp_path / "p.csv")]) == 0
    pq = pd.read_parquet(tmp_path / "p.parquet")
    cs = pd.read_csv(tmp_path / "p.csv")
    pd.testing.assert_frame_equal(pq, all_pts)
    np.testing.assert_allclose(cs["force_N"], all_pts["force_N"])


def test_cli_list_show_json(tmp_path, capsys):
    db = tmp_path / "s.db"
    main(["bench", "ingest", str(write_force(tmp_path / "a.csv", "csv")), "--db", str(db)])
    capsys.readouterr()
    assert main(["bench", "list", "--db", str(db), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["tests"][0]["test_id"] == "a" and doc["tests"][0]["n_points"] == 28
    assert main(["bench", "show", "a", "--db", str(db), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["summary"]["n_repeats"] == 2 and doc["test"]["material"] == "PDMS"
    top = [s for s in doc["steps"] if s["direction"] == "load" and s["step"] == 3][0]
    # force_frame: F = 0.4 N/bar * 2 bar at the top step, noise 5 mN
    assert top["mean"] == pytest.approx(0.8, abs=0.01) and top["n"] == 2
    assert main(["bench", "show", "nope", "--db", str(db)]) == 2
    assert "no test 'nope'" in capsys.readouterr().err


def _big_csv(path, n_repeats, seed=0):
    """A long (synthetic) force log: many repeats of the 4-step pattern, 5 samples a plateau."""
    df = step_sequence(0.5e5, 2.0e5, 0.5e5, repeats=n_repeats, samples_per_step=5)
    rng = np.random.default_rng(seed)
    df["pressure_Pa"] = df["nominal_Pa"]
    df["force_N"] = 0.4 * df["nominal_Pa"] / 1e5 + rng.normal(0, 0.003, len(df))
    out = with_units(df[["time_s", "pressure_Pa", "force_N", "direction", "repeat"]], {"pressure": "bar"})
    return write_csv(path, out, {"material": "PDMS", "fiber_turns": 240, "steps": STEPS_BAR, "synthetic": True})


def test_two_processes_ingest_at_once(tmp_path):
    db = tmp_path / "s.db"
    files = [_big_csv(tmp_path / f"w{i}.csv", 400, seed=i) for i in range(4)]
    cmd = [sys.executable, "-m", "hea", "bench", "ingest", "--db", str(db), "--json"]
    # each process takes two distinct files, and both also race for the same shared one
    shared = write_force(tmp_path / "shared.csv", "csv")
    procs = [
        subprocess.Popen(
            cmd + [str(files[0]), str(shared), str(files[1])],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=_env(),
            cwd=tmp_path,
        ),
        subprocess.Popen(
            cmd + [str(files[2]), str(shared), str(files[3])],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=_env(),
            cwd=tmp_path,
        ),
    ]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1] for o in outs]
    reports = [json.loads(o[0]) for o in outs]
    statuses = sorted(f["status"] for r in reports for f in r["files"] if f["path"].endswith("shared.csv"))
    assert statuses == ["duplicate", "ingested"]
    with Store(db) as st:
        assert len(st.sources()) == 5 and st.integrity() == "ok"
        assert len(st.points()) == 4 * 400 * 7 * 5 + 28


def test_kill_9_mid_ingest_leaves_an_intact_store(tmp_path):
    db = tmp_path / "s.db"
    small = write_force(tmp_path / "small.csv", "csv")
    with Store(db) as st:
        st.ingest([small])
    big = _big_csv(tmp_path / "big.csv", 1200)  # 42,000 points: the insert lasts long enough to interrupt
    proc = subprocess.Popen(
        [sys.executable, "-m", "hea", "bench", "ingest", "--db", str(db), str(big)],
        env=_env(),
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    probe = sqlite3.connect(db, timeout=0, isolation_level=None)
    killed_mid_write = False
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            probe.execute("BEGIN IMMEDIATE")
            probe.execute("ROLLBACK")
        except sqlite3.OperationalError:  # "database is locked": the ingest holds its write transaction
            os.kill(proc.pid, signal.SIGKILL)
            killed_mid_write = True
            break
        time.sleep(0.005)
    proc.wait(timeout=30)
    probe.close()
    assert killed_mid_write, "the ingest finished before it could be interrupted"
    assert proc.returncode == -signal.SIGKILL
    with Store(db) as st:
        assert st.integrity() == "ok"
        assert list(st.tests()["test_id"]) == ["small"] and len(st.points()) == 28
        assert len(st.sources()) == 1
        # nothing of the killed ingest remains: the same file now ingests whole
        rep = st.ingest([big])
        assert rep.files[0].status == "ingested" and len(st.points(test_id="big")) == 42000
