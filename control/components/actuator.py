"""The actuator port (8 of the paper's Fig. 1b): the tube's pressure from its fluid volume, and its node.

Paper (Section III-A): "The volume flow for the actuator is calculated as a sum of flows: Q_A = Q_HP +
Q_LP. This volume flow is further integrated over time to achieve the fluid volume inside the actuator.
The used actuator model is a linear function: p_A = C_A V_A" with C_A = 3.3e11 Pa/m^3. With a design, the
tube's own p(V) (``design.json`` ``tables.volume_m3`` against ``pressure_Pa``, nonlinear) replaces it::

    dV_A/dt = Q_HP - Q_LP                                  (node; Q_LP counted positive out to the tank)
    p_A = C_A V_A                                          (paper)
    p_A = f(V_A), piecewise linear in a table, extrapolated with the end segments' slopes   (design)

The paper's law *is* the two-point table ``V = [0, p_max / C_A]``, ``p = [0, p_max]``: with linear
extrapolation it gives ``C_A V_A`` exactly for every ``V_A`` (:func:`linear_table`), so one compiled law
(:func:`actuator_pressure`) serves both.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from control.layout import Field, Layout

#: the actuator port's state
STATE = Layout(
    "actuator state",
    [
        Field("volume", "m^3", 0.0, "added volume V_A"),
        Field("pressure", "Pa", 0.0, "actuator pressure p_A = f(V_A), gauge"),
        Field("table_index", "1", 0.0, "segment of the p(V) table the last lookup ended in (a search hint)"),
    ],
)


@njit(cache=True, inline="always")
def actuator_pressure(v, v_tab, p_tab, hint):
    """``p_A = f(V_A)`` (Pa) at added volume ``v`` (m^3): piecewise linear in ``(v_tab, p_tab)`` with linear
    extrapolation; ``hint`` is the last segment index (warm start). Returns ``(p, segment)``.

    Examples
    --------
    The paper's ``p_A = C_A V_A`` (C_A = 3.3e11 Pa/m^3) as a table: 1e-7 m^3 gives 33 kPa, and past the
    table's end (3e-6 m^3 > 2.12e-6) the extrapolation keeps the law, 990 kPa:

    >>> v_tab, p_tab = linear_table(3.3e11)
    >>> actuator_pressure(1e-7, v_tab, p_tab, 0.0), actuator_pressure(3e-6, v_tab, p_tab, 0.0)
    ((33000.0, 0), (990000.0, 0))
    """
    n = v_tab.shape[0]
    i = int(hint)
    if i < 0:
        i = 0
    if i > n - 2:
        i = n - 2
    while i > 0 and v < v_tab[i]:
        i -= 1
    while i < n - 2 and v > v_tab[i + 1]:
        i += 1
    s = (p_tab[i + 1] - p_tab[i]) / (v_tab[i + 1] - v_tab[i])
    return p_tab[i] + s * (v - v_tab[i]), i


@njit(cache=True, inline="always")
def actuator_node(v_a, p_a, hint, q_hp, q_lp, dt, v_tab, p_tab):
    """One Euler step of ``dV_A/dt = Q_HP - Q_LP`` and the pressure ``p_A = f(V_A)``; returns
    ``(V_A, p_A, segment)``. No net flow, no change (the pressure is not recomputed).

    Examples
    --------
    1e-6 m^3/s in for 0.1 ms adds 1e-10 m^3 to 1e-7 m^3: 3.3e11 x 1.001e-7 = 33033 Pa:

    >>> v_tab, p_tab = linear_table(3.3e11)
    >>> v, p, _ = actuator_node(1e-7, 3.3e4, 0.0, 1e-6, 0.0, 1e-4, v_tab, p_tab)
    >>> print(f"{v:.4g} {p:.6g}")
    1.001e-07 33033
    """
    dv = (q_hp - q_lp) * dt
    if dv == 0.0:
        return v_a, p_a, hint
    v_a += dv
    p_a, hint = actuator_pressure(v_a, v_tab, p_tab, hint)
    return v_a, p_a, hint


def linear_table(c_a_Pa_per_m3: float, p_max_Pa: float = 700e3):
    """The paper's ``p_A = C_A V_A`` as the two-point table ``(volume_m3, pressure_Pa)`` (exact everywhere
    with the table's linear extrapolation).

    Examples
    --------
    >>> v_tab, p_tab = linear_table(3.3e11)
    >>> print(f"{v_tab[1]:.4g}", p_tab.tolist())  # 700 kPa / 3.3e11
    2.121e-06 [0.0, 700000.0]
    """
    return np.array([0.0, p_max_Pa / c_a_Pa_per_m3]), np.array([0.0, p_max_Pa])
