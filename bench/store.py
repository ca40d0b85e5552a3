"""The bench store: an SQLite database of samples, tests and points (default file ``hea.db``).

Guarantees, each tested:

- one transaction per ingested file (``BEGIN IMMEDIATE`` ... ``COMMIT``): a file with any problem, or
  a process killed mid-ingest, changes nothing; ``PRAGMA integrity_check`` stays ``ok`` (SQLite's
  rollback of an uncommitted WAL transaction on the next open);
- the source's sha256 is kept (unique): of the data file, or of the data file and its sidecar together
  (``bench.validate.source_key``), so ingesting the same bytes with the same metadata again changes nothing
  and says so, also when two processes race to ingest the same file (the check runs inside the write
  transaction), while the same data with another sidecar (another material or test id) is a new source;
- a new store's file is created with the first file stored: an ingest whose every file is rejected leaves
  no database behind, and the read-only commands (``Store(path, create=False)``) never create one;
- WAL journal and a busy timeout, so two processes ingesting at once both succeed (writers queue).

Schema (SI units in the column names)::

    sources(source_id, path, sha256 UNIQUE, format, ingested_at, n_tests, n_points)
    samples(sample_id PK, material, fiber_turns, length_m, r_out_m, r_in_m)
    tests(test_id PK, source_id, sample_id, kind, material, fiber_turns, date, operator, instrument,
          synthetic, generator, seed, load_cell_noise_N, load_cell_capacity_N,
          step_start_Pa, step_stop_Pa, step_Pa, contact_angle_rad, true_mu_Pa, meta_json)
    points(test_id, seq, row, pressure_Pa, step, nominal_Pa, direction, repeat,
           force_N, angle_rad, tip_x_m, tip_y_m, time_s)
    material_points(test_id, seq, row, time_s, strain, stress_Pa)     # tensile tests (kind 'tensile')
    fit_cache(key, fingerprint, result_json)    # bench.fit results, valid while the fingerprint matches
"""

from __future__ import annotations

import json
import sqlite3
import time
import warnings
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pandas as pd

from hea_core.errors import HEAWarning, InputError, Problem, StoreError, ValidationError

#: the store's schema, kept in SQLite's own ``PRAGMA user_version`` (and in ``meta.schema_version`` for a
#: person reading the file). 1: the tables above, written before the version went into ``user_version``
#: (the file reads 0 there, and its first stores lack ``fit_cache``, ``material_points`` and two columns of
#: ``tests``); 2: the same tables, ``user_version`` and ``application_id`` set. :data:`MIGRATIONS` takes a
#: store from each version to the next, in the transaction that opens it.
SCHEMA_VERSION = 2
#: ``PRAGMA application_id`` of a bench store ("HEAb"): another application's SQLite file is told apart
APPLICATION_ID = 0x48454162
BUSY_TIMEOUT_S = 60.0

_SCHEMA = """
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
    step_start_Pa REAL, step_stop_Pa REAL, step_Pa REAL, contact_angle_rad REAL, true_mu_Pa REAL,
    meta_json TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS points(
    test_id TEXT NOT NULL REFERENCES tests(test_id), seq INTEGER NOT NULL, row INTEGER NOT NULL,
    pressure_Pa REAL NOT NULL, step INTEGER NOT NULL, nominal_Pa REAL NOT NULL, direction TEXT NOT NULL,
    repeat INTEGER NOT NULL, force_N REAL, angle_rad REAL, tip_x_m REAL, tip_y_m REAL, time_s REAL,
    PRIMARY KEY(test_id, seq));
CREATE TABLE IF NOT EXISTS fit_cache(key TEXT PRIMARY KEY, fingerprint TEXT NOT NULL, result_json TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS material_points(
    test_id TEXT NOT NULL REFERENCES tests(test_id), seq INTEGER NOT NULL, row INTEGER NOT NULL,
    time_s REAL, strain REAL NOT NULL, stress_Pa REAL NOT NULL, PRIMARY KEY(test_id, seq));
"""

_TEST_COLS = (
    "test_id",
    "source_id",
    "sample_id",
    "kind",
    "material",
    "fiber_turns",
    "date",
    "operator",
    "instrument",
    "synthetic",
    "generator",
    "seed",
    "load_cell_noise_N",
    "load_cell_capacity_N",
    "step_start_Pa",
    "step_stop_Pa",
    "step_Pa",
    "contact_angle_rad",
    "true_mu_Pa",
    "meta_json",
)
#: columns version 1 added to ``tests`` after its first stores
_LATE_TEST_COLS = {"contact_angle_rad": "REAL", "true_mu_Pa": "REAL"}

_POINT_COLS = (
    "test_id",
    "seq",
    "row",
    "pressure_Pa",
    "step",
    "nominal_Pa",
    "direction",
    "repeat",
    "force_N",
    "angle_rad",
    "tip_x_m",
    "tip_y_m",
    "time_s",
)


@dataclass
class FileResult:
    """What ingest did with one file: ``status`` is ``ingested``, ``duplicate``, ``rejected`` or
    ``skipped`` (a sidecar listed beside its data file)."""

    path: str
    status: str
    sha256: str = ""
    test_ids: list[str] = field(default_factory=list)
    n_points: int = 0
    problems: list[str] = field(default_factory=list)
    #: what was assumed rather than read (defaults, an inferred step pattern)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return dict(
            path=self.path,
            status=self.status,
            sha256=self.sha256,
            test_ids=self.test_ids,
            n_points=self.n_points,
            problems=self.problems,
            warnings=self.warnings,
        )


@dataclass
class IngestReport:
    """Per-file results of :meth:`Store.ingest`."""

    files: list[FileResult]

    @property
    def ingested(self) -> list[FileResult]:
        return [f for f in self.files if f.status == "ingested"]

    @property
    def duplicates(self) -> list[FileResult]:
        return [f for f in self.files if f.status == "duplicate"]

    @property
    def rejected(self) -> list[FileResult]:
        return [f for f in self.files if f.status == "rejected"]

    def to_dict(self) -> dict:
        return {
            "files": [f.to_dict() for f in self.files],
            "ingested": len(self.ingested),
            "duplicates": len(self.duplicates),
            "rejected": len(self.rejected),
        }


def _create_tables(con: sqlite3.Connection) -> None:
    """Every table of :data:`_SCHEMA` that is missing (CREATE ... IF NOT EXISTS), in the open transaction."""
    # statement by statement: executescript would commit outside the caller's transaction
    for stmt in _SCHEMA.split(";"):
        if stmt.strip():
            con.execute(stmt)


def _migrate_1_to_2(con: sqlite3.Connection) -> None:
    """Version 1 -> 2: the tables and columns version 1 added late (``fit_cache``, ``material_points``,
    ``tests.contact_angle_rad``, ``tests.true_mu_Pa``) where they lack; the version itself moves into
    ``user_version`` (the caller sets it)."""
    _create_tables(con)
    have = {r[1] for r in con.execute("PRAGMA table_info(tests)")}
    for col, kind in _LATE_TEST_COLS.items():
        if col not in have:
            con.execute(f"ALTER TABLE tests ADD COLUMN {col} {kind}")


#: ``{version: step to version + 1}``, each run inside the transaction that opens the store
MIGRATIONS = {1: _migrate_1_to_2}


def store_version(con: sqlite3.Connection, path) -> int | None:
    """The schema version of the database open in ``con``: None for a file with no tables (a new store),
    else its version; :class:`InputError` (naming ``path``) for another application's database or a store
    newer than this toolkit reads. Reads only."""
    have = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    user_version = con.execute("PRAGMA user_version").fetchone()[0]
    app_id = con.execute("PRAGMA application_id").fetchone()[0]
    if not have and user_version == 0 and app_id == 0:
        return None
    if app_id == APPLICATION_ID and user_version > SCHEMA_VERSION:
        raise InputError(
            f"a bench store of schema version {user_version}, written by a newer hea-toolkit; this one reads "
            f"versions up to {SCHEMA_VERSION} (update hea-toolkit)",
            file=path,
        )
    if app_id == APPLICATION_ID and user_version >= 2:
        return user_version
    # before user_version: a store is told by its tables and the version in its meta table
    row = None
    if {"meta", "sources", "tests"} <= have:
        row = con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    if app_id != 0 or user_version != 0 or row is None or row[0] != "1":
        tables = ", ".join(sorted(have)[:6]) + (", ..." if len(have) > 6 else "")
        raise InputError(
            f"not a bench store: another application's SQLite database (tables {tables}), left unchanged; "
            "give the --db that `hea bench ingest` wrote, or a new file name",
            file=path,
        )
    return 1


def check_store_file(path) -> None:
    """Refuse, before any work and without changing it, a ``--db`` that is not a bench store or absent: a
    folder, another file, another application's database, a newer store (:class:`InputError`)."""
    path = Path(path)
    if not path.exists():
        return
    if path.is_dir():
        raise InputError("the store path is a folder, expected a database file", file=path)
    try:
        con = sqlite3.connect(path.absolute().as_uri() + "?mode=ro", uri=True, timeout=BUSY_TIMEOUT_S)
        try:
            store_version(con, path)
        finally:
            con.close()
    except sqlite3.DatabaseError as exc:
        raise InputError(f"not a bench store ({exc}); give the --db that `hea bench ingest` wrote", file=path) from None


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


class Store:
    """The bench database at ``path``.

    ``create=True`` (default): a new file is created with its schema on first use, which for an ingest
    is its first stored file, so an ingest whose every file is rejected leaves no database behind.
    ``create=False`` (the read-only commands): the store must exist; a missing file (``--db typo.db``) is an
    :class:`InputError` naming it, and nothing is created.
    """

    def __init__(self, path="hea.db", create: bool = True):
        self.path = Path(path)
        self._conn: sqlite3.Connection | None = None
        if self.path.exists() and self.path.is_dir():
            raise InputError("the store path is a folder, expected a database file", file=self.path)
        if not create and not self.path.is_file():
            raise InputError(
                "no bench store here (the file does not exist); check --db, or create one with "
                f"`hea bench ingest FILES --db {self.path}`",
                file=self.path,
            )
        self._create = create
        if self.path.exists():
            self._connect()

    @property
    def _con(self) -> sqlite3.Connection:
        # a new store's file appears when it is first used, not when the object is made
        if self._conn is None:
            self._connect()
        return self._conn

    def _connect(self) -> None:
        deadline = time.monotonic() + BUSY_TIMEOUT_S
        while True:
            try:
                mode = self._open()
                break
            except sqlite3.OperationalError as exc:
                # two processes creating the same new file race for the WAL switch and the schema; SQLite
                # may answer "locked" at once there instead of waiting, so wait here
                if ("locked" in str(exc) or "busy" in str(exc)) and time.monotonic() < deadline:
                    if self._conn is not None:
                        self._conn.close()
                        self._conn = None
                    time.sleep(0.05)
                    continue
                self._drop()
                raise StoreError(f"{self.path}: cannot open the bench store: {exc}") from None
            except sqlite3.DatabaseError as exc:
                self._drop()
                if "not a database" in str(exc):
                    # a user's --db naming some other file: bad input, said as such
                    raise InputError(
                        f"not a bench store ({exc}); give the --db that `hea bench ingest` wrote", file=self.path
                    ) from None
                raise StoreError(f"{self.path}: cannot open the bench store: {exc}") from None
        if mode.lower() != "wal":
            self._drop()
            raise StoreError(f"{self.path}: SQLite refused WAL mode (got {mode})")

    def _drop(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _open(self) -> str:
        if self._create:
            con = sqlite3.connect(self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        else:
            # mode=rw: never create the file (it may have gone since __init__ looked)
            uri = self.path.absolute().as_uri() + "?mode=rw"
            con = sqlite3.connect(uri, uri=True, timeout=BUSY_TIMEOUT_S, isolation_level=None)
        self._conn = con
        con.execute(f"PRAGMA busy_timeout = {int(BUSY_TIMEOUT_S * 1000)}")
        # what the file is, before anything changes it (the WAL switch below rewrites its header): another
        # application's database is refused unchanged
        try:
            version = store_version(con, self.path)
        except InputError:
            con.close()
            self._conn = None
            raise
        if version is None and not self._create:
            con.close()
            self._conn = None
            raise InputError(
                "not a bench store (no sources/tests tables); give the --db that `hea bench ingest` wrote",
                file=self.path,
            )
        mode = con.execute("PRAGMA journal_mode = WAL").fetchone()[0]
        con.execute("PRAGMA foreign_keys = ON")
        con.execute("PRAGMA synchronous = NORMAL")
        if version != SCHEMA_VERSION:
            con.execute("BEGIN IMMEDIATE")
            try:
                # read again inside the write lock: another process may have created or migrated it meanwhile
                version = store_version(con, self.path)
                if version is None:
                    _create_tables(con)
                else:
                    for v in range(version, SCHEMA_VERSION):
                        MIGRATIONS[v](con)
                con.execute(f"PRAGMA application_id = {APPLICATION_ID}")
                con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
                con.execute("INSERT OR REPLACE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
                con.execute("COMMIT")
            except BaseException:
                con.execute("ROLLBACK")
                raise
        return mode

    @property
    def exists(self) -> bool:
        """Whether the store's file exists (a new store's file appears with its first stored file)."""
        return self._conn is not None or self.path.is_file()

    def close(self) -> None:
        self._drop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # --- ingest ----------------------------------------------------------------------------------
    def ingest(self, paths, raise_on_error: bool = False, source_names=None) -> IngestReport:
        """Validate and store each file in its own transaction.

        A file that fails validation is ``rejected`` (its problems in the report, nothing stored); with
        ``raise_on_error`` its :class:`ValidationError` is raised instead (after earlier files committed).
        ``source_names`` (``{path: name}``) records ``name`` as a file's source instead of its path, for a
        file that was copied before ingest (an upload's temporary copy: the user's file name is what
        identifies it, with the content's sha256 the store keeps anyway).
        """
        names = {Path(k): str(v) for k, v in (source_names or {}).items()}
        from bench.validate import load_file

        results = []
        for p in expand_paths(paths):
            if isinstance(p, FileResult):
                if raise_on_error and p.status == "rejected":
                    raise InputError(p.problems[0])
                results.append(p)
                continue
            try:
                if p.suffix.lower() == ".csv" and _is_srmd(p):
                    from bench.material_tests import load_srmd

                    raw_sha, tests, mtests = load_srmd(p)
                    fmt = "srmd-csv"
                else:
                    with warnings.catch_warnings():
                        # kept in the report instead (FileResult.warnings)
                        warnings.simplefilter("ignore", HEAWarning)
                        raw, tests = load_file(p)
                    raw_sha, fmt, mtests = raw.sha256, raw.format, []
                res = self._write(p, raw_sha, fmt, tests, mtests, source=names.get(Path(p)))
                res.warnings = list(dict.fromkeys(w for t in tests for w in getattr(t, "warnings", [])))
            except InputError as exc:
                if raise_on_error:
                    raise
                probs = [str(q) for q in getattr(exc, "problems", [])] or [str(exc)]
                res = FileResult(str(p), "rejected", problems=probs)
            results.append(res)
        return IngestReport(results)

    def _write(self, path: Path, sha: str, fmt: str, tests, mtests, source: str | None = None) -> FileResult:
        con = self._con
        try:
            con.execute("BEGIN IMMEDIATE")
        except sqlite3.OperationalError as exc:
            raise StoreError(f"{self.path}: could not start a write transaction: {exc}") from None
        try:
            dup = con.execute("SELECT path FROM sources WHERE sha256 = ?", (sha,)).fetchone()
            if dup is not None:
                con.execute("ROLLBACK")
                return FileResult(
                    str(path),
                    "duplicate",
                    sha,
                    problems=[
                        f"same data and metadata (sha256 of the file and its sidecar) as {dup[0]}, "
                        "already in the store: nothing changed"
                    ],
                )
            problems = self._conflicts(path, tests, mtests)
            if problems:
                con.execute("ROLLBACK")
                raise ValidationError(problems, file=path)
            n_points = sum(len(t.points) for t in tests) + sum(len(m.points) for m in mtests)
            cur = con.execute(
                "INSERT INTO sources(path, sha256, format, ingested_at, n_tests, n_points) VALUES (?,?,?,?,?,?)",
                (
                    str(path) if source is None else source,
                    sha,
                    fmt,
                    datetime.now(UTC).isoformat(timespec="seconds"),
                    len(tests) + len(mtests),
                    n_points,
                ),
            )
            sid = cur.lastrowid
            for t in tests:
                self._insert_test(sid, t)
            for m in mtests:
                self._insert_material_test(sid, m)
            con.execute("COMMIT")
        except BaseException:
            if con.in_transaction:
                con.execute("ROLLBACK")
            raise
        ids = [t.test_id for t in tests] + [m.test_id for m in mtests]
        return FileResult(str(path), "ingested", sha, ids, n_points)

    def _conflicts(self, path, tests, mtests) -> list[Problem]:
        """Problems only the store can see: a test_id already stored, a sample whose facts differ."""
        out = []
        for t in list(tests) + list(mtests):
            row = self._con.execute(
                "SELECT s.path FROM tests t JOIN sources s USING(source_id) WHERE test_id=?", (t.test_id,)
            ).fetchone()
            if row:
                out.append(Problem(f"test_id {t.test_id!r} is already in the store from {row[0]}", file=path))
        for t in tests:
            m = t.meta
            row = self._con.execute(
                "SELECT material, fiber_turns, length_m, r_out_m, r_in_m FROM samples WHERE sample_id=?",
                (m["sample_id"],),
            ).fetchone()
            if row is None:
                continue
            want = (m["material"], m["fiber_turns"], m["length_m"], m["r_out_m"], m["r_in_m"])
            for name, a, b in zip(("material", "fiber_turns", "length_m", "r_out_m", "r_in_m"), row, want):
                if (
                    a is not None
                    and b is not None
                    and (a != b if isinstance(a, str) else abs(float(a) - float(b)) > 1e-12)
                ):
                    out.append(
                        Problem(
                            f"mismatched metadata: sample {m['sample_id']!r} is stored with "
                            f"{name}={a!r}, this file says {b!r}",
                            file=path,
                        )
                    )
        return out

    def _insert_test(self, sid: int, t) -> None:
        m = t.meta
        con = self._con
        con.execute(
            "INSERT OR IGNORE INTO samples VALUES (?,?,?,?,?,?)",
            (m["sample_id"], m["material"], m["fiber_turns"], m["length_m"], m["r_out_m"], m["r_in_m"]),
        )
        con.execute(
            # columns named: a store migrated from version 1 has its later columns at the end
            f"INSERT INTO tests({', '.join(_TEST_COLS)}) VALUES ({','.join('?' * len(_TEST_COLS))})",
            (
                t.test_id,
                sid,
                m["sample_id"],
                t.kind,
                m["material"],
                m["fiber_turns"],
                m.get("date"),
                m.get("operator"),
                m.get("instrument"),
                int(bool(m.get("synthetic", False))),
                m.get("generator"),
                m.get("seed"),
                m["load_cell_noise_N"],
                m["load_cell_capacity_N"],
                m["step_start_Pa"],
                m["step_stop_Pa"],
                m["step_Pa"],
                m["contact_angle_rad"],
                m.get("true_mu_Pa"),
                json.dumps(m, default=_json_default, sort_keys=True),
            ),
        )
        pts = t.points
        n = len(pts)
        cols = [_column_values(pts[c]) if c in pts else [None] * n for c in _POINT_COLS[1:]]
        con.executemany(f"INSERT INTO points VALUES ({','.join('?' * len(_POINT_COLS))})", zip([t.test_id] * n, *cols))

    def _insert_material_test(self, sid: int, m) -> None:
        con = self._con
        meta = m.meta
        con.execute(
            "INSERT INTO tests(test_id, source_id, sample_id, kind, material, synthetic, instrument, "
            "meta_json) VALUES (?,?,?,?,?,?,?,?)",
            (
                m.test_id,
                sid,
                None,
                "tensile",
                meta["material"],
                0,
                meta.get("instrument"),
                json.dumps(meta, default=_json_default, sort_keys=True),
            ),
        )
        p = m.points
        con.executemany(
            "INSERT INTO material_points VALUES (?,?,?,?,?,?)",
            (
                (m.test_id, i, int(r), _py(ts), float(e), float(s))
                for i, (r, ts, e, s) in enumerate(zip(p["row"], p["time_s"], p["strain"], p["stress_Pa"]))
            ),
        )

    # --- queries ---------------------------------------------------------------------------------
    def tests(self, kind: str | None = None) -> pd.DataFrame:
        """One row per test with its sample and source (no point data)."""
        q = (
            "SELECT t.test_id, t.kind, t.material, t.fiber_turns, t.sample_id, t.date, t.operator, "
            "t.instrument, t.synthetic, t.generator, t.seed, t.load_cell_noise_N, t.load_cell_capacity_N, "
            "t.step_start_Pa, t.step_stop_Pa, t.step_Pa, t.contact_angle_rad, t.true_mu_Pa, s.path AS source, "
            "s.sha256, s.format, "
            "s.ingested_at, (SELECT count(*) FROM points p WHERE p.test_id=t.test_id) + "
            "(SELECT count(*) FROM material_points m WHERE m.test_id=t.test_id) AS n_points "
            "FROM tests t JOIN sources s USING(source_id)"
        )
        args: tuple = ()
        if kind:
            q += " WHERE t.kind = ?"
            args = (kind,)
        df = pd.read_sql_query(q + " ORDER BY t.test_id", self._con, params=args)
        df["synthetic"] = df["synthetic"].astype(bool)
        # tensile tests have no turns or seed: nullable integers, not floats
        for c in ("fiber_turns", "seed"):
            df[c] = df[c].astype("Int64")
        return df

    def test(self, test_id: str) -> dict:
        """One test's record with its full metadata; :class:`InputError` if unknown."""
        df = self.tests()
        hit = df[df["test_id"] == test_id]
        if hit.empty:
            raise InputError(f"no test {test_id!r} in {self.path} (hea bench list shows the test ids)")
        rec = hit.iloc[0].to_dict()
        rec["meta"] = json.loads(
            self._con.execute("SELECT meta_json FROM tests WHERE test_id=?", (test_id,)).fetchone()[0]
        )
        return rec

    def points(self, test_id: str | None = None, material: str | None = None, kind: str | None = None) -> pd.DataFrame:
        """Actuator test points joined with their test's material, turns, kind and geometry, SI columns."""
        q = (
            "SELECT p.*, t.kind, t.material, t.fiber_turns, t.sample_id, t.contact_angle_rad, "
            "s.length_m, s.r_out_m, s.r_in_m FROM points p JOIN tests t USING(test_id) "
            "LEFT JOIN samples s ON s.sample_id = t.sample_id"
        )
        where, args = [], []
        for col, val in (("p.test_id", test_id), ("t.material", material), ("t.kind", kind)):
            if val is not None:
                where.append(f"{col} = ?")
                args.append(val)
        if where:
            q += " WHERE " + " AND ".join(where)
        return pd.read_sql_query(q + " ORDER BY p.test_id, p.seq", self._con, params=args)

    def material_points(self, test_id: str | None = None) -> pd.DataFrame:
        """Tensile-test points (engineering strain, nominal stress in Pa) with the material name."""
        q = "SELECT m.*, t.material FROM material_points m JOIN tests t USING(test_id)"
        args = ()
        if test_id is not None:
            q += " WHERE m.test_id = ?"
            args = (test_id,)
        return pd.read_sql_query(q + " ORDER BY m.test_id, m.seq", self._con, params=args)

    # --- derived results -------------------------------------------------------------------------
    def cached(self, key: str, fingerprint: str) -> dict | None:
        """A result saved by :meth:`save_cached` under ``key``, if its fingerprint still matches."""
        row = self._con.execute("SELECT fingerprint, result_json FROM fit_cache WHERE key=?", (key,)).fetchone()
        if row is None or row[0] != fingerprint:
            return None
        return json.loads(row[1])

    def save_cached(self, key: str, fingerprint: str, result: dict) -> None:
        """Save a derived result (one short transaction; replaces an older one under ``key``)."""
        text = json.dumps(result, default=_json_default)
        self._con.execute("BEGIN IMMEDIATE")
        try:
            self._con.execute("INSERT OR REPLACE INTO fit_cache VALUES (?,?,?)", (key, fingerprint, text))
            self._con.execute("COMMIT")
        except BaseException:
            self._con.execute("ROLLBACK")
            raise

    def sources(self) -> pd.DataFrame:
        return pd.read_sql_query("SELECT * FROM sources ORDER BY source_id", self._con)

    def missing(self, paths) -> list[Path]:
        """The data files among ``paths`` (folders expanded as :meth:`ingest` does) whose source key is not
        in the store: what an ingest would add. Cheap (file hashes, no parsing), for "does this store hold
        the bundled set?" at every start of the app."""
        from bench.metadata import sidecar_path
        from bench.readers import sha256_of
        from bench.validate import source_key

        have = set(self.sources()["sha256"])
        out = []
        for p in expand_paths(paths):
            if isinstance(p, FileResult):
                continue
            side = sidecar_path(p)
            if source_key(sha256_of(p), side.read_bytes() if side else None) not in have:
                out.append(p)
        return out

    def integrity(self) -> str:
        """``PRAGMA integrity_check`` result (``"ok"`` when the file is intact)."""
        return "; ".join(r[0] for r in self._con.execute("PRAGMA integrity_check").fetchall())

    def export(self, out, fmt: str = "csv") -> Path:
        """Write every actuator point (joined with its test) to CSV or Parquet, atomically."""
        if fmt not in ("csv", "parquet"):
            raise InputError(f"export format {fmt!r}: expected csv or parquet")
        from hea_core.atomic import write_table

        # durable: an export is what a user keeps; it must survive a power cut whole
        return write_table(self.points(), out, fmt=fmt, durable=True)


DATA_SUFFIXES = (".csv", ".lvm", ".tdms")
SIDECAR_SUFFIXES = (".yaml", ".yml", ".json")


def expand_paths(paths) -> list:
    """Files to ingest: a folder gives its .csv/.lvm/.tdms files (sorted, not recursive); a sidecar
    given beside its data file becomes a ``skipped`` result (it is read with the data file)."""
    out: list = []
    for p in map(Path, paths):
        if not p.exists():
            out.append(
                FileResult(str(p), "rejected", problems=[f"{p}: the path does not exist (no such file or folder)"])
            )
        elif p.is_dir():
            out += sorted(q for q in p.iterdir() if q.suffix.lower() in DATA_SUFFIXES and q.is_file())
        elif p.suffix.lower() in SIDECAR_SUFFIXES and any(p.with_suffix(s).is_file() for s in DATA_SUFFIXES):
            data = next(p.with_suffix(s) for s in DATA_SUFFIXES if p.with_suffix(s).is_file())
            out.append(FileResult(str(p), "skipped", problems=[f"sidecar of {data.name}, read with it"]))
        else:
            out.append(p)
    return out


def _column_values(series: pd.Series) -> list:
    """Plain Python values of a column for sqlite (``tolist`` converts numpy scalars; NaN -> NULL)."""
    if series.dtype.kind == "f":
        arr = series.to_numpy(dtype=float)
        vals = arr.tolist()
        if np.isnan(arr).any():
            vals = [None if v != v else v for v in vals]
        return vals
    return series.tolist()


def _py(v):
    if v is None:
        return None
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and v != v:
        return None
    return v


def _is_srmd(path: Path) -> bool:
    """An SRMD tensile file (first line ``PARAMETER;INFO;URL``), recognised by elastomers' reader."""
    if not path.is_file():
        return False
    from bench.material_tests import is_srmd

    return is_srmd(path)
