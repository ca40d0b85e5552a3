"""The actuator as the drive sees it: pressure from added volume, and tip pose from pressure.

Two sources:

* **paper** (no design): the paper's linear model ``p_A = C_A V_A`` with ``C_A = 3.3e11 Pa/m^3``
  (Section III-A) and a *documented assumed* tip map, since the paper gives none in closed form: the
  bending angle grows linearly with pressure, ``theta = theta_ref p / p_ref`` with 90 deg at 300 kPa, on a
  constant-curvature arc of the paper's length L = 0.17 m.
* **design.json** (:func:`from_design`): the chosen design's tabulated ``p(dV)`` (nonlinear) and its
  ``angle_rad``, ``tip_x_m``, ``tip_y_m`` against pressure, plus payload tables when present.

Constant-curvature arc (base frame: x along the straight tube, y toward the bending side)::

    x = L sin(theta) / theta,   y = L (1 - cos(theta)) / theta

Tip payload without a design table: gravity along -y at the tip (tube mounted with its straight axis
horizontal, bending upward), small-load rotation of the tip of the constant-curvature arc. The weight
F = m g has the lever arm x_tip - x(s) at arc position s, so integrating M/EI along the arc
(x(s) = sin(k s)/k, k = theta/L)::

    theta_loaded = theta - F L^2 / (E I) * [sin(theta)/theta - (1 - cos(theta))/theta^2],
    I = pi (r_out^4 - r_in^4) / 4

which is the straight cantilever's F L^2 / (2 EI) at theta -> 0 (Timoshenko & Gere) and 0.231 F L^2/EI
at 90 deg.

with E = 1.5 MPa (Gent's Shore A relation at PDMS's 37 Shore A; assumed) and the paper's radii 8/5 mm.
Hysteresis acts on pressure before the tip map (:mod:`control.hysteresis`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from control.params import C_A_PAPER
from hea_core import paper
from hea_core.errors import ParameterError

G = paper.G_STANDARD


@dataclass(frozen=True)
class Actuator:
    """Tabulated actuator. Arrays are SI; interpolation is linear, extrapolation uses the end slopes.

    Attributes
    ----------
    volume_m3, pressure_Pa : p(dV) table, dV the volume added over the unpressurised bore (increasing).
    tip_pressure_Pa : pressure grid of the tip tables (increasing, starts at 0).
    angle_rad, tip_x_m, tip_y_m : unloaded tip pose against pressure.
    length_m : tube length (m).
    payload_tables : {mass_kg: (pressure_Pa, angle_rad, tip_x_m, tip_y_m)}; outside a table's pressure
        grid the pose is held at the grid's end (no extrapolation of a loaded elastica).
    bending_stiffness_Nm2 : EI for the payload correction when no table covers the mass.
    source : where the model came from ("paper linear C_A ..." or the design file path).
    """

    volume_m3: np.ndarray
    pressure_Pa: np.ndarray
    tip_pressure_Pa: np.ndarray
    angle_rad: np.ndarray
    tip_x_m: np.ndarray
    tip_y_m: np.ndarray
    length_m: float
    payload_tables: dict = field(default_factory=dict)
    bending_stiffness_Nm2: float = 1.5e6 * math.pi * (paper.R_OUT_M**4 - paper.R_IN_M**4) / 4.0
    source: str = ""

    @property
    def compliance_Pa_per_m3(self) -> float:
        """Mean slope dp/dV of the table (Pa/m^3)."""
        return float((self.pressure_Pa[-1] - self.pressure_Pa[0]) / (self.volume_m3[-1] - self.volume_m3[0]))

    def pressure(self, dV_m3):
        """Pressure (Pa) at added volume ``dV_m3`` (m^3)."""
        return interp_extrap(dV_m3, self.volume_m3, self.pressure_Pa)

    def volume(self, p_Pa):
        """Added volume (m^3) at pressure ``p_Pa`` (the inverse table)."""
        return interp_extrap(p_Pa, self.pressure_Pa, self.volume_m3)

    def tip(self, p_eff_Pa, payload_kg: float = 0.0):
        """(angle_rad, tip_x_m, tip_y_m) at effective pressure ``p_eff_Pa`` with a tip payload (kg)."""
        if not (math.isfinite(payload_kg) and payload_kg >= 0):
            raise ParameterError("payload_kg", payload_kg, ">= 0")
        p = np.clip(np.asarray(p_eff_Pa, dtype=float), self.tip_pressure_Pa[0], self.tip_pressure_Pa[-1])
        key = _payload_key(self.payload_tables, payload_kg)
        if key is not None:
            pg, ang, tx, ty = self.payload_tables[key]
            p = np.asarray(p_eff_Pa, dtype=float)
            return np.interp(p, pg, ang), np.interp(p, pg, tx), np.interp(p, pg, ty)
        theta = np.interp(p, self.tip_pressure_Pa, self.angle_rad)
        if payload_kg == 0.0:
            return (
                theta,
                np.interp(p, self.tip_pressure_Pa, self.tip_x_m),
                np.interp(p, self.tip_pressure_Pa, self.tip_y_m),
            )
        theta = theta - payload_kg * G * self.length_m**2 / self.bending_stiffness_Nm2 * _arc_rotation_factor(theta)
        x, y = arc_tip(theta, self.length_m)
        return theta, x, y

    def pressure_for_tip_y(self, tip_y_m, payload_kg: float = 0.0):
        """Static (hysteresis-free) pressure (Pa) that puts the tip at ``tip_y_m``; the map must be monotone."""
        grid = np.linspace(self.tip_pressure_Pa[0], self.tip_pressure_Pa[-1], 2001)
        _, _, y = self.tip(grid, payload_kg)
        if np.any(np.diff(y) <= 0):
            keep = np.concatenate([[True], np.diff(y) > 0])
            grid, y = grid[keep], y[keep]
        return np.interp(tip_y_m, y, grid)


def _arc_rotation_factor(theta):
    """sin(t)/t - (1 - cos t)/t^2, the tip rotation of an arc per F L^2/EI (1/2 at t = 0, series there)."""
    t = np.asarray(theta, dtype=float)
    small = np.abs(t) < 1e-3
    ts = np.where(small, 1.0, t)
    exact = np.sin(ts) / ts - (1.0 - np.cos(ts)) / ts**2
    return np.where(small, 0.5 - t * t / 8.0, exact)


def _payload_key(tables: dict, mass: float):
    for k in tables:
        if abs(float(k) - mass) <= 1e-9:
            return k
    return None


def arc_tip(theta, length_m):
    """Tip (x, y) of a constant-curvature arc of length ``length_m`` bent by ``theta`` (rad)."""
    th = np.asarray(theta, dtype=float)
    small = np.abs(th) < 1e-6
    ts = np.where(small, 1.0, th)
    x = np.where(small, length_m * (1 - th**2 / 6), length_m * np.sin(ts) / ts)
    y = np.where(small, length_m * th / 2, length_m * (1 - np.cos(ts)) / ts)
    return x, y


def interp_extrap(x, xp, fp):
    """Linear interpolation with linear extrapolation from the end segments."""
    x = np.asarray(x, dtype=float)
    y = np.interp(x, xp, fp)
    lo = x < xp[0]
    hi = x > xp[-1]
    if np.any(lo):
        s = (fp[1] - fp[0]) / (xp[1] - xp[0])
        y = np.where(lo, fp[0] + s * (x - xp[0]), y)
    if np.any(hi):
        s = (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
        y = np.where(hi, fp[-1] + s * (x - xp[-1]), y)
    return float(y) if y.ndim == 0 else y


def paper_actuator(
    C_A_Pa_per_m3: float = C_A_PAPER,
    length_m: float = paper.LENGTH_M,
    theta_ref_rad: float = math.pi / 2,
    p_ref_Pa: float = 300e3,
) -> Actuator:
    """The paper's linear actuator with the assumed linear tip map (see the module docstring)."""
    for name, v in (
        ("C_A_Pa_per_m3", C_A_Pa_per_m3),
        ("length_m", length_m),
        ("theta_ref_rad", theta_ref_rad),
        ("p_ref_Pa", p_ref_Pa),
    ):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(name, v, "> 0")
    pmax = 700e3
    vol = np.array([0.0, pmax / C_A_Pa_per_m3])
    pres = np.array([0.0, pmax])
    pg = np.linspace(0.0, pmax, 141)
    theta = theta_ref_rad * pg / p_ref_Pa
    x, y = arc_tip(theta, length_m)
    return Actuator(
        vol,
        pres,
        pg,
        theta,
        x,
        y,
        length_m,
        source=f"paper linear model p = C_A V, C_A = {C_A_Pa_per_m3:.3g} Pa/m^3; assumed tip map "
        f"theta = {math.degrees(theta_ref_rad):.0f} deg * p / {p_ref_Pa / 1e3:.0f} kPa",
    )
