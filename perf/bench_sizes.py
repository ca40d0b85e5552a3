"""The size estimates against real allocations at sizes the tests cannot afford (perf/RESULTS.md, sizes).

Each part runs one case of a kind of work under tracemalloc (numpy's arrays are traced; allocations made in
C outside Python's allocator, such as SuperLU's factor, are not) after a warm-up run of the same kind, and
prints the estimate beside the measured peak: ``estimate / measured`` within a factor 2 is what the tests
ask of small cases (``tests/reliability/test_sizes.py``). The FEM's resident memory grew about 40 % more
than its traced peak in a fresh process (SuperLU's factor and felupe's first-run caches).

Run: ``.venv/bin/python perf/bench_sizes.py [--parts sweep,mesh,fem,log]``; prints one JSON document.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import tracemalloc
from pathlib import Path


def _measure(fn) -> dict:
    t0 = time.perf_counter()
    tracemalloc.start()
    try:
        out = fn()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return {"out": out, "peak_MiB": round(peak / 2**20, 1), "wall_s": round(time.perf_counter() - t0, 2)}


def sweep_part() -> dict:
    from actuator_design import sweep

    tasks = sweep.tasks_from_options("PUR,TPE,NR,PDMS", "0:400:1", "0:600:5")
    n = sum(len(t["turns"]) * len(t["pressures_Pa"]) for t in tasks)
    sweep.run(tasks[:1], "serial", progress=False)
    m = _measure(lambda: len(sweep.run(tasks, "serial", progress=False)))
    est = sweep.sweep_bytes(n, n // len(tasks)) / 2**20
    return {"points": n, "estimate_MiB": round(est, 1), **_ratio(m, est)}


def mesh_part() -> dict:
    from actuator_design import meshes
    from actuator_design.geometry import Design

    d = Design(length_m=0.17, fiber_turns=2000, fiber_diameter_m=2e-4)
    folder = Path(tempfile.mkdtemp())

    def command(out):
        theta, shape = meshes.bent_by(d, 100e3, None)
        parts = meshes.actuator_meshes(d, theta=theta, shape=shape)
        meshes.check_meshes(d, theta=theta, shape=shape)
        meshes.reload_checks(meshes.export(parts, out))
        return sum(len(p.vertices) for p in parts.values())

    command(folder / "warm.stl")
    m = _measure(lambda: command(folder / "m.stl"))
    est = meshes.design_mesh_bytes(d) / 2**20
    return {"vertices": meshes.mesh_vertices(d.length_m, d.fiber_turns, d.cap_length_m), "estimate_MiB": round(est, 1),
            **_ratio(m, est)}  # fmt: skip


def fem_part() -> dict:
    from actuator_design.fem.mesh import FEM_FIXED_BYTES, fem_bytes, mesh_counts
    from actuator_design.fem.simulate import simulate
    from actuator_design.geometry import Design

    simulate(Design(length_m=0.03, fiber_turns=20), [0.0, 5e3], mesh="tiny")
    out = {}
    for mesh, element in (("default", "linear"), ("coarse", "quadratic")):
        d = Design(length_m=0.17 if element == "linear" else 0.06, fiber_turns=240)
        m = _measure(
            lambda d=d, mesh=mesh, el=element: simulate(d, [0.0, 20e3], mesh=mesh, element=el, keep_states=True)
        )
        est = (fem_bytes(d, mesh, element, 2) - FEM_FIXED_BYTES) / 2**20
        cells = mesh_counts(d, mesh, element)[1]
        out[f"{mesh}/{element}"] = {"cells": cells, "estimate_MiB": round(est, 1), **_ratio(m, est)}
    return out


def log_part() -> dict:
    from control.scenarios.common import log_bytes
    from control.scenarios.run import run_scenario

    run_scenario("chirp", duration_s=0.5)
    m = _measure(lambda: len(run_scenario("chirp", duration_s=60.0).log))
    est = log_bytes(60.0) / 2**20
    return {"rows": m["out"], "estimate_MiB": round(est, 1), **_ratio(m, est)}


def _ratio(m: dict, est: float) -> dict:
    return {k: v for k, v in m.items() if k != "out"} | {"estimate_over_peak": round(est / m["peak_MiB"], 2)}


PARTS = {"sweep": sweep_part, "mesh": mesh_part, "fem": fem_part, "log": log_part}

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default=",".join(PARTS))
    args = ap.parse_args()
    doc = {"date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()), "load_1min": __import__("os").getloadavg()[0]}
    for name in args.parts.split(","):
        doc[name] = PARTS[name]()
    print(json.dumps(doc, indent=2))
