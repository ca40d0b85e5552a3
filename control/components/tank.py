"""Tank (1 of the paper's Fig. 1b): the vented 0.5 l reservoir the LP valve drains into and the pump draws
from.

Paper (Section II-B): "The size of the tank 1 is 0.5 l". Vented to atmosphere, so its pressure is the
constant ``p_T`` (0 Pa gauge by default; the LP valve's outlet). Its fluid volume follows the two flows
through its ports, and an empty tank delivers nothing to the pump::

    dV_T/dt = Q_LP - Q_P,        Q_P = 0 while V_T <= 0
"""

from __future__ import annotations

from numba import njit

from control.layout import Field, Layout

#: the tank's compiled parameter
PARAMETERS = Layout("tank", [Field("pressure", "Pa", 0.0, "tank (return) pressure p_T, gauge: vented")])
#: the tank's state
STATE = Layout("tank state", [Field("volume", "m^3", None, "fluid in the tank V_T (DriveParams.tank_fill_m3)")])


@njit(cache=True, inline="always")
def tank_step(v_t, q_lp, q_p, dt):
    """Tank volume (m^3) after one Euler step of ``dV_T/dt = Q_LP - Q_P``.

    Examples
    --------
    >>> print(f"{tank_step(1e-4, 0.0, 1e-6, 1e-4):.6g}")  # 1e-4 - 1e-6 x 1e-4
    9.99999e-05
    """
    return v_t + (q_lp - q_p) * dt


@njit(cache=True, inline="always")
def tank_supplies(v_t):
    """Whether the pump can draw from the tank (it holds fluid).

    Examples
    --------
    >>> tank_supplies(1e-4), tank_supplies(0.0)
    (True, False)
    """
    return v_t > 0.0
