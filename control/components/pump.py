"""Diaphragm pump on a DC motor: the drive's power unit (pump 2 and motor 3 of the paper's Fig. 1b).

Paper (Section II-B): a diaphragm pump driven by a 12 V DC motor of 36 W maximum power, 3.6 l/min maximum
flow. Model (assumed; the paper gives no pump curve)::

    Q_P = s max(0, min(Q_max (1 - p_S / p_stall),  eta P_max / p_S))          (m^3/s)
    ds/dt = (sw - s) / tau                                                     (motor speed, 0..1)

``s`` is the motor speed relative to full speed, ``sw`` the pressure switch's state (1 on, 0 off,
:mod:`control.components.pressure_switch`), ``p_S`` the supply pressure (gauge). The first term is the
falling line of a positive-displacement diaphragm pump whose delivery leaks to zero at ``p_stall``; the
second caps the hydraulic power ``Q p`` at the motor's ``eta P_max``. The speed lag is integrated exactly
over a step ``dt``: ``s <- sw + (s - sw) alpha`` with ``alpha = exp(-dt / tau)`` (:func:`motor_alpha`).
"""

from __future__ import annotations

import math

from numba import njit

from control.layout import Field, Layout
from hea_core import paper

#: the pump's and motor's compiled parameters
PARAMETERS = Layout(
    "pump",
    [
        Field("q_max", "m^3/s", paper.PUMP_Q_MAX_M3_PER_S, "free-flow delivery Q_max, 3.6 l/min (paper)"),
        Field("p_stall", "Pa", 1.2e6, "pressure p_stall at which the delivery falls to zero (assumed)"),
        Field("p_hyd", "W", None, "hydraulic power cap eta P_max (DriveParams: motor_power_W * pump_efficiency)"),
        Field("motor_tau", "s", 0.05, "motor speed time constant tau (assumed)"),
    ],
)
#: the motor's state
STATE = Layout("motor", [Field("speed", "1", 0.0, "motor speed s relative to full speed")])


@njit(cache=True, inline="always")
def pump_flow(speed, p_s, q_max, p_stall, p_hyd):
    """Delivery ``Q_P = s max(0, min(Q_max (1 - p_S/p_stall), P_hyd / p_S))`` (m^3/s), ``P_hyd = eta P_max``.

    Examples
    --------
    At 500 kPa the pump line gives 6e-5 (1 - 5/12) = 3.5e-5 m^3/s, below the 21.6 W cap (4.32e-5); with a
    10 W cap the power limits it to 10 / 5e5 = 2e-5:

    >>> pump_flow(1.0, 5e5, 6e-5, 1.2e6, 21.6), pump_flow(1.0, 5e5, 6e-5, 1.2e6, 10.0)
    (3.5e-05, 2e-05)
    """
    q1 = q_max * (1.0 - p_s / p_stall)
    q2 = p_hyd / max(p_s, 1.0)
    return speed * max(0.0, min(q1, q2))


@njit(cache=True, inline="always")
def motor_speed(speed, sw, alpha):
    """Speed after one step of ``ds/dt = (sw - s)/tau``: ``sw + (s - sw) alpha``, ``alpha = exp(-dt/tau)``.

    Within 1e-4 of its end speed the motor is taken as there (a coasting pump at 0.01 % of full delivery
    moves < 0.1 kPa in the accumulator), which lets the plant stop updating the supply node sooner.

    Examples
    --------
    >>> round(motor_speed(0.5, 1.0, 0.99), 12)  # 1 + (0.5 - 1) 0.99
    0.505
    """
    if speed == sw:
        return speed
    s = sw + (speed - sw) * alpha
    if abs(s - sw) < 1e-4:
        s = sw
    return s


def motor_alpha(dt_s: float, tau_s: float) -> float:
    """Decay factor ``exp(-dt/tau)`` of the motor speed over one step.

    Examples
    --------
    >>> round(motor_alpha(1e-4, 0.05), 9)  # exp(-0.002)
    0.998001999
    """
    return math.exp(-dt_s / tau_s)
