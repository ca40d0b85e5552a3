"""Rig runs in the bench store: a ``rig_runs`` record per run, and force/bending tests as bench tests.

A run's record is inserted at its start with ``status = 'aborted'`` and changed only by the run's last
transaction (``complete``, with the bench test it ingested, or ``fault: <message>``), so a host killed at
any moment leaves the run marked aborted and the store consistent (each write is one SQLite transaction;
the bench test is one ingest, :meth:`bench.store.Store.ingest`).

The bench file is the lab's CSV with its metadata header (:func:`bench.writers.write_csv`): the steps'
read windows at 10 Hz, ``pressure_kPa`` and ``force_N`` (force test) or ``tip_dx_mm``/``tip_dy_mm``
(bending test, the tip's move from the straight tube's tip (L, 0)), with the provenance (rig, firmware
version, configuration, git revision) in the header, where ``hea bench`` keeps it (``meta_json``).
"""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from bench.store import Store
from bench.writers import write_csv

_SCHEMA = """CREATE TABLE IF NOT EXISTS rig_runs(
    run_id TEXT PRIMARY KEY, experiment TEXT NOT NULL, started_at TEXT NOT NULL, ended_at TEXT,
    status TEXT NOT NULL, port TEXT, firmware TEXT, out_dir TEXT, config_json TEXT NOT NULL,
    git_revision TEXT, pid INTEGER, n_samples INTEGER, test_id TEXT, metrics_json TEXT)"""


def git_revision() -> str | None:
    """The checkout's commit (with ``+dirty`` when it has changes), or None outside a git checkout."""
    root = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return rev + ("+dirty" if dirty else "")


def _connect(db) -> sqlite3.Connection:
    Store(db).tests()  # the bench schema first: the file is a bench store
    con = sqlite3.connect(str(db), timeout=60, isolation_level=None)
    con.execute("PRAGMA busy_timeout = 60000")
    con.execute(_SCHEMA)
    return con


def begin_run(db, run_id: str, experiment: str, port: str, out_dir, config: dict) -> None:
    con = _connect(db)
    try:
        con.execute(
            "INSERT INTO rig_runs(run_id, experiment, started_at, status, port, out_dir, config_json, "
            "git_revision, pid) VALUES (?,?,?,?,?,?,?,?,?)",
            (
                run_id,
                experiment,
                datetime.now(UTC).isoformat(timespec="seconds"),
                "aborted",
                port,
                str(out_dir),
                json.dumps(config, sort_keys=True, default=str),
                git_revision(),
                os.getpid(),
            ),
        )
    finally:
        con.close()


def finish_run(db, run_id: str, status: str, firmware: str | None, n_samples: int, metrics: dict, test_id=None):
    con = _connect(db)
    try:
        con.execute(
            "UPDATE rig_runs SET status=?, ended_at=?, firmware=?, n_samples=?, metrics_json=?, test_id=? "
            "WHERE run_id=?",
            (
                status,
                datetime.now(UTC).isoformat(timespec="seconds"),
                firmware,
                n_samples,
                json.dumps(metrics, sort_keys=True, default=str),
                test_id,
                run_id,
            ),
        )
    finally:
        con.close()


def runs(db) -> pd.DataFrame:
    con = _connect(db)
    try:
        return pd.read_sql_query("SELECT * FROM rig_runs ORDER BY started_at", con)
    finally:
        con.close()


def ingest_test(db, path: Path, frame: pd.DataFrame, meta: dict) -> str:
    """Write the bench file and ingest it (one transaction); returns the test id."""
    write_csv(path, frame, meta)
    rep = Store(db).ingest([path], raise_on_error=True)
    return rep.ingested[0].test_ids[0]
