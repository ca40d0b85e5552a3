"""Switching position law (paper, Section III-D, eq. 2): a signum of the position error with a dead band.

Paper: "The controller is a switch that acts like a signum function with sampling time equal to 100 ms,
where the control input is the position error e_P"::

    u =  1    e_P >  threshold          (HP valve on: fill, the tip rises)
    u =  0    |e_P| <= threshold        (both valves closed)
    u = -1    e_P < -threshold          (LP valve on: drain)

with ``e_P = y_target - y_measured``. The paper prints the first case as ``threshold > e_p``; with the
second and third cases that can only mean ``e_p > threshold``, which is what is implemented. The valve
chosen is then modulated within the period (:mod:`control.controllers.modulation`).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def switching_law(error_m, threshold_m):
    """Decision in {-1, 0, 1} for position error ``error_m`` (m) and dead band ``threshold_m`` (m)
    (compiled: the Python loop and the compiled loop of :mod:`control.controllers.position_kernel` call this one).

    Examples
    --------
    Dead band 0.5 mm: 0.6 mm below the target fills, 0.6 mm above drains, 0.2 mm off holds:

    >>> switching_law(0.6e-3, 0.5e-3), switching_law(-0.6e-3, 0.5e-3), switching_law(0.2e-3, 0.5e-3)
    (1, -1, 0)
    """
    if error_m > threshold_m:
        return 1
    if error_m < -threshold_m:
        return -1
    return 0
