"""The actuator as the drive sees it: pressure from added volume, and tip pose from pressure.

Two sources:

* **paper** (no design, :func:`paper_actuator`): the paper's linear model ``p_A = C_A V_A`` with
  ``C_A = 3.3e11 Pa/m^3`` (Section III-A) and a *documented assumed* tip map, since the paper gives none in
  closed form: the bending angle grows linearly with pressure, ``theta = theta_ref p / p_ref`` with 90 deg
  at 300 kPa, on the constant-curvature arc of the paper's length L = 0.17 m
  (:func:`actuator_design.kinematics.tip_from_angle`). A tip payload moves that map by the elastica of
  the paper's tube (:mod:`control.models.payload`: bending about the inextensible layer, with self-weight).
* **design.json** (:func:`control.formats.designfile.load_actuator`): the chosen design's tabulated ``p(dV)``
  (nonlinear) and its ``angle_rad``, ``tip_x_m``, ``tip_y_m`` against pressure, plus its payload tables;
  a mass no table covers is solved by the elastica of the design's tube.

Hysteresis acts on pressure before the tip map (:mod:`control.models.hysteresis`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from actuator_design.geometry import Design
from actuator_design.kinematics import tip_from_angle
from control.components.actuator import linear_table
from control.models.payload import delta_table
from control.plant.params import C_A_PAPER
from hea_core import paper
from hea_core.errors import ParameterError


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
        grid the pose is held at the grid's end (no extrapolation of a loaded elastica). Masses asked for
        and not given are computed once by ``payload_model`` and kept here.
    payload_model : ``f(actuator, mass_kg) -> (pressure_Pa, angle_rad, tip_x_m, tip_y_m)`` for other masses
        (:mod:`control.models.payload`), or None (then only the tabulated masses are available).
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
    payload_model: Callable | None = field(default=None, compare=False, repr=False)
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

    def payload_table(self, payload_kg: float):
        """(pressure_Pa, angle_rad, tip_x_m, tip_y_m) with ``payload_kg`` at the tip, or None for no payload
        when the actuator has no table for 0 kg (its unloaded map is then the free one)."""
        if not (math.isfinite(payload_kg) and payload_kg >= 0):
            raise ParameterError("payload_kg", payload_kg, ">= 0")
        for k, tab in self.payload_tables.items():
            if abs(float(k) - payload_kg) <= 1e-9:
                return tab
        if payload_kg == 0.0:
            return None
        if self.payload_model is None:
            have = ", ".join(f"{float(k) * 1e3:g} g" for k in self.payload_tables) or "none"
            raise ParameterError("payload_kg", payload_kg, f"a tabulated tip mass ({have}) for {self.source}")
        tab = self.payload_model(self, float(payload_kg))
        self.payload_tables[float(payload_kg)] = tab
        return tab

    def tip(self, p_eff_Pa, payload_kg: float = 0.0):
        """(angle_rad, tip_x_m, tip_y_m) at effective pressure ``p_eff_Pa`` with a tip payload (kg)."""
        tab = self.payload_table(payload_kg)
        p = np.asarray(p_eff_Pa, dtype=float)
        if tab is not None:
            pg, ang, tx, ty = tab
            return np.interp(p, pg, ang), np.interp(p, pg, tx), np.interp(p, pg, ty)
        pg = self.tip_pressure_Pa
        return np.interp(p, pg, self.angle_rad), np.interp(p, pg, self.tip_x_m), np.interp(p, pg, self.tip_y_m)

    def tip_y_table(self, payload_kg: float = 0.0):
        """(pressure_Pa, tip_y_m) arrays the tip y of :meth:`tip` interpolates (for compiled loops)."""
        tab = self.payload_table(payload_kg)
        if tab is not None:
            return np.ascontiguousarray(tab[0], dtype=float), np.ascontiguousarray(tab[3], dtype=float)
        return np.ascontiguousarray(self.tip_pressure_Pa, dtype=float), np.ascontiguousarray(self.tip_y_m, dtype=float)

    def rising_branch(self, payload_kg: float = 0.0):
        """(pressure_Pa, tip_y_m) of the tip-y map from its first pressure up to its first maximum.

        The tip y rises with pressure only until the tube has curled so far that its tip comes back toward
        the clamp (for the FEM-corrected paper tube near 200 kPa, 139 deg, 122 mm); beyond it the same tip y
        is reached again at a higher pressure and the map's slope changes sign. A position loop on tip y
        works on this branch only: past its end more pressure lowers the tip and the loop feeds back
        positively. Sampled on the table's own pressures plus a 2001-point grid of its range (the map is
        linear between the table's rows, so its maximum is one of them).
        """
        tab = self.payload_table(payload_kg)
        nodes = np.asarray(tab[0] if tab is not None else self.tip_pressure_Pa, dtype=float)
        grid = np.union1d(np.linspace(nodes[0], nodes[-1], 2001), nodes)
        _, _, y = self.tip(grid, payload_kg)
        falls = np.flatnonzero(np.diff(y) < 0)
        end = int(falls[0]) + 1 if falls.size else len(y)
        grid, y = grid[:end], y[:end]
        keep = np.concatenate([[True], np.diff(y) > 0])  # flat stretches (held table ends) drop out
        return grid[keep], y[keep]

    def max_tip_y_pressure(self, payload_kg: float = 0.0) -> float:
        """Pressure (Pa) at the end of :meth:`rising_branch`: the highest a tip-y position loop should ask."""
        return float(self.rising_branch(payload_kg)[0][-1])

    def pressure_for_tip_y(self, tip_y_m, payload_kg: float = 0.0):
        """Static (hysteresis-free) pressure (Pa) that puts the tip at ``tip_y_m`` on :meth:`rising_branch`
        (the inverse is single-valued only there); targets outside the branch's tip-y range get its end
        pressures."""
        grid, y = self.rising_branch(payload_kg)
        return np.interp(tip_y_m, y, grid)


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


def _paper_payload(tube):
    def model(act: Actuator, mass_kg: float):
        ang, x, y = delta_table(tube, act.angle_rad, act.tip_x_m, act.tip_y_m, mass_kg)
        return act.tip_pressure_Pa, ang, x, y

    return model


def paper_actuator(
    C_A_Pa_per_m3: float = C_A_PAPER,
    length_m: float = paper.LENGTH_M,
    theta_ref_rad: float = math.pi / 2,
    p_ref_Pa: float = 300e3,
    tube=None,
) -> Actuator:
    """The paper's linear actuator with the assumed linear tip map (see the module docstring).

    ``tube`` (an :class:`actuator_design.geometry.Design`) is the tube whose elastica moves the map under a
    payload; default the paper's PDMS tube with 240 turns and the given length.
    """
    for name, v in (
        ("C_A_Pa_per_m3", C_A_Pa_per_m3),
        ("length_m", length_m),
        ("theta_ref_rad", theta_ref_rad),
        ("p_ref_Pa", p_ref_Pa),
    ):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(name, v, "> 0")
    if tube is None:
        tube = Design(length_m=length_m)
    pmax = 700e3
    vol, pres = linear_table(C_A_Pa_per_m3, pmax)
    pg = np.linspace(0.0, pmax, 141)
    theta = theta_ref_rad * pg / p_ref_Pa
    x, y = tip_from_angle(theta, length_m)
    return Actuator(
        vol,
        pres,
        pg,
        theta,
        x,
        y,
        length_m,
        payload_model=_paper_payload(tube),
        source=f"paper linear model p = C_A V, C_A = {C_A_Pa_per_m3:.3g} Pa/m^3; assumed tip map "
        f"theta = {math.degrees(theta_ref_rad):.0f} deg * p / {p_ref_Pa / 1e3:.0f} kPa",
    )
