"""Everything ``rig`` takes from ``control``, in one module (a move inside control changes this file only).

The emulator runs control's drive plant (:class:`control.plant.drive.Drive`: pump, pressure switch,
accumulator, both valves with armature dynamics, the actuator's p(V)) and its hysteresis of the tip; the host
runtime runs control's laws (model-based pressure control, the switching law with its modulation, the PI
law, the Kalman update) -- the same functions the offline simulation runs.
"""

from __future__ import annotations

import numpy as np

from control.components.actuator import actuator_pressure
from control.controllers.mbc import MBCParams, chirp_reference
from control.controllers.position import CascadeController, SwitchingController
from control.formats.designfile import load_actuator
from control.laws.kalman import kalman_update
from control.laws.model_based import model_based_step
from control.laws.pi import pi_step
from control.laws.switching import switching_law
from control.models.actuator import Actuator, paper_actuator
from control.models.hysteresis import PIHysteresis, default_pi
from control.plant import loop as plant
from control.plant.drive import Drive
from control.plant.params import DriveParams
from control.scenarios.common import linearised
from control.scenarios.position import default_targets, switching_controller
from control.scenarios.run import run_scenario

__all__ = [
    "Actuator",
    "CascadeController",
    "Drive",
    "DriveParams",
    "MBCParams",
    "PIHysteresis",
    "SwitchingController",
    "actuator_for",
    "chirp_reference",
    "default_pi",
    "default_targets",
    "kalman_update",
    "linearised",
    "model_based_step",
    "pi_step",
    "run_scenario",
    "switching_controller",
    "switching_law",
]


def actuator_for(design=None) -> Actuator:
    """The actuator of a design.json, or the paper's linear C_A without one."""
    return paper_actuator() if design is None else load_actuator(design)


class PlantState:
    """Reads and nudges a :class:`Drive`'s state by name (the emulator's leak and overpressure faults)."""

    def __init__(self, drive: Drive):
        self.drive = drive

    @property
    def actuator_Pa(self) -> float:
        return float(self.drive.x[plant.X.actuator_pressure])

    @property
    def supply_Pa(self) -> float:
        return float(self.drive.x[plant.X.supply_pressure])

    def add_volume(self, dv_m3: float) -> None:
        """Add (or, negative, remove) fluid from the actuator outside the valves, keeping p = f(V)."""
        x = self.drive.x
        X, d = plant.X, self.drive
        x[X.actuator_volume] += dv_m3
        x[X.actuator_pressure], x[X.actuator_table_index] = actuator_pressure(
            x[X.actuator_volume], d.table_volume, d.table_pressure, x[X.actuator_table_index]
        )

    def volume_at(self, p_Pa: float) -> float:
        return float(np.interp(p_Pa, self.drive.table_pressure, self.drive.table_volume))

    @property
    def volume_m3(self) -> float:
        return float(self.drive.x[plant.X.actuator_volume])

    def run(self, bits_hp: int, bits_lp: int, n: int, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """``n`` sub-steps of ``dt_s`` with the valve commands held: (actuator Pa, supply Pa) at each end."""
        cmd = np.empty((n, 2))
        cmd[:, 0] = bits_hp
        cmd[:, 1] = bits_lp
        log = self.drive.run_commands(cmd, dt_s, check=False)
        return log[:, plant.L.pressure_Pa].copy(), log[:, plant.L.supply_Pa].copy()
