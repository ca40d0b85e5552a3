"""Orifice of an on/off valve: the paper's eq. (1), turbulent with a laminar patch.

Equation (Momeni Kelageri et al., "Design, Fabrication and Control of an Hydraulic Elastomer Actuator",
eq. 1, after the paper's reference Ellman 1999)::

    Q = op Kv sgn(dp) sqrt(|dp|)                          |dp| >  p_tr
    Q = op Kv dp / (2 sqrt(p_tr)) (3 - |dp| / p_tr)       |dp| <= p_tr

with ``dp = p1 - p2`` (Pa), ``Kv`` the flow factor (m^3 / (s sqrt(Pa))), ``op`` in [0, 1] and ``p_tr`` the
transition pressure (Pa). At ``|dp| = p_tr`` both branches give ``Kv sqrt(p_tr)`` and both slopes are
``Kv / (2 sqrt(p_tr))``: the function is C1 (the second derivative jumps). The slope at ``dp = 0`` is
``1.5 Kv / sqrt(p_tr)``, the largest anywhere; a smaller ``p_tr`` is closer to the ideal square root but
makes the equations stiffer: with an actuator compliance ``C_A`` the fastest time constant is
``sqrt(p_tr) / (1.5 Kv C_A)`` (about 5.7 ms for p_tr = 1 kPa, Kv = 1.1e-8, C_A = 3.3e11), which the
explicit fixed-step loop must resolve.

The flow factor of a sharp-edged orifice (any fluid-power text, e.g. Merritt 1967, *Hydraulic Control
Systems*, ch. 3)::

    Kv = Cd A sqrt(2 / rho),   A = pi d^2 / 4

For the paper's 0.7 mm orifices with Cd = 0.65 and water (rho = 998 kg/m^3): Kv = 1.12e-8. A sharp-edged
orifice has Cd of about 0.61; a short rounded valve seat reaches about 0.8 at high Reynolds number
(Merritt 1967, Fig. 3-2; Idelchik 1986, *Handbook of Hydraulic Resistance*, diagram 4-12). Larger values
describe no real valve seat, so :func:`kv_from_orifice` refuses Cd above :data:`CD_MAX`.

Compiled law: :func:`orifice_q` (one pair of pressures, ``op = 1``), which the plant, the model-based
controller and the identifier inline; :func:`orifice_flow` is its vectorised front end for people.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from control.layout import Field, Layout
from hea_core.errors import ParameterError

#: the valve paths' compiled parameters (the flow factors come from :class:`control.plant.params.DriveParams`)
PARAMETERS = Layout(
    "orifices",
    [
        Field("kv_hp", "m^3/(s sqrt(Pa))", None, "flow factor of the HP path (supply -> actuator)"),
        Field("kv_lp", "m^3/(s sqrt(Pa))", None, "flow factor of the LP path (actuator -> tank)"),
        Field("p_tr", "Pa", 1000.0, "laminar-turbulent transition pressure of eq. (1) (numerical setting)"),
    ],
)

#: largest discharge coefficient of a real valve seat (a rounded short orifice at high Reynolds number)
CD_MAX = 0.8


def kv_from_orifice(diameter_m: float, cd: float = 0.65, rho_kg_per_m3: float = 998.0) -> float:
    """Flow factor ``Kv = Cd (pi d^2 / 4) sqrt(2 / rho)`` in m^3 / (s sqrt(Pa)).

    Parameters
    ----------
    diameter_m : float
        Orifice diameter (m), > 0.
    cd : float
        Discharge coefficient, in (0, 0.8] (:data:`CD_MAX`; see the module docstring).
    rho_kg_per_m3 : float
        Fluid density (kg/m^3), > 0.

    Examples
    --------
    The paper's 0.7 mm seat with Cd = 0.65 and water: 0.65 pi (0.7e-3)^2 / 4 sqrt(2 / 998) = 1.12e-8, and
    :func:`cd_from_kv` takes it back:

    >>> kv = kv_from_orifice(0.7e-3, 0.65, 998.0)
    >>> print(f"{kv:.4g}", round(cd_from_kv(kv, 0.7e-3), 12))
    1.12e-08 0.65
    """
    if not (math.isfinite(diameter_m) and diameter_m > 0):
        raise ParameterError("diameter_m", diameter_m, "> 0")
    if not (math.isfinite(cd) and 0 < cd <= CD_MAX):
        raise ParameterError("cd", cd, f"in (0, {CD_MAX}] (no real valve seat discharges more)")
    if not (math.isfinite(rho_kg_per_m3) and rho_kg_per_m3 > 0):
        raise ParameterError("rho_kg_per_m3", rho_kg_per_m3, "> 0")
    return cd * math.pi * diameter_m**2 / 4.0 * math.sqrt(2.0 / rho_kg_per_m3)


def cd_from_kv(kv: float, diameter_m: float, rho_kg_per_m3: float = 998.0) -> float:
    """The discharge coefficient a flow factor implies for an orifice of ``diameter_m`` (inverse of
    :func:`kv_from_orifice`, without its range check: used to say whether a fitted Kv is physical).

    Examples
    --------
    The paper's +58 % on the LP path's Kv, put on the 0.7 mm seat, would need Cd = 0.65 x 1.58 = 1.03:

    >>> round(cd_from_kv(1.58 * kv_from_orifice(0.7e-3, 0.65), 0.7e-3), 3)
    1.027
    """
    return kv / (math.pi * diameter_m**2 / 4.0 * math.sqrt(2.0 / rho_kg_per_m3))


@njit(cache=True, inline="always")
def orifice_q(kv, p1, p2, p_tr):
    """Eq. (1) with ``op = 1``: volume flow (m^3/s) from port 1 to port 2 (compiled; no argument checks).

    ``Q = Kv sgn(dp) sqrt(|dp|)`` for ``|dp| > p_tr``, else ``Q = Kv dp (3 - |dp|/p_tr) / (2 sqrt(p_tr))``.

    Examples
    --------
    40 kPa across Kv = 1e-8 passes 1e-8 sqrt(4e4) = 2e-6 m^3/s, the other way round -2e-6; 500 Pa (half of
    p_tr = 1 kPa) passes 1e-8 500 (3 - 0.5) / (2 sqrt(1000)) = 1.976e-7:

    >>> orifice_q(1e-8, 140e3, 100e3, 1e3), orifice_q(1e-8, 100e3, 140e3, 1e3)
    (2e-06, -2e-06)
    >>> print(f"{orifice_q(1e-8, 100.5e3, 100e3, 1e3):.4g}")
    1.976e-07
    """
    dp = p1 - p2
    adp = abs(dp)
    if adp > p_tr:
        q = kv * math.sqrt(adp)
        return q if dp > 0 else -q
    return kv * dp / (2.0 * math.sqrt(p_tr)) * (3.0 - adp / p_tr)


@njit(cache=True)
def _orifice_many(kv, p1, p2, p_tr, op, out):
    for i in range(out.shape[0]):
        out[i] = op[i] * orifice_q(kv[i], p1[i], p2[i], p_tr)


def orifice_flow(kv, p1, p2, p_tr, op=1.0):
    """Volume flow (m^3/s) from port 1 to port 2 by the paper's eq. (1); vectorised over the arguments.

    Evaluates the compiled :func:`orifice_q` (the plant's own law) element by element.

    Parameters
    ----------
    kv : float or array
        Flow factor (m^3 / (s sqrt(Pa))), >= 0.
    p1, p2 : float or array
        Upstream and downstream pressures (Pa).
    p_tr : float
        Laminar-turbulent transition pressure (Pa), > 0.
    op : float or array
        Valve opening in [0, 1].

    Examples
    --------
    >>> orifice_flow(1e-8, np.array([140e3, 100e3]), 100e3, 1e3).tolist()
    [2e-06, 0.0]
    """
    if not (np.isfinite(p_tr) and p_tr > 0):
        raise ParameterError("p_tr", p_tr, "> 0 (Pa)")
    kv = np.asarray(kv, dtype=float)
    if np.any(kv < 0) or not np.all(np.isfinite(kv)):
        raise ParameterError("kv", kv.tolist() if kv.ndim else float(kv), ">= 0 and finite")
    op = np.asarray(op, dtype=float)
    if np.any((op < 0) | (op > 1)) or not np.all(np.isfinite(op)):
        raise ParameterError("op", op.tolist() if op.ndim else float(op), "in [0, 1]")
    b = np.broadcast_arrays(kv, np.asarray(p1, dtype=float), np.asarray(p2, dtype=float), op)
    shape = b[0].shape
    flat = [np.ascontiguousarray(a, dtype=float).ravel() for a in b]
    out = np.empty(flat[0].size)
    _orifice_many(flat[0], flat[1], flat[2], float(p_tr), flat[3], out)
    return float(out[0]) if not shape else out.reshape(shape)


def orifice_dflow_ddp(kv, dp, p_tr):
    """Analytic derivative dQ/d(dp) of eq. (1) with op = 1 (m^3 / (s Pa)); used by the C1 test.

    Examples
    --------
    Both branches give Kv / (2 sqrt(p_tr)) at the transition, and 1.5 Kv / sqrt(p_tr) at dp = 0:

    >>> (orifice_dflow_ddp(1e-8, [0.0, 1e3], 1e3) * 1e3**0.5 / 1e-8).round(12).tolist()
    [1.5, 0.5]
    """
    dp = np.asarray(dp, dtype=float)
    adp = np.abs(dp)
    with np.errstate(divide="ignore"):
        turb = kv / (2.0 * np.sqrt(np.where(adp > 0, adp, 1.0)))
    lam = kv / (2.0 * np.sqrt(p_tr)) * (3.0 - 2.0 * adp / p_tr)
    return np.where(adp > p_tr, turb, lam)
