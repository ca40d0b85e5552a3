"""Kills and concurrency: what a `kill -9` mid-ingest or mid-pipeline, concurrent writers and a SIGTERM to
the app leave behind (counts; no timing is asserted anywhere).

    .venv/bin/python perf/reliability_kills.py [--kills 20] [--pipeline-kills 3] [--writers 4] [--parts ...]

1. ingest: ``hea bench ingest data/bench`` killed (SIGKILL) after a random 0.1-2 s, N times on one store;
   after each, ``PRAGMA integrity_check`` is ok and every source's recorded point count equals its stored
   points (one transaction per file: a file is all in or not in).
2. pipeline: ``hea pipeline --quick --stages design`` killed after a random 20-95 % of a whole run's time,
   into a folder that holds a finished run; after each, summary.json either still describes the finished
   run (the kill came before the first write) or carries ``in_progress`` (never a complete-looking summary
   over replaced files).
3. writers: W processes ingest different files into one new store at once; all succeed, integrity ok.
4. app: ``hea app`` on a free port, SIGTERM once it serves: exit code and whether its upload folder is gone.

Random delays: ``numpy.random.default_rng(seed)``, seed 0 (``--seed``).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
HEA = [sys.executable, "-m", "hea"]
ENV = {**os.environ, "NUMBA_CACHE_DIR": str(ROOT / ".numba-cache")}


def store_ok(db: Path) -> tuple[bool, str]:
    if not db.exists():
        return True, "no store yet"
    con = sqlite3.connect(db)
    try:
        integrity = con.execute("PRAGMA integrity_check").fetchone()[0]
        bad = con.execute(
            "SELECT s.path FROM sources s WHERE s.n_points != "
            "(SELECT COUNT(*) FROM points p JOIN tests t USING(test_id) WHERE t.source_id = s.source_id) + "
            "(SELECT COUNT(*) FROM material_points m JOIN tests t USING(test_id) WHERE t.source_id = s.source_id)"
        ).fetchall()
    finally:
        con.close()
    return integrity == "ok" and not bad, f"integrity {integrity}, {len(bad)} source(s) with missing points"


def ingest_kills(n: int, rng, tmp: Path) -> dict:
    db = tmp / "kills.db"
    broken = []
    for i in range(n):
        p = subprocess.Popen([*HEA, "bench", "ingest", str(ROOT / "data" / "bench"), "--db", str(db)], env=ENV,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
        time.sleep(float(rng.uniform(0.1, 2.0)))
        p.send_signal(signal.SIGKILL)
        p.wait()
        ok, why = store_ok(db)
        if not ok:
            broken.append((i, why))
    return {"kills": n, "stores_damaged": len(broken), "details": broken}


def pipeline_kills(n: int, rng, tmp: Path) -> dict:
    out = tmp / "pipe"
    t0 = time.perf_counter()
    subprocess.run([*HEA, "pipeline", "--quick", "--stages", "design", "--out", str(out), "--json"], env=ENV,
                   check=True, capture_output=True)  # fmt: skip
    t_run = time.perf_counter() - t0  # kills fall within 20-95 % of a whole run's time
    finished = (out / "summary.json").read_text()
    lying = marked = unchanged = 0
    for _ in range(n):
        p = subprocess.Popen([*HEA, "pipeline", "--quick", "--stages", "design", "--out", str(out)], env=ENV,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
        time.sleep(float(rng.uniform(0.2, 0.95)) * t_run)
        p.send_signal(signal.SIGKILL)
        p.wait()
        text = (out / "summary.json").read_text()
        s = json.loads(text)
        if "in_progress" in s:
            marked += 1
        elif text == finished:
            unchanged += 1  # killed before its first write
        else:
            lying += 1  # a summary that claims a run which did not finish
        subprocess.run([*HEA, "pipeline", "--quick", "--stages", "design", "--out", str(out), "--json"], env=ENV,
                       check=True, capture_output=True)  # fmt: skip
        finished = (out / "summary.json").read_text()
    return {
        "kills": n,
        "run_s": round(t_run, 1),
        "marked_in_progress": marked,
        "unchanged": unchanged,
        "claiming_a_complete_run": lying,
    }


def writers(w: int, tmp: Path) -> dict:
    db = tmp / "writers.db"
    files = sorted(p for p in (ROOT / "data" / "bench").iterdir() if p.suffix in (".csv", ".lvm", ".tdms"))
    groups = [files[i::w] for i in range(w)]
    procs = [subprocess.Popen([*HEA, "bench", "ingest", *map(str, g), "--db", str(db)], env=ENV,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for g in groups]  # fmt: skip
    codes = [p.wait() for p in procs]
    ok, why = store_ok(db)
    con = sqlite3.connect(db)
    n = con.execute("SELECT COUNT(*) FROM sources").fetchone()[0]
    con.close()
    return {"writers": w, "exit_codes": codes, "sources": n, "files": len(files), "store_ok": ok, "why": why}


def app_sigterm(tmp: Path) -> dict:
    db = tmp / "app.db"
    subprocess.run([*HEA, "bench", "ingest", str(ROOT / "data" / "bench" / "force_NR.csv"), "--db", str(db)],
                   env=ENV, check=True, capture_output=True)  # fmt: skip
    before = set(Path(tempfile.gettempdir()).glob("hea-app-uploads-*"))
    p = subprocess.Popen([*HEA, "app", "--db", str(db), "--out", str(tmp / "o"), "--port", "0"], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)  # fmt: skip
    url = p.stdout.readline().strip()
    new = set(Path(tempfile.gettempdir()).glob("hea-app-uploads-*")) - before
    p.send_signal(signal.SIGTERM)
    rc = p.wait(timeout=60)
    left = [d for d in new if d.exists()]
    return {"url": url, "upload_folders_made": len(new), "left_after_sigterm": len(left), "exit_code": rc}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--pipeline-kills", type=int, default=3)
    ap.add_argument("--writers", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--parts", default="ingest,pipeline,writers,app", help="comma list of the parts to run")
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    parts = {
        "ingest": lambda tmp: ingest_kills(a.kills, rng, tmp),
        "pipeline": lambda tmp: pipeline_kills(a.pipeline_kills, rng, tmp),
        "writers": lambda tmp: writers(a.writers, tmp),
        "app": app_sigterm,
    }
    with tempfile.TemporaryDirectory() as d:
        res = {k: fn(Path(d)) for k, fn in parts.items() if k in a.parts.split(",")}
        res["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
        res["load"] = os.getloadavg()
    print(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
