"""The FEM's load stepping: the project's former loop against felupe's ``Job`` with ``felupe.CutbackPlugin``
(which :mod:`actuator_design.fem.stepping` now uses), with and without the former loop's predictor.

    .venv/bin/python perf/bench_fem_stepping.py [--mesh coarse] [--top-kPa 200] [--design paper|soft]

The paper's tube (PDMS, 240 turns) or a softer one (NR, 100 turns: larger p/mu0 for the same pressure),
free bending, outputs every 25 kPa to ``--top-kPa``, on one pinned core (BLAS threads 1). Three ways to
follow the same ramp on the same model, tolerance and linear solver:

- ``project``: the former ``actuator_design.fem.stepping.ramp``, read from the commit that last had it
  (:data:`FORMER`, ``git show``; first increment 2 %, largest 5 % of mu0, growth 1.5 after an easy
  increment, cut-back by halves, quadratic predictor of the displacement);
- ``felupe``: :func:`actuator_design.fem.stepping.ramp`, ``felupe.Job`` of one ``Step`` whose substeps
  are the pressures at the largest increment (5 % of mu0, and every output pressure),
  ``CutbackPlugin(factor=0.5, growth=1.5)`` recovering a failed substep; each Newton solve starts from the
  last converged state (felupe's own start);
- ``felupe+predictor``: the same Job with a plugin that sets the start of every Newton solve (substeps
  and cut-back increments) to the former loop's predictor.

Reported per way: converged to the top (or the pressure reached), Newton iterations (linear solves),
failed attempts, CPU and wall time, and the top angle's difference from ``project``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

#: the last commit with the project's own stepping loop (``git show FORMER:actuator_design/fem/stepping.py``)
FORMER = "fe9f73d"


def former_stepping():
    """The former stepping module, loaded from git (the measurement's baseline)."""
    import importlib.util
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    src = subprocess.run(
        ["git", "show", f"{FORMER}:actuator_design/fem/stepping.py"],
        cwd=Path(__file__).resolve().parents[1], capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    path = Path(tempfile.mkdtemp()) / "former_stepping.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("former_stepping", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["former_stepping"] = mod
    spec.loader.exec_module(mod)
    return mod


def _model(design, mesh):
    from actuator_design.fem.model import build

    fm = build(design, mesh)
    return fm, fm.bounds


def run_project(design, mesh, p_out, tol, steps, counter, former):
    import felupe as fem

    from actuator_design.fem import measures

    fm, bounds = _model(design, mesh)
    dof0, dof1 = fem.dof.partition(fm.field, bounds)
    angles = []
    first = min(0.02 * float(design.model().mu0), float(p_out[-1]))  # the former first increment
    st = former.ramp(
        fm.items, fm.field, fm.set_pressure, p_out, dof1, dof0,
        lambda p, f, r: angles.append(measures.tip_angle(fm, measures.positions(fm))),
        solid=fm.solids, tol=tol, first_step_Pa=first, **steps,
    )  # fmt: skip
    return {"reached_kPa": p_out[-1] / 1e3, "angle_deg": np.degrees(angles[-1]), "failed": st["cutbacks"]}


def run_library(design, mesh, p_out, tol, steps, counter):
    from actuator_design.fem import measures, stepping

    fm, bounds = _model(design, mesh)
    angles = []
    real = stepping._solver

    def counted(A, b):
        counter[0] += 1
        return real(A, b)

    stepping._solver = counted
    try:
        st = stepping.ramp(
            fm.items, fm.field, fm.pressure, p_out, bounds,
            lambda p, f, r: angles.append(measures.tip_angle(fm, measures.positions(fm))), tol=tol, **steps,
        )  # fmt: skip
    finally:
        stepping._solver = real
    return {"reached_kPa": p_out[-1] / 1e3, "angle_deg": np.degrees(angles[-1]), "failed": st["cutbacks"]}


def run_felupe(design, mesh, p_out, tol, steps, counter, predictor):
    import felupe as fem

    from actuator_design.fem import measures
    from actuator_design.fem.stepping import _solver

    _predict = former_stepping()._predict

    fm, bounds = _model(design, mesh)
    # the unloaded state first: the cut-back interpolates a failed substep from the one before it
    grid = np.unique(np.r_[np.arange(0.0, p_out[-1], steps["max_step_Pa"]), p_out])
    step = fem.Step(items=fm.items, ramp={fm.pressure: grid}, boundaries=bounds)
    hist = {"p": [0.0], "u": [fm.field[0].values.copy()]}

    class Predictor(fem.Plugin):
        def before_newton(self, context, state):
            # the pressure item already holds this attempt's pressure (substep or cut-back increment)
            if predictor:
                state.x[0].values[:] = _predict(hist["p"], hist["u"], fm.pressure.results.pressure)

        def after_newton(self, context, state):
            if state.success and float(fm.pressure.results.pressure) > hist["p"][-1]:
                hist["p"] = [*hist["p"], float(fm.pressure.results.pressure)][-3:]
                hist["u"] = [*hist["u"], state.x[0].values.copy()][-3:]

    cut = fem.CutbackPlugin(
        factor=0.5, growth=1.5, max_cutbacks=11,
        exceptions=(fem.NewtonConvergenceError, ArithmeticError, np.linalg.LinAlgError, ValueError),
    )  # fmt: skip
    out = {"angle": None, "reached": 0.0}

    def record(context, state):
        out["reached"] = float(fm.pressure.results.pressure)
        out["angle"] = measures.tip_angle(fm, measures.positions(fm))

    def solver(A, b):
        counter[0] += 1
        return _solver(A, b)

    try:
        fem.Job(steps=[step], plugins=[Predictor(), cut, record]).evaluate(
            x0=fm.field, tol=tol, maxiter=16, solver=solver, verbose=False
        )
    except Exception as exc:
        print(f"    stopped: {type(exc).__name__}: {str(exc)[:120]}")
    angle = out["angle"]
    return {
        "reached_kPa": out["reached"] / 1e3,
        "angle_deg": None if angle is None else np.degrees(angle),
        "failed": int(sum(cut.cutbacks)),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--top-kPa", type=float, default=200.0)
    ap.add_argument("--design", default="paper", choices=("paper", "soft"))
    ap.add_argument("--ways", default="project,felupe,felupe+predictor")
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    import felupe

    from actuator_design.fem.simulate import _steps, _tolerance
    from actuator_design.geometry import Design

    design = Design() if args.design == "paper" else Design(material="NR", fiber_turns=100)
    p_out = np.arange(25e3, args.top_kPa * 1e3 + 1, 25e3)
    tol = _tolerance(design, p_out)
    steps = _steps(design.model(), p_out)
    print(f"felupe {felupe.__version__}; {design.material} {design.fiber_turns} turns, mesh {args.mesh}, "
          f"0-{args.top_kPa:g} kPa; load average {os.getloadavg()[0]:.1f} (2 cores)")  # fmt: skip
    print("| way | reached (kPa) | Newton iterations | failed attempts | CPU (s) | wall (s) | angle at top (deg) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    ref = None
    for way in args.ways.split(","):
        counter = [0]
        c0, w0 = time.process_time(), time.perf_counter()
        if way == "project":
            former = former_stepping()
            real = former._solver

            def counted(A, b, real=real, counter=counter):
                counter[0] += 1
                return real(A, b)

            former._solver = counted
            r = run_project(design, args.mesh, p_out, tol, steps, counter, former)
        elif way == "felupe":
            r = run_library(design, args.mesh, p_out, tol, steps, counter)
        else:
            r = run_felupe(design, args.mesh, p_out, tol, steps, counter, predictor=True)
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        if way == "project":
            ref = r["angle_deg"]
        d = "" if r["angle_deg"] is None or ref is None else f" ({r['angle_deg'] - ref:+.2e} vs project)"
        a = "-" if r["angle_deg"] is None else f"{r['angle_deg']:.4f}{d}"
        print(f"| {way} | {r['reached_kPa']:g} | {counter[0]} | {r['failed']} | {cpu:.1f} | {wall:.1f} | {a} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
