"""Load stepping: Newton-Raphson (felupe) on a pressure ramp, with a predictor and automatic cut-back.

Each increment solves the equilibrium at the next pressure with ``felupe.newtonraphson``, starting from a
predictor: the quadratic (or, early on, linear) extrapolation in pressure of the last converged
displacements. The predictor is what keeps Newton inside its basin here: the aramid rings and the layer are
~1e4 times stiffer than the wall, and a linearised rotation of a ring chord stretches it by ``dtheta^2/2``,
which the yarn's EA turns into large spurious forces; extrapolating the rotation along the path keeps
``dtheta`` small. (felupe's backtracking line search was tried and stalls here: the residual of the stiff
fibers is not monotone along a Newton step even when the step is good.)

Step control: an increment that fails (no convergence within ``maxiter``, NaN, or an inverted element)
is undone and halved (cut-back), down to ``min_step``; an increment that converged in few iterations
lets the next one grow by 1.5. The requested output pressures are always hit exactly. When the step falls
below ``min_step`` the ramp stops with :class:`hea_core.errors.ModelError` naming the last pressure that
converged: never a silent partial curve.

Linear solver: SuperLU (scipy) on the natural ordering; the points are numbered along the tube, so the
matrix is banded and this ordering is 5-10x faster than COLAMD here. Systems of :data:`PARDISO_FROM_DOF`
unknowns or more go to Intel MKL PARDISO when ``pypardiso`` is installed (the ``fem-fast`` extra): 10x
faster than SuperLU on the default mesh (10k unknowns), slower on tiny ones. ``HEA_FEM_SOLVER=superlu``
or ``pardiso`` forces one (``perf/bench_fem.py`` compares them).
"""

from __future__ import annotations

import os

import numpy as np

from hea_core.errors import ModelError, ParameterError

#: systems at least this large go to PARDISO when pypardiso is installed (below it SuperLU is faster)
PARDISO_FROM_DOF = 6000


def _solver(A, b):
    # a failed trial (an inverted element) leaves NaN in the system; SuperLU can crash on it, so it is a
    # failed increment here (ValueError is caught by the ramp, which cuts back)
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


#: an increment that converged within this many iterations lets the next one grow by 1.5
GROW_BELOW = 5


def ramp(
    items,
    field,
    set_pressure,
    pressures_Pa,
    dof1,
    dof0,
    on_converged,
    first_step_Pa=None,
    min_step_Pa=None,
    max_step_Pa=None,
    tol=1e-6,
    maxiter=16,
    progress=None,
    solid=None,
    start_Pa=0.0,
):
    """Follow ``pressures_Pa`` (increasing, > ``start_Pa``) from the state in ``field`` at ``start_Pa``
    (default: the unloaded state at 0).

    Parameters
    ----------
    items : list
        felupe items (solid, pressure, trusses).
    field : felupe.FieldContainer
        The displacement field (modified in place).
    set_pressure : callable
        ``set_pressure(p)`` updates the load items to pressure p (Pa).
    on_converged : callable
        ``on_converged(p, field, newton_result)`` at each requested pressure.
    first_step_Pa, min_step_Pa, max_step_Pa : float
        Initial, smallest and largest pressure increment (Pa). Defaults: p_max/16, p_max/2000, p_max/8.
    progress : callable or None
        ``progress(p)`` after every converged increment.
    solid : felupe.SolidBodyNearlyIncompressible, a list of them, or None
        Their element-wise p and J_bar are restored with the displacement after a failed increment.
    start_Pa : float
        Pressure (Pa) of the converged state the ramp starts from (the field and the bodies' element
        states hold it). The predictor's history starts there: a ramp continued with other supports (a
        stop switched on at contact) extrapolates only states that satisfy them.

    Returns
    -------
    dict
        ``increments``, ``iterations``, ``cutbacks`` (counts over the ramp).
    """
    import felupe as fem

    targets = np.asarray(pressures_Pa, float)
    if targets.size and targets[0] <= start_Pa:
        raise ParameterError("pressures_Pa", float(targets[0]), f"above the start pressure {start_Pa:g} Pa")
    pmax = float(targets[-1])
    step = float(first_step_Pa or pmax / 16.0)
    min_step = float(min_step_Pa or pmax / 2000.0)
    max_step = float(max_step_Pa or pmax / 8.0)
    u = field[0].values
    p_now = float(start_Pa)
    hist_p = [p_now]
    hist_u = [u.copy()]
    stats = {"increments": 0, "iterations": 0, "cutbacks": 0}
    solids = [] if solid is None else (list(solid) if isinstance(solid, (list, tuple)) else [solid])
    for target in targets:
        while p_now < target - 1e-9 * pmax:
            p_next = min(p_now + step, target)
            if target - p_next < 0.25 * step:  # no sliver increment before an output pressure
                p_next = target
            saved = [b.checkpoint() for b in solids]
            # the wall's element p and J_bar stay at the last converged state: its linearised update from
            # the predicted displacement is the consistent one (re-initialising J_bar = v/V from an
            # extrapolated shape would turn its small volume error into K dJ, a large pressure error)
            field[0].values[:] = _predict(hist_p, hist_u, p_next)
            set_pressure(p_next)
            # the prescribed values stay those of the start state; felupe resets dof0 to ext0, and to zero
            # when ext0 is None (which would drag a stop switched on away from the origin back to it)
            ext0 = hist_u[-1].ravel()[dof0]
            try:
                # a trial that inverts an element (a predictor or Newton step too large, J < 0 somewhere)
                # makes felupe's J**(-2/3) NaN with numpy's "invalid value encountered in power"; that NaN
                # is what fails the increment here (the solver's and the result's finiteness checks), which
                # is then cut back: an expected event of the step control, not a fault to print
                with np.errstate(invalid="ignore", divide="ignore"):
                    res = fem.newtonraphson(
                        items=items,
                        x0=field,
                        dof1=dof1,
                        dof0=dof0,
                        ext0=ext0,
                        tol=tol,
                        maxiter=maxiter,
                        solver=_solver,
                        verbose=0,
                    )
                ok = bool(res.success) and np.all(np.isfinite(res.x[0].values))
            except (fem.NewtonConvergenceError, ValueError, FloatingPointError, np.linalg.LinAlgError):
                ok, res = False, None
            if not ok:
                stats["cutbacks"] += 1
                field[0].values[:] = hist_u[-1]
                for b, ck in zip(solids, saved):
                    b.restore(ck)
                field[0].values[:] = hist_u[-1]
                set_pressure(p_now)
                step *= 0.5
                if step < min_step:
                    raise ModelError(
                        f"the FEM did not converge beyond {p_now:g} Pa (pressure step cut back below "
                        f"{min_step:g} Pa on the way to {target:g} Pa)"
                    )
                continue
            field[0].values[:] = res.x[0].values
            p_now = p_next
            stats["increments"] += 1
            stats["iterations"] += int(res.iterations)
            hist_p.append(p_now)
            hist_u.append(field[0].values.copy())
            if len(hist_p) > 3:
                hist_p.pop(0)
                hist_u.pop(0)
            if res.iterations <= GROW_BELOW:
                step = min(step * 1.5, max_step)
            if progress is not None:
                progress(p_now)
        on_converged(float(target), field, None)
    return stats


def _predict(hist_p, hist_u, p):
    """Lagrange extrapolation of the displacement to pressure ``p`` from the last (up to) three states."""
    n = len(hist_p)
    if n == 1:
        return hist_u[0]
    pts = list(zip(hist_p, hist_u))[-3:]
    out = np.zeros_like(hist_u[-1])
    for i, (pi, ui) in enumerate(pts):
        w = 1.0
        for j, (pj, _) in enumerate(pts):
            if j != i:
                w *= (p - pj) / (pi - pj)
        out += w * ui
    return out
