"""The store's schema version: SQLite's user_version read on open, old stores migrated, other files refused
unchanged.

The old store is made with the old code's schema: the DDL of ``bench/store.py`` at commit 2032f3d (the
store's first version: no ``fit_cache``, no ``tests.contact_angle_rad`` / ``true_mu_Pa``, version 1 kept
only in ``meta``), filled as that code filled it.
"""

from __future__ import annotations

import hashlib
import sqlite3

import pytest

from bench.store import APPLICATION_ID, SCHEMA_VERSION, Store, check_store_file
from hea.cli import main
from hea_core.errors import InputError
from hea_core.paths import data_path

#: bench/store.py at 2032f3d, _SCHEMA, verbatim
OLD_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS sources(
    source_id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE, format TEXT NOT NULL,
    ingested_at TEXT NOT NULL, n_tests INTEGER NOT NULL, n_points INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS samples(
    sample_id TEXT PRIMARY KEY, material TEXT NOT NULL, fiber_turns INTEGER,
    length_m REAL, r_out_m REAL, r_in_m REAL);
CREATE TABLE IF NOT EXISTS tests(
    test_id TEXT PRIMARY KEY, source_id INTEGER NOT NULL REFERENCES sources(source_id),
    sample_id TEXT REFERENCES samples(sample_id), kind TEXT NOT NULL, material TEXT NOT NULL,
    fiber_turns INTEGER, date TEXT, operator TEXT, instrument TEXT, synthetic INTEGER NOT NULL,
    generator TEXT, seed INTEGER, load_cell_noise_N REAL, load_cell_capacity_N REAL,
    step_start_Pa REAL, step_stop_Pa REAL, step_Pa REAL, meta_json TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS points(
    test_id TEXT NOT NULL REFERENCES tests(test_id), seq INTEGER NOT NULL, row INTEGER NOT NULL,
    pressure_Pa REAL NOT NULL, step INTEGER NOT NULL, nominal_Pa REAL NOT NULL, direction TEXT NOT NULL,
    repeat INTEGER NOT NULL, force_N REAL, angle_rad REAL, tip_x_m REAL, tip_y_m REAL, time_s REAL,
    PRIMARY KEY(test_id, seq));
CREATE TABLE IF NOT EXISTS material_points(
    test_id TEXT NOT NULL REFERENCES tests(test_id), seq INTEGER NOT NULL, row INTEGER NOT NULL,
    time_s REAL, strain REAL NOT NULL, stress_Pa REAL NOT NULL, PRIMARY KEY(test_id, seq));
"""


def old_store(path):
    """A version-1 store as the first store code wrote it: one force test of two points."""
    con = sqlite3.connect(path)
    con.executescript(OLD_SCHEMA)
    con.execute("PRAGMA journal_mode = WAL")
    con.execute("INSERT OR IGNORE INTO meta VALUES ('schema_version', '1')")
    con.execute("INSERT INTO sources VALUES (1, 'old.csv', 'abc', 'csv', '2026-12-10T10:00:00', 1, 2)")
    con.execute("INSERT INTO samples VALUES ('S1', 'PDMS', 240, 0.17, 0.008, 0.005)")
    con.execute(
        "INSERT INTO tests VALUES ('OLD-1', 1, 'S1', 'force', 'PDMS', 240, NULL, NULL, NULL, 1, 'gen', 0, "
        "0.01, 10.0, 50000.0, 100000.0, 50000.0, '{}')"
    )
    for seq, (p, f) in enumerate([(5e4, 0.5), (1e5, 1.1)]):
        con.execute(
            "INSERT INTO points VALUES ('OLD-1', ?, ?, ?, ?, ?, 'up', 0, ?, NULL, NULL, NULL, NULL)",
            (seq, seq + 2, p, seq, p, f),
        )
    con.commit()
    con.close()
    return path


def _pragma(path, name):
    con = sqlite3.connect(path)
    try:
        return con.execute(f"PRAGMA {name}").fetchone()[0]
    finally:
        con.close()


def test_an_old_store_is_migrated_and_keeps_its_data(tmp_path):
    db = old_store(tmp_path / "old.db")
    assert _pragma(db, "user_version") == 0
    check_store_file(db)  # a bench store: accepted, and left as it is by the check
    assert _pragma(db, "user_version") == 0
    with Store(db) as st:
        assert list(st.tests()["test_id"]) == ["OLD-1"]
        assert list(st.points()["force_N"]) == [0.5, 1.1]
        # the columns version 1 added late, now present: a new file's test row goes in beside the old one
        rep = st.ingest([data_path("bench", "bending_PDMS.lvm")])
        assert [f.status for f in rep.files] == ["ingested"]
        assert len(st.tests()) == 1 + len(rep.files[0].test_ids)
    assert _pragma(db, "user_version") == SCHEMA_VERSION == 2
    assert _pragma(db, "application_id") == APPLICATION_ID
    con = sqlite3.connect(db)
    cols = {r[1] for r in con.execute("PRAGMA table_info(tests)")}
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    version = con.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0]
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    con.close()
    assert {"contact_angle_rad", "true_mu_Pa"} <= cols and "fit_cache" in tables and version == "2"


def test_a_new_store_carries_its_version(tmp_path):
    db = tmp_path / "new.db"
    with Store(db) as st:
        st.ingest([data_path("bench", "bending_PDMS.lvm")])
    assert _pragma(db, "user_version") == SCHEMA_VERSION
    assert _pragma(db, "application_id") == APPLICATION_ID


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_another_applications_database_is_refused_unchanged(tmp_path, capsys):
    db = tmp_path / "other.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE users(id INTEGER, name TEXT)")
    con.execute("INSERT INTO users VALUES (1, 'a')")
    con.commit()
    con.close()
    before = _sha(db)
    rc = main(["bench", "ingest", str(data_path("bench", "bending_PDMS.lvm")), "--db", str(db)])
    err = capsys.readouterr().err
    assert rc == 2 and "not a bench store" in err and str(db) in err and len(err.strip().splitlines()) == 1
    assert _sha(db) == before and sorted(p.name for p in tmp_path.iterdir()) == ["other.db"]  # no -wal either
    with pytest.raises(InputError, match="another application"):
        check_store_file(db)


def test_a_newer_store_is_refused(tmp_path):
    db = tmp_path / "future.db"
    with Store(db) as st:
        st.ingest([data_path("bench", "bending_PDMS.lvm")])
    con = sqlite3.connect(db)
    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    con.commit()
    con.close()
    for fn in (check_store_file, Store):
        with pytest.raises(InputError, match="newer hea-toolkit"):
            fn(db)
