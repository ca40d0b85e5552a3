"""A drive instance: packed parameters, actuator tables and the explicit state, advanced in chunks.

The compiled loop (:mod:`control.plant.loop`) runs between Python events, so a Python controller or a camera
callable can act at ~30 Hz while the plant runs at 10 kHz. All state is in ``Drive.x`` (plant) and the
controller state arrays the caller owns; nothing is hidden in module globals.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from control.models.actuator import Actuator, paper_actuator
from control.plant import loop
from control.plant.params import DriveParams, P
from hea_core.errors import ParameterError


def ticks_per(period_s: float, tick_s: float, name: str) -> int:
    """Whole number of ticks in ``period_s``; raises ParameterError when it is not a multiple."""
    n = period_s / tick_s
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-6 * max(1.0, n):
        raise ParameterError(name, period_s, f"a positive multiple of {tick_s} s")
    return k


class Drive:
    """The plant with its state. ``p_A0``/``p_S0``: initial actuator and supply pressures (Pa).

    Attributes: ``params`` (:class:`DriveParams`), ``packed_params`` (packed by
    :data:`control.plant.params.PARAMS`), ``table_volume`` / ``table_pressure`` (the actuator's p(V) table),
    ``x`` (the state, laid out by :data:`control.plant.loop.STATE`).
    """

    def __init__(
        self,
        params: DriveParams | None = None,
        actuator: Actuator | None = None,
        p_A0: float = 0.0,
        p_S0: float | None = None,
        t0: float = 0.0,
    ):
        self.params = (params or DriveParams()).validate()
        self.actuator = actuator or paper_actuator()
        self.packed_params = self.params.pack()
        self.table_volume = np.ascontiguousarray(self.actuator.volume_m3, dtype=float)
        self.table_pressure = np.ascontiguousarray(self.actuator.pressure_Pa, dtype=float)
        if p_S0 is None:
            p_S0 = self.params.switch_off_Pa - 0.5 * self.params.switch_band_Pa
        for name, v in (("p_A0", p_A0), ("p_S0", p_S0)):
            if not math.isfinite(v):
                raise ParameterError(name, v, "finite (Pa)")
        if not (self.params.acc_precharge_Pa < p_S0 <= self.params.switch_off_Pa):
            raise ParameterError("p_S0", p_S0, "between the accumulator precharge and the switch limit")
        self.x = np.zeros(loop.X_SIZE)
        self.x[loop.X.tank_volume] = self.params.tank_fill_m3
        loop.init_state(
            self.x, self.packed_params, self.table_volume, self.table_pressure, float(p_A0), float(p_S0), float(t0)
        )
        self._no_mbc = np.zeros(loop.C_SIZE)
        self._no_mbc_state = np.zeros(loop.CS_SIZE)
        self._no_cmd = np.zeros((1, 2))
        self._zero = np.zeros(128)
        self._tick_s = None
        self._steps = 0

    @property
    def t(self) -> float:
        return float(self.x[loop.X.t0] + self.x[loop.X.step] * self.packed_params[P.dt])

    @property
    def pressure_Pa(self) -> float:
        return float(self.x[loop.X.actuator_pressure])

    @property
    def supply_Pa(self) -> float:
        return float(self.x[loop.X.supply_pressure])

    def steps_per_tick(self, tick_s: float) -> int:
        if tick_s != self._tick_s:
            self._steps = ticks_per(tick_s, self.params.dt_s, "tick_s")
            self._tick_s = tick_s
        return self._steps

    def run_commands(self, cmd, tick_s: float, out: np.ndarray | None = None, check: bool = True) -> np.ndarray:
        """Apply per-tick valve commands ``cmd`` (n x 2 of 0/1: HP, LP); returns the n-row log (written into
        ``out``, a C-contiguous (n, L_SIZE) array, when given). ``check=False`` skips the command checks (for
        loops that build their commands from a validated schedule)."""
        cmd = np.ascontiguousarray(cmd, dtype=float)
        if check:
            if cmd.ndim != 2 or cmd.shape[1] != 2 or np.any((cmd != 0) & (cmd != 1)):
                raise ParameterError("cmd", cmd.shape, "an (n, 2) array of 0/1 valve commands")
            if np.any((cmd[:, 0] == 1) & (cmd[:, 1] == 1)):
                raise ParameterError(
                    "cmd",
                    "HP and LP open together",
                    "at most one valve open (the paper's three feasible combinations)",
                )
        log = np.empty((cmd.shape[0], loop.L_SIZE)) if out is None else out
        loop.run_ticks(
            self.x,
            self.packed_params,
            self.table_volume,
            self.table_pressure,
            0,
            cmd,
            self._no_mbc,
            self.table_volume,
            self.table_pressure,
            self._no_mbc_state,
            self._zeros(cmd.shape[0]),
            self.steps_per_tick(tick_s),
            1,
            log,
        )
        return log

    def run_mbc(self, mbc_arrays, mbc_state, ref, tick_s: float, out: np.ndarray | None = None) -> np.ndarray:
        """Run the compiled model-based controller over per-tick references ``ref`` (Pa); ``mbc_arrays`` from
        :meth:`control.controllers.mbc.MBCParams.arrays`, ``mbc_state`` (updated) from its ``initial_state``."""
        settings, model_volume, model_pressure, decim = mbc_arrays
        ref = np.ascontiguousarray(ref, dtype=float)
        if ref.ndim != 1 or not np.all(np.isfinite(ref)):
            raise ParameterError("ref", "non-finite", "finite pressure references (Pa)")
        log = np.empty((ref.shape[0], loop.L_SIZE)) if out is None else out
        loop.run_ticks(
            self.x,
            self.packed_params,
            self.table_volume,
            self.table_pressure,
            1,
            self._no_cmd,
            settings,
            model_volume,
            model_pressure,
            mbc_state,
            ref,
            self.steps_per_tick(tick_s),
            decim,
            log,
        )
        return log

    def _zeros(self, n: int) -> np.ndarray:
        if self._zero.shape[0] < n:
            self._zero = np.zeros(max(n, 2 * self._zero.shape[0]))
        return self._zero[:n]


def log_frame(log: np.ndarray) -> pd.DataFrame:
    """Tidy DataFrame of a plant log with units in the column names (kPa, ml for readability)."""
    df = pd.DataFrame(
        {
            "time_s": log[:, loop.L.time_s],
            "pressure_kPa": log[:, loop.L.pressure_Pa] / 1e3,
            "supply_kPa": log[:, loop.L.supply_Pa] / 1e3,
            "volume_ml": log[:, loop.L.volume_m3] * 1e6,
            "op_hp": log[:, loop.L.op_hp],
            "op_lp": log[:, loop.L.op_lp],
            "u_hp": log[:, loop.L.u_hp].astype(int),
            "u_lp": log[:, loop.L.u_lp].astype(int),
            "motor_on": log[:, loop.L.motor_on].astype(int),
            "pump_flow_l_per_min": log[:, loop.L.pump_flow_m3_per_s] * 60e3,
        }
    )
    if np.all(np.isfinite(log[:, loop.L.p_ref_Pa])):
        df["p_ref_kPa"] = log[:, loop.L.p_ref_Pa] / 1e3
        df["p_hat_kPa"] = log[:, loop.L.p_hat_Pa] / 1e3
    return df


def count_switches(u) -> int:
    """Number of 0 -> 1 command edges."""
    u = np.asarray(u)
    return int(np.sum((u[1:] > 0.5) & (u[:-1] < 0.5)) + (1 if u.size and u[0] > 0.5 else 0))
