"""Pressure switch (4 of the paper's Fig. 1b): limits the supply to about 600 kPa by stopping the motor.

Paper (Section II-B): "the maximum system pressure is limited to about 600 kPa by the pressure switch".
A mechanical pressure switch has a hysteresis band (assumed 50 kPa): it opens the motor circuit when the
supply reaches the upper limit and closes it again only once the supply has fallen to the lower limit::

    sw <- 0   if sw = 1 and p_S >= p_off
    sw <- 1   if sw = 0 and p_S <= p_on = p_off - band
    sw        unchanged otherwise (inside the band the switch remembers its state)

(The paper's only other numbered equation, eq. 2, is the switching *position* law,
:mod:`control.laws.switching`; the pressure switch has no equation in the paper.)
"""

from __future__ import annotations

from numba import njit

from control.layout import Field, Layout
from hea_core import paper

#: the switch's compiled parameters
PARAMETERS = Layout(
    "pressure switch",
    [
        Field("p_off", "Pa", paper.SUPPLY_MAX_PA, "supply pressure p_off that stops the motor, about 600 kPa (paper)"),
        Field("p_on", "Pa", None, "supply pressure p_on that restarts it (DriveParams: p_off - switch_band_Pa)"),
    ],
)
#: the switch's state
STATE = Layout("pressure switch state", [Field("on", "1", 1.0, "1 motor circuit closed, 0 open")])


@njit(cache=True, inline="always")
def switch_state(sw, p_s, p_off, p_on):
    """Switch state (1.0 motor on, 0.0 off) after seeing supply pressure ``p_s`` (Pa); hysteresis band
    ``[p_on, p_off]`` (module docstring).

    Examples
    --------
    Band 550-600 kPa: the running motor stops at 600 kPa; a stopped one stays off inside the band and
    restarts at 550 kPa:

    >>> switch_state(1.0, 6e5, 6e5, 5.5e5), switch_state(0.0, 5.7e5, 6e5, 5.5e5), switch_state(0.0, 5.5e5, 6e5, 5.5e5)
    (0.0, 0.0, 1.0)
    """
    if sw > 0.5:
        if p_s >= p_off:
            return 0.0
        return 1.0
    if p_s <= p_on:
        return 1.0
    return 0.0
