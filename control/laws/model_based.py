"""Model-based open-loop pressure control (paper, Section III-C): the choice among three valve combinations.

Paper: "The anticipated fluid volume passed through the valves is calculated for each time step (sampling
period). The assumption is that each the supply pressure, tank pressure, and the pressure inside the tube
remain constant during the sampling period. [...] the estimated error in the pressure is calculated for
every feasible control combination: 1) HP-valve OFF and LP-valve OFF, 2) HP-valve ON and LP-valve OFF, and
3) HP-valve OFF and LP-valve ON. The control combination which minimizes the error between the desired and
estimated pressure is then fed to the system. In addition, a tolerance value for the pressure error can be
used to avoid excessive valve switchings. Finally, the new values for the actuator pressure and fluid
volume are estimated in order to be used during the next time step." With the controller's own model
(flow factors, the actuator's p(V), assumed supply and tank pressures) and period ``T``::

    dV_HP = Kv_HP Q1(p_S, p_hat) T,   dV_LP = Kv_LP Q1(p_hat, p_T) T         (eq. 1 with Kv = 1: Q1)
    p_pred(c) = f(V_hat + dV_c),   c in {closed: 0, HP: +dV_HP, LP: -dV_LP}
    c* = 0 if |p_ref - p_hat| <= tol, else argmin_c |p_ref - p_pred(c)| (ties keep the earlier: closed first)
    V_hat <- V_hat + dV_c*,   p_hat <- f(V_hat)

The controller never measures the pressure; ``p_hat`` is its estimate. Its settings and state, as the
compiled loop holds them (:func:`control.plant.loop.mbc_decide`), are declared in :data:`PARAMETERS` and
:data:`STATE`.
"""

from __future__ import annotations

from numba import njit

from control.components.actuator import actuator_node, actuator_pressure
from control.components.orifice import orifice_q
from control.layout import Field, Layout
from hea_core import paper
from hea_core.numbacache import dependency_cache

#: the controller's model and settings (the defaults of :class:`control.controllers.mbc.MBCParams`)
PARAMETERS = Layout(
    "model-based controller",
    [
        Field("kv_hp", "m^3/(s sqrt(Pa))", None, "HP flow factor the controller presumes"),
        Field("kv_lp", "m^3/(s sqrt(Pa))", None, "LP flow factor the controller presumes"),
        Field("p_tr", "Pa", 1000.0, "transition pressure of the controller's eq. (1)"),
        Field("supply", "Pa", 575e3, "supply pressure it assumes (the middle of the switch's band)"),
        Field("tank", "Pa", 0.0, "tank pressure it assumes"),
        Field("tolerance", "Pa", paper.MBC_TOLERANCE_PA, "hold tolerance tol, 10 kPa (paper)"),
        Field("use_measured_supply", "1", 0.0, "1: use the plant's supply pressure instead of the assumed"),
        Field("period", "s", paper.MIN_VALVE_COMMAND_S, "decision period T, 5 ms (paper)"),
    ],
)
#: the controller's state between decisions
STATE = Layout(
    "model-based controller state",
    [
        Field("v_hat", "m^3", 0.0, "the volume it believes the actuator holds"),
        Field("p_hat", "Pa", 0.0, "its pressure estimate f(V_hat)"),
        Field("u_hp", "1", 0.0, "HP command of the current decision"),
        Field("u_lp", "1", 0.0, "LP command of the current decision"),
        Field("tick", "1", 0.0, "ticks since the start (decides when tick % decim == 0)"),
    ],
)

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))


@njit(cache=CACHE)
def model_based_step(p_ref, v_hat, p_hat, p_s, p_t, kv_hp, kv_lp, p_tr, T, tol, v_tab, p_tab):
    """One decision (module docstring): returns ``(choice, V_hat, p_hat)``, choice 0 closed, 1 HP, 2 LP.

    It inlines the orifice and actuator laws of other modules, so its disk cache is stamped by every
    source file of ``control`` and ``hea_core`` (:func:`hea_core.numbacache.dependency_cache`).

    Examples
    --------
    The paper's C_A, both Kv = 1.12e-8, supply 575 kPa, T = 5 ms, tol = 10 kPa, estimate at 200 kPa. Toward
    250 kPa the HP valve opens: 1.12e-8 sqrt(375e3) 5e-3 = 3.43e-8 m^3 raise the estimate by 11.3 kPa.
    Toward 205 kPa (inside the tolerance) both stay closed; toward 150 kPa the LP valve opens:

    >>> from control.components.actuator import linear_table
    >>> v_tab, p_tab = linear_table(3.3e11)
    >>> v0 = 200e3 / 3.3e11
    >>> choice, v, p = model_based_step(250e3, v0, 200e3, 575e3, 0.0, 1.12e-8, 1.12e-8, 1e3, 5e-3, 10e3, v_tab, p_tab)
    >>> choice, round(p)
    (1, 211317)
    >>> args = (v0, 200e3, 575e3, 0.0, 1.12e-8, 1.12e-8, 1e3, 5e-3, 10e3, v_tab, p_tab)
    >>> model_based_step(205e3, *args)[0], model_based_step(150e3, *args)[0]
    (0, 2)
    """
    q_hp = kv_hp * orifice_q(1.0, p_s, p_hat, p_tr)
    q_lp = kv_lp * orifice_q(1.0, p_hat, p_t, p_tr)
    choice = 0
    err = abs(p_ref - p_hat)
    if err > tol:
        best = err
        p1, _ = actuator_pressure(v_hat + q_hp * T, v_tab, p_tab, 0.0)
        if abs(p_ref - p1) < best:
            best = abs(p_ref - p1)
            choice = 1
        p2, _ = actuator_pressure(v_hat - q_lp * T, v_tab, p_tab, 0.0)
        if abs(p_ref - p2) < best:
            choice = 2
    q_in = q_hp if choice == 1 else 0.0
    q_out = q_lp if choice == 2 else 0.0
    v_hat, p_hat, _ = actuator_node(v_hat, p_hat, 0.0, q_in, q_out, T, v_tab, p_tab)
    return choice, v_hat, p_hat
