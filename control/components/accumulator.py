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

from control.layout import Field, Layout

#: the supply node's compiled parameters (assumed sizes)
PARAMETERS = Layout(
    "supply node",
    [
        Field("gas_volume", "m^3", 0.16e-3, "accumulator gas volume V_gas0 at precharge (assumed 0.16 l)"),
        Field("precharge_abs", "Pa", None, "absolute precharge p0 + p_atm (DriveParams: acc_precharge_Pa + p_atm)"),
        Field("polytropic_n", "1", 1.4, "polytropic exponent n of the gas (1.4 adiabatic)"),
        Field("line_compliance", "m^3/Pa", None, "V_line / beta (DriveParams: line_volume_m3 / line_bulk_modulus_Pa)"),
        Field("p_atm", "Pa", 101325.0, "atmospheric pressure"),
    ],
)
#: the supply node's state: the stored volume, and its pressure (the inverse of ``V_S(p)``)
STATE = Layout(
    "supply node state",
    [Field("volume", "m^3", None, "fluid stored V_S"), Field("pressure", "Pa", None, "supply pressure p_S, gauge")],
)


@njit(cache=True, inline="always")
def supply_volume(p, c_line, v_gas, p_pre_abs, n, p_atm):
    """Fluid stored at gauge pressure ``p`` (m^3) and its derivative dV/dp (m^3/Pa); ``c_line = V_line/beta``
    (m^3/Pa), ``v_gas`` the gas volume at the absolute precharge ``p_pre_abs`` (Pa), exponent ``n``.

    Examples
    --------
    The default node (line 20 ml / 0.3 GPa, 0.16 l of gas precharged to 250 kPa gauge): at the precharge
    only the line holds fluid, 6.67e-14 x 2.5e5 = 1.67e-8 m^3; at 600 kPa the gas adds
    0.16e-3 (1 - (351325 / 701325)^(1/1.4)) = 6.23e-5 m^3:

    >>> c_line = 20e-6 / 0.3e9
    >>> print(f"{supply_volume(250e3, c_line, 0.16e-3, 351325.0, 1.4, 101325.0)[0]:.4g}")
    1.667e-08
    >>> print(f"{supply_volume(600e3, c_line, 0.16e-3, 351325.0, 1.4, 101325.0)[0]:.4g}")
    6.239e-05
    """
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
    the state), so it stops once the correction is below 200 Pa.

    Examples
    --------
    The inverse of :func:`supply_volume` from a guess 100 kPa off (to well below a pascal):

    >>> c_line = 20e-6 / 0.3e9
    >>> v, _ = supply_volume(600e3, c_line, 0.16e-3, 351325.0, 1.4, 101325.0)
    >>> round(supply_pressure(v, 5e5, c_line, 0.16e-3, 351325.0, 1.4, 101325.0))
    600000
    """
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
    """One Euler step of ``dV_S/dt = Q_P - Q_HP``; returns the new (volume, pressure). No flow, no change.

    Examples
    --------
    At 500 kPa the node stores dV/dp = 1.3e-10 m^3/Pa, so 1e-9 m^3 more (1e-5 m^3/s for 0.1 ms) raises its
    pressure by about 1e-9 / 1.3e-10 = 7.7 Pa:

    >>> c_line = 20e-6 / 0.3e9
    >>> v, dv = supply_volume(5e5, c_line, 0.16e-3, 351325.0, 1.4, 101325.0)
    >>> v1, p1 = supply_node(v, 5e5, 1e-5, 0.0, 1e-4, c_line, 0.16e-3, 351325.0, 1.4, 101325.0)
    >>> print(f"{dv:.2g} {p1 - 5e5:.2f}")
    1.3e-10 7.72
    """
    if q_p == 0.0 and q_hp == 0.0:
        return v_s, p_s
    v_s += (q_p - q_hp) * dt
    return v_s, supply_pressure(v_s, p_s, c_line, v_gas, p_pre_abs, n, p_atm)
