"""Quadratic against trilinear hexahedra on the exact large-strain inflation: error per CPU second.

    .venv/bin/python perf/bench_fem_quadratic.py [--tube tiny,coarse] [--elements linear,quadratic]

The case of ``actuator_design.fem.inflation`` (quarter of a plane-strain neo-Hookean tube, r_i 5 mm,
r_o 8 mm, K = 5000 mu, p/mu = 0.1, 0.2, 0.3, 0.4: bore stretch up to 1.9), for both element types of the
same three-field body (element-constant p and J_bar): trilinear (Q1/P0, the tube's FEM) and 20-node
serendipity (Q2s/P0, midpoints on the circles). Error: the largest ``|p_exact(l_a)/p - 1|`` over the ramp
at the FEM's bore stretch l_a (``actuator_design.fem.exact``). CPU time of the whole ramp (mesh, regions,
Newton) on one core (the process pins itself to one CPU; BLAS threads 1), best of 3 runs.

With ``--tube``: the paper's tube (PDMS, 240 turns, free bending, 0-200 kPa, outputs every 25 kPa) on
each listed mesh preset for each element type (``actuator_design.fem.simulate(..., element=...)``),
angle at 200 kPa against the Richardson estimate 142.665 deg of ``perf/bench_fem.py`` (linear coarse,
default, fine), CPU time of the ramp (one run each).
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

RI, RO, MU = 5e-3, 8e-3, 0.5e6
#: converged angle at 200 kPa, PDMS 240 turns (Richardson over linear coarse/default/fine, perf/RESULTS.md)
RICHARDSON_DEG = 142.665
CASES = [
    ("linear", 4, 6),
    ("linear", 8, 12),
    ("linear", 16, 24),
    ("quadratic", 1, 2),
    ("quadratic", 2, 3),
    ("quadratic", 4, 6),
]


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tube", default="", help="mesh presets for the tube bending, e.g. tiny,coarse")
    ap.add_argument("--elements", default="linear,quadratic")
    ap.add_argument("--skip-inflation", action="store_true")
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    import warnings

    import felupe

    from actuator_design.fem import exact
    from actuator_design.fem.inflation import bore_stretch_fem

    warnings.simplefilter("ignore", RuntimeWarning)  # felupe's power of a trial J < 0, cut back by the ramp
    if not args.skip_inflation:
        inflation(exact, bore_stretch_fem, felupe.__version__)
    if args.tube:
        tube(args.tube.split(","), args.elements.split(","))
    return 0


def inflation(exact, bore_stretch_fem, version):
    p = np.array([0.1, 0.2, 0.3, 0.4]) * MU
    bore_stretch_fem(RI, RO, MU, p[:1], 1, 2, "quadratic")  # imports and first calls outside the timing
    print(f"felupe {version}, one core; plane-strain NH tube, p/mu 0.1-0.4")
    for element, n_r, n_phi in CASES:
        cpu = []
        for _ in range(3):
            c0 = time.process_time()
            la = bore_stretch_fem(RI, RO, MU, p, n_r, n_phi, element)
            cpu.append(time.process_time() - c0)
        err = np.abs(exact.inflation_pressure(la, RI, RO, MU) / p - 1.0)
        n_dof = 3 * (
            (n_r + 1) * (n_phi + 1) * 2
            if element == "linear"
            else (n_r + 1) * (n_phi + 1) * 3 + n_r * (n_phi + 1) * 2 + (n_r + 1) * n_phi * 2
        )
        print(
            f"  {element:9s} {n_r:2d} x {n_phi:2d} elements ({n_dof} dof): bore stretch {la[-1]:.4f}, "
            f"max error {100 * err.max():.3f} %, CPU {min(cpu):.2f} s",
            flush=True,
        )


def tube(meshes, elements):
    from actuator_design.fem.mesh import tube_mesh
    from actuator_design.fem.simulate import simulate
    from actuator_design.geometry import Design

    d = Design(material="PDMS", fiber_turns=240)
    p = np.arange(0.0, 200e3 + 1.0, 25e3)
    print(f"tube: PDMS 240 turns, 0-200 kPa; Richardson estimate {RICHARDSON_DEG} deg")
    for m in meshes:
        for element in elements:
            tm = tube_mesh(d, m, element=element)
            c0, t0 = time.process_time(), time.perf_counter()
            r = simulate(d, p, mesh=tm)
            cpu, wall = time.process_time() - c0, time.perf_counter() - t0
            a = float(np.degrees(r.angle_rad[-1]))
            print(
                f"  {m:7s} {element:9s} {tm.n_cells} cells, {3 * tm.n_points} dof: angle {a:.3f} deg, "
                f"error {100 * (a / RICHARDSON_DEG - 1):+.2f} %, CPU {cpu:.1f} s (wall {wall:.1f} s; {r.stats})",
                flush=True,
            )


if __name__ == "__main__":
    sys.exit(main())
