"""Linear interpolation in a table, held at its ends, compiled: what ``numpy.interp`` gives for one point,
without numba's costly compile of ``np.interp``. Shared by the kernels that look a value up in a table
inside their loops (:mod:`control.controllers.position_kernel`, :mod:`actuator_design.elastica_kernel`)."""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def interp_held(x, xp, fp):
    """``fp`` at ``x`` by linear interpolation on increasing ``xp`` (1-D arrays), ``fp[0]`` / ``fp[-1]``
    outside (bisection: O(log n))."""
    n = xp.shape[0]
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xp[mid] <= x:
            lo = mid
        else:
            hi = mid
    return fp[lo] + (fp[hi] - fp[lo]) * (x - xp[lo]) / (xp[hi] - xp[lo])
