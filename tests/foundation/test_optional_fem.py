"""The FEM is an optional extra (felupe and tensortrax are GPL-3.0): the core runs with them absent.

One subprocess whose imports of felupe, tensortrax and meshio fail (as on an install without
``hea-toolkit[fem]``) runs a design evaluation, a drive scenario on the bundled design and a bench ingest, then the FEM
command, which must stop with the one-line error naming the extra.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = r"""
import contextlib, io, json, sys

class Blocked:
    # an install without the fem extra: these imports fail as a missing package does
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("felupe", "tensortrax", "meshio"):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return None

sys.meta_path.insert(0, Blocked())
from hea.cli import main

def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()

tmp = sys.argv[1]
res = {}
rc, out, _ = run("design", "evaluate", "--material", "PDMS", "--turns", "240", "--pressure-kPa", "100", "--json")
res["evaluate"] = (rc, json.loads(out))
rc, out, _ = run("control", "simulate", "--scenario", "chirp", "--design", "data/design/design.json",
                 "--duration-s", "0.5", "--json")
res["control"] = (rc, sorted(json.loads(out)))
rc, out, _ = run("bench", "ingest", "data/bench/force_TPE.csv", "--db", f"{tmp}/hea.db", "--json")
res["bench"] = (rc, json.loads(out)["ingested"])
rc, out, err = run("design", "fem", "--pressure-kPa", "50", "--out", f"{tmp}/fem.json")
res["fem"] = (rc, out, err)
res["loaded"] = sorted(m for m in sys.modules if m.split(".")[0] in ("felupe", "tensortrax", "meshio"))
print(json.dumps(res))
"""


def test_core_runs_without_the_fem_extra_and_the_fem_names_it(tmp_path):
    env = {**os.environ, "HEA_PROGRESS": "0"}
    p = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr[-2000:]
    res = json.loads(p.stdout.strip().splitlines()[-1])
    assert res["loaded"] == []
    rc, doc = res["evaluate"]
    assert rc == 0 and doc
    rc, keys = res["control"]
    assert rc == 0 and keys
    assert res["bench"] == [0, 1]
    rc, out, err = res["fem"]
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "hea-toolkit[fem]" in lines[0] and "felupe" in lines[0]


def test_the_pipelines_fem_check_says_it_was_not_run_without_the_extra(monkeypatch):
    from actuator_design import fem
    from hea.context import Section
    from hea.stages import design

    monkeypatch.setattr(fem, "available", lambda: False)
    sec = Section("3. Design")
    assert design._fem_check(None, sec, None, None, 2e5) is None
    assert sec.paragraphs == [
        "FEM check of the chosen design: not run (felupe, the optional hea-toolkit[fem], is not installed)."
    ]
