"""Load stepping: felupe's own ``Step`` and ``Job`` on a pressure ramp, with ``felupe.CutbackPlugin``.

The ramp's substeps are the pressures from the start (the converged state the ramp begins in) to the top
in increments of at most ``max_step_Pa``, every requested output pressure among them exactly. Each substep
is felupe's Newton-Raphson from the last converged state; one that fails (no convergence within
``maxiter``, NaN, an inverted element) is restored and subdivided by the cut-back plugin (halved, grown by
1.5 after a converged part), down to ``min_step_Pa``. Below it the ramp stops with
:class:`hea_core.errors.ModelError` naming the last pressure that converged: never a silent partial curve.

Why felupe's and not the project's own loop (which this replaced: the same increments, cut-back by halves,
and a quadratic extrapolation of the displacement as each Newton start, meant to keep the stiff rings'
chords from stretching under a linearised rotation): measured with ``perf/bench_fem_stepping.py`` (one
pinned core, coarse mesh, outputs every 25 kPa, the same tolerance and linear solver), felupe's stepping
from the last converged state reaches the same angles (to 7e-5 relative at 545 deg) with fewer Newton
iterations and failed attempts on the paper's tube, and with more on a softer one; over the three ramps
it takes 9 % less CPU time:

==============================  =====================  ==========================  ==================
ramp (coarse mesh)              project's loop         felupe Job + CutbackPlugin  angle at the top
==============================  =====================  ==========================  ==================
PDMS 240 turns, 0-200 kPa       190 it., 3 failed,     125 it., 0 failed,          140.889 deg both
                                15.8 s CPU             10.1 s CPU
PDMS 240 turns, 0-500 kPa       536 it., 19 failed,    420 it., 7 failed,          545.770 / 545.734
                                43.5 s CPU             35.4 s CPU
NR 100 turns, 0-300 kPa         189 it., 6 failed,     271 it., 6 failed,          161.350 / 161.345
                                16.1 s CPU             23.2 s CPU
==============================  =====================  ==========================  ==================

(2026-12-22, felupe 11.3.0, the machine's load 9-28 on 2 cores, CPU time of one pinned core; felupe's Job
with the former predictor as a plugin took 186 iterations and 10 failed attempts on the first ramp, so it
is not kept.) felupe's backtracking line search stalls here (the residual of the stiff fibers is not
monotone along a good Newton step), so it is not used.

Linear solver: SuperLU (scipy) on the natural ordering; the points are numbered along the tube, so the
matrix is banded and this ordering is 5-10x faster than COLAMD here. Systems of :data:`PARDISO_FROM_DOF`
unknowns or more go to Intel MKL PARDISO when ``pypardiso`` is installed (the ``fem-fast`` extra): 10x
faster than SuperLU on the default mesh (10k unknowns), slower on tiny ones. ``HEA_FEM_SOLVER=superlu``
or ``pardiso`` forces one (``perf/bench_fem.py`` compares them).
"""

from __future__ import annotations

import math
import os

import numpy as np

from actuator_design.fem import require_felupe
from hea_core.errors import ModelError, ParameterError

#: systems at least this large go to PARDISO when pypardiso is installed (below it SuperLU is faster)
PARDISO_FROM_DOF = 6000


def _solver(A, b):
    # a failed trial (an inverted element) leaves NaN in the system; SuperLU can crash on it, so it is a
    # failed attempt here (ValueError is one of the cut-back's exceptions)
    if not (np.all(np.isfinite(A.data)) and np.all(np.isfinite(b))):
        raise ValueError("non-finite tangent or residual (an element inverted)")
    choice = os.environ.get("HEA_FEM_SOLVER", "auto")
    if choice == "pardiso" or (choice == "auto" and A.shape[0] >= PARDISO_FROM_DOF):
        try:
            import pypardiso

            return pypardiso.spsolve(A.tocsr(), b)
        except ImportError:
            pass
    from scipy.sparse.linalg import spsolve

    return spsolve(A, b, permc_spec="NATURAL")


#: the cut-back: a failed increment is halved; a converged part of a subdivided substep grows the next by 1.5
CUTBACK_FACTOR, CUTBACK_GROWTH = 0.5, 1.5


def substeps(start_Pa, targets, max_step_Pa):
    """The ramp's pressures: ``start_Pa``, then increments of at most ``max_step_Pa`` to each target in
    turn (each target exactly, the increments between two targets equal). The start is a substep of its
    own (its Newton solve converges at once): the cut-back interpolates a failed substep from the one
    before it."""
    grid = [float(start_Pa)]
    for t in targets:
        n = max(1, math.ceil((float(t) - grid[-1]) / max_step_Pa - 1e-9))
        grid += list(np.linspace(grid[-1], float(t), n + 1)[1:])
    return np.asarray(grid)


def ramp(
    items,
    field,
    load,
    pressures_Pa,
    boundaries,
    on_converged,
    min_step_Pa=None,
    max_step_Pa=None,
    tol=1e-6,
    maxiter=16,
    progress=None,
    start_Pa=0.0,
):
    """Follow ``pressures_Pa`` (increasing, > ``start_Pa``) from the state in ``field`` at ``start_Pa``
    (default: the unloaded state at 0) with felupe's ``Job`` (module docstring).

    Parameters
    ----------
    items : list
        felupe items (solid, pressure, trusses); bodies with element states (the three-field wall) are
        checkpointed and restored by the cut-back.
    field : felupe.FieldContainer
        The displacement field (modified in place).
    load : felupe item with ``update(p)``
        The pressure load (``felupe.SolidBodyPressure``), ramped in Pa.
    boundaries : dict of felupe.Boundary
        The supports; their values are the prescribed displacements (a stop switched on in a deformed
        state holds the value set there).
    on_converged : callable
        ``on_converged(p, field, None)`` at each requested pressure.
    min_step_Pa, max_step_Pa : float
        Smallest increment the cut-back may reach and largest substep (Pa). Defaults: p_max/2000, p_max/8.
    progress : callable or None
        ``progress(p)`` after every converged increment.
    start_Pa : float
        Pressure (Pa) of the converged state the ramp starts from (the field and the bodies' element
        states hold it).

    Returns
    -------
    dict
        ``increments`` (converged Newton solves), ``iterations`` (linear solves, failed attempts
        included), ``cutbacks`` (failed attempts) over the ramp.
    """
    fem = require_felupe()
    targets = np.asarray(pressures_Pa, float)
    if targets.size and targets[0] <= start_Pa:
        raise ParameterError("pressures_Pa", float(targets[0]), f"above the start pressure {start_Pa:g} Pa")
    pmax = float(targets[-1])
    min_step = float(min_step_Pa or pmax / 2000.0)
    max_step = float(max_step_Pa or pmax / 8.0)
    grid = substeps(start_Pa, targets, max_step)
    wanted = {float(t) for t in targets}
    stats = {"increments": 0, "iterations": 0, "cutbacks": 0}
    reached = [float(start_Pa)]

    class Progress(fem.Plugin):
        def after_newton(self, context, state):
            p = float(load.results.pressure)
            if state.success and p > reached[0]:
                reached[0] = p
                stats["increments"] += 1
                if progress is not None:
                    progress(p)

    def after_substep(context, state):
        p = float(load.results.pressure)
        if p in wanted:
            on_converged(p, field, None)

    def solver(A, b):
        stats["iterations"] += 1
        return _solver(A, b)

    cut = fem.CutbackPlugin(
        factor=CUTBACK_FACTOR,
        growth=CUTBACK_GROWTH,
        max_cutbacks=max(0, math.ceil(math.log(max_step / min_step) / math.log(1 / CUTBACK_FACTOR))),
        exceptions=(fem.NewtonConvergenceError, ArithmeticError, np.linalg.LinAlgError, ValueError),
    )
    step = fem.Step(items=items, ramp={load: grid}, boundaries=boundaries)
    failed = None
    try:
        # a trial that inverts an element (a predictor or Newton step too large, J < 0 somewhere) makes
        # felupe's J**(-2/3) NaN: the cut-back takes that trial back, so numpy's "invalid value" warning is
        # expected there, not a fault (the NaN itself still fails the increment)
        with np.errstate(invalid="ignore", divide="ignore"):
            fem.Job(steps=[step], plugins=[Progress(), cut, after_substep]).evaluate(
                x0=field, tol=tol, maxiter=maxiter, solver=solver, verbose=False
            )
    except (fem.NewtonConvergenceError, ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
        failed = exc
    stats["cutbacks"] = int(sum(cut.cutbacks))
    if failed is not None or reached[0] < pmax:
        # the checkpoint of the last converged increment is restored: the field holds that state
        load.update(reached[0])
        nxt = float(targets[np.searchsorted(targets, reached[0], side="right")]) if reached[0] < pmax else pmax
        raise ModelError(
            f"the FEM did not converge beyond {reached[0]:g} Pa (pressure step cut back below "
            f"{min_step:g} Pa on the way to {nxt:g} Pa)"
        )
    return stats
