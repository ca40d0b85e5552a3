"""FEM speed and accuracy: a 0-200 kPa ramp of the paper's tube per mesh, its converged angle, sweeps.

    .venv/bin/python perf/bench_fem.py [--meshes coarse,default,fine] [--solver auto|superlu|pardiso]

1. Mesh convergence at 200 kPa (PDMS, 240 turns, free bending, outputs every 25 kPa): angle per mesh, the
   Richardson estimate of the converged angle (``actuator_design.fem.convergence``), each mesh's error
   against it, CPU time of the ramp on one core (the process pins itself to one CPU; BLAS/MKL threads 1;
   CPU time rather than wall time, so a machine shared with other work does not inflate it; wall time too).
   Target: a ramp within 2 % of the converged angle in <= 60 s.
2. The cache: the same task a second time through ``actuator_design.fem.sweep.run`` (a file read).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--meshes", default="coarse,default,fine")
    ap.add_argument("--solver", default="auto", choices=("auto", "superlu", "pardiso"))
    args = ap.parse_args(argv)
    os.environ["HEA_FEM_SOLVER"] = args.solver
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    import felupe

    from actuator_design.fem.convergence import element_size_m, richardson
    from actuator_design.fem.mesh import tube_mesh
    from actuator_design.fem.simulate import simulate
    from actuator_design.geometry import Design

    d = Design(material="PDMS", fiber_turns=240)
    p = np.arange(0.0, 200e3 + 1.0, 25e3)
    print(f"felupe {felupe.__version__}, solver {args.solver}, one core; PDMS 240 turns, 0-200 kPa")
    rows = []
    for m in args.meshes.split(","):
        tm = tube_mesh(d, m)
        t0, c0 = time.perf_counter(), time.process_time()
        r = simulate(d, p, mesh=m)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        rows.append((m, element_size_m(tm), float(np.degrees(r.angle_rad[-1])), cpu, r.stats, tm.n_points * 3))
        print(
            f"  {m:8s} h {rows[-1][1] * 1e3:.3f} mm, {tm.n_cells} cells, {tm.n_points * 3} dof: "
            f"angle {rows[-1][2]:.3f} deg, CPU {cpu:.1f} s (wall {dt:.1f} s; {r.stats})",
            flush=True,
        )
    if len(rows) == 3:
        est = richardson([r[1] for r in rows], [r[2] for r in rows])
        lim = est["limit"]
        order = "n/a" if est["order"] is None else f"{est['order']:.2f}"
        print(f"Richardson: converged angle {lim:.3f} deg (order {order}, monotone {est['monotone']})")
        for m, _h, a, cpu, _s, _n in rows:
            print(f"  {m:8s} error {100 * (a / lim - 1):+.2f} % in {cpu:.1f} s CPU")
    from actuator_design.fem import sweep

    with tempfile.TemporaryDirectory() as cache:
        task = sweep.make_task(d, [50e3, 100e3], "coarse")
        t0 = time.perf_counter()
        sweep.run([task], "serial", cache_dir=cache, progress=False)
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        sweep.run([task], "serial", cache_dir=cache, progress=False)
        again = time.perf_counter() - t0
    print(f"cache: a coarse 0-100 kPa task {first:.1f} s, the same task again {1e3 * again:.1f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
