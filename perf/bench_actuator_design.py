"""Speed of the actuator model (targets in perf/RESULTS.md).

1. Free-bending evaluations per second on one core: (design, pressure) points solved by
   ``actuator_design.bending.solve`` with the moment tables already built (one geometry and material,
   turns varied per point, as a sweep does). Target >= 5e5 /s.
2. The 0..400-turn x 4-material x 50-pressure sweep (80 200 points) through ``sweep.run(..., "serial")``,
   cold (moment tables built inside the timing) and warm. Target < 1 s.
3. The same sweep through local processes (pool start-up included), for information.

Run: ``.venv/bin/python perf/bench_actuator_design.py`` (pins to one core with taskset when available).
"""

from __future__ import annotations

import os
import time
import warnings

import numpy as np


def best_of(fn, n=5):
    t = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return min(t), float(np.median(t))


def main():
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        pinned = "pinned to one core"
    except (AttributeError, OSError):
        pinned = "not pinned"
    warnings.simplefilter("ignore")
    from actuator_design import bending, sweep
    from actuator_design.geometry import Design

    d = Design(material="PDMS", fiber_turns=0)
    model = d.model()
    n_pts = 1_000_000
    rng = np.random.default_rng(3)
    p = rng.uniform(0, 6e5, n_pts)
    n = rng.integers(20, 401, n_pts)
    bending.solve(d, p[:10], n[:10], model=model)  # build the table outside the timing
    best, med = best_of(lambda: bending.solve(d, p, n, model=model), 3)
    print(
        f"free bending: {n_pts} points in {best:.3f} s (median {med:.3f} s) -> {n_pts / best:.3g} points/s "
        f"[{pinned}; target >= 5e5/s]"
    )

    tasks = sweep.make_tasks(["PUR", "TPE", "NR", "PDMS"], range(401), np.linspace(0, 6e5, 50))
    bending._TABLES.clear()
    t0 = time.perf_counter()
    df = sweep.run(tasks, "serial")
    cold = time.perf_counter() - t0
    best, med = best_of(lambda: sweep.run(tasks, "serial"), 5)
    print(
        f"sweep 401 turns x 4 materials x 50 pressures = {len(df)} points, serial: cold {cold:.3f} s "
        f"(tables built), warm best {best:.3f} s, median {med:.3f} s [target < 1 s]"
    )
    try:
        os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))
    except (AttributeError, OSError):
        pass
    bending._TABLES.clear()
    t0 = time.perf_counter()
    sweep.run(tasks, "processes")
    print(f"same sweep, local processes (pool start-up and tables included): {time.perf_counter() - t0:.3f} s")


if __name__ == "__main__":
    main()
