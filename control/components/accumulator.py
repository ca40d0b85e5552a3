"""Supply node: the hydro-pneumatic accumulator (5 of the paper's Fig. 1b) and the supply line.

Paper (Section II-B): "The hydro-pneumatic accumulator 5 is attached to the supply line to store the
hydraulic energy." Model (assumed sizes, :class:`control.plant.params.DriveParams`): a gas-charged accumulator of
gas volume ``V_gas0`` at precharge ``p0``, polytropic gas ``p V^n = const`` (absolute pressures; n = 1.4
adiabatic for fast pulses, 1 isothermal for slow charging), and the line's own compliance ``V_line / beta``.
Fluid enters the accumulator only above its precharge, so the fluid stored at gauge pressure ``p`` is::

    V_S(p) = V_line p / beta + V_gas0 (1 - ((p0 + p_atm) / (p + p_atm))^(1/n))    (second term if p > p0)

The state is the stored volume (so fluid is conserved to rounding); the pressure is its inverse, found by
Newton's method from the previous step's pressure (:func:`supply_pressure`). The node integrates its port
flows, pump in and HP valve out (:func:`supply_node`)::

    dV_S/dt = Q_P - Q_HP
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def supply_volume(p, c_line, v_gas, p_pre_abs, n, p_atm):
    """Fluid stored at gauge pressure ``p`` (m^3) and its derivative dV/dp (m^3/Pa); ``c_line = V_line/beta``
    (m^3/Pa), ``v_gas`` the gas volume at the absolute precharge ``p_pre_abs`` (Pa), exponent ``n``."""
    v = c_line * p
    dv = c_line
    pa = p + p_atm
    if pa > p_pre_abs:
        inv_n = 1.0 / n
        ratio = (p_pre_abs / pa) ** inv_n
        v += v_gas * (1.0 - ratio)
        dv += v_gas * inv_n * ratio / pa
    return v, dv


@njit(cache=True, inline="always")
def supply_pressure(v_s, p_guess, c_line, v_gas, p_pre_abs, n, p_atm):
    """Gauge pressure (Pa) at which the node stores ``v_s`` (inverse of :func:`supply_volume`), by Newton from
    ``p_guess``. From the previous step's pressure one iteration leaves an error of about 1.2e-6 dp^2 / Pa
    (< 0.05 Pa for dp < 200 Pa), which the next step's iteration removes (the volume, not the pressure, is
    the state), so it stops once the correction is below 200 Pa."""
    p = p_guess
    for _ in range(12):
        v, dv = supply_volume(p, c_line, v_gas, p_pre_abs, n, p_atm)
        dp = (v_s - v) / dv
        p += dp
        if abs(dp) < 200.0:
            break
    return p


@njit(cache=True, inline="always")
def supply_node(v_s, p_s, q_p, q_hp, dt, c_line, v_gas, p_pre_abs, n, p_atm):
    """One Euler step of ``dV_S/dt = Q_P - Q_HP``; returns the new (volume, pressure). No flow, no change."""
    if q_p == 0.0 and q_hp == 0.0:
        return v_s, p_s
    v_s += (q_p - q_hp) * dt
    return v_s, supply_pressure(v_s, p_s, c_line, v_gas, p_pre_abs, n, p_atm)
