"""The emulated bench: control's drive plant, the tube's tip and force, and the sensors as the device's ADC
reads them.

Per device tick with valve bits ``b`` the plant runs ``samples_per_tick`` sub-steps of
``dt = tick / samples_per_tick`` with the commands held (:class:`rig.drive.PlantState`) and each sample is
read as an ADC does::

    counts = clip(round((x + v - offset) / gain), 0, 1023),     v ~ N(0, sigma^2)

with the channel's calibration (the paper's bench: 0-10 bar transducers, 1222 Pa a count; a +-10 N load
cell, 19.6 mN a count). Noise (assumed, as :mod:`control.models.sensors` assumes): ``sigma`` = 2 kPa RMS on each
pressure, 0.01 N on the load cell (bench.metadata's default cell). Seeded: a run is reproducible.

The tip follows the pressure through control's hysteresis (effective pressure, :mod:`control.models.hysteresis`)
and the actuator's static tip map; the load cell reads the design's blocked force at the effective
pressure when the ``load-cell`` fixture stops the tip at the contact angle (the appendix's force test),
else zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from actuator_design.designfile import load_design
from actuator_design.force import blocked_force
from actuator_design.geometry import Design
from hea_core.errors import ParameterError
from rig import protocol as P
from rig.device import PAPER_CHANNELS
from rig.drive import Actuator, Drive, PlantState, actuator_for, default_pi

FIXTURES = ("free", "load-cell")
PRESSURE_NOISE_PA = 2e3
LOAD_NOISE_N = 0.01
ADC_MAX = 1023
#: where the load cell meets the tip: 10 deg, as the bundled reference force tests (a straight tube's force
#: p Q / L does not depend on the material, so a fit needs the tube bent when it meets the cell)
CONTACT_ANGLE_RAD = math.radians(10.0)


@dataclass(frozen=True)
class SensorFaults:
    """Sensor faults in force now (set by :mod:`rig.faults` at their times)."""

    stuck: bool = False
    offset_Pa: float = 0.0


def to_counts(value, gain: float, offset: float) -> np.ndarray:
    """The ADC reading of an SI value (module docstring), without noise."""
    return np.clip(np.round((np.asarray(value, dtype=float) - offset) / gain), 0, ADC_MAX).astype(np.int64)


def force_table(design_path=None, contact_angle_rad: float = CONTACT_ANGLE_RAD, n: int = 31):
    """(pressure_Pa, force_N) on the load cell met at ``contact_angle_rad``:
    :func:`actuator_design.force.blocked_force` of the design (or the paper's tube) on a 0-600 kPa grid."""
    design = Design() if design_path is None else load_design(design_path).design
    p = np.linspace(0.0, 600e3, n)
    return p, np.asarray(blocked_force(design, p, contact_angle_rad), dtype=float)


class EmulatedBench:
    """The drive, the tube and the sensors; ``tick(bits, tick_s, n)`` returns the n rows of ADC counts.

    Parameters
    ----------
    design : design.json path or None (the paper's C_A).
    fixture : "free" (camera tests) or "load-cell" (tip held straight against the cell).
    seed : noise seed.
    p_A0 : initial actuator pressure (Pa).
    """

    def __init__(self, design=None, fixture: str = "free", seed: int = 0, p_A0: float = 0.0, channels=PAPER_CHANNELS):
        if fixture not in FIXTURES:
            raise ParameterError("fixture", fixture, f"one of {', '.join(FIXTURES)}")
        self.actuator: Actuator = actuator_for(design)
        # a throwaway drive runs one tick first: the compiled loop loads before the real-time loop starts
        PlantState(Drive(actuator=self.actuator, p_A0=p_A0)).run(0, 1, 5, 1e-3)
        self.drive = Drive(actuator=self.actuator, p_A0=p_A0)
        self.state = PlantState(self.drive)
        self.fixture = fixture
        self.rng = np.random.default_rng(seed)
        self.cal = {c.ch_id: (c.gain, c.offset) for c in channels}
        self.hyst = default_pi()
        self.hyst_state = self.hyst.initial_state()
        self.p_eff = float(self.hyst.apply(np.array([p_A0]), self.hyst_state)[0][0])
        self.force_p, self.force_N = force_table(design) if fixture == "load-cell" else (None, None)
        self.faults = SensorFaults()
        self._stuck_row: np.ndarray | None = None
        self.leak_m3_per_s = 0.0

    def tip(self) -> tuple[float, float, float]:
        """(angle_rad, tip_x_m, tip_y_m) of the free tube now."""
        a, x, y = self.actuator.tip(self.p_eff)
        return float(a), float(x), float(y)

    def force_N_now(self) -> float:
        if self.force_p is None:
            return 0.0
        return float(np.interp(self.p_eff, self.force_p, self.force_N))

    def tick(self, bits: int, tick_s: float, n: int) -> list[tuple[int, int, int]]:
        dt = tick_s / n
        p_a, p_s = self.state.run(int(bool(bits & P.HP)), int(bool(bits & P.LP)), n, dt)
        if self.leak_m3_per_s > 0:
            # leak through a crack: flow with the square root of the pressure (orifice-like), 100 kPa reference
            p = max(self.state.actuator_Pa, 0.0)
            self.state.add_volume(-self.leak_m3_per_s * math.sqrt(p / 1e5) * tick_s)
            p_a[-1] = self.state.actuator_Pa
        self.p_eff = float(self.hyst.advance(np.ascontiguousarray(p_a), self.hyst_state)[-1])
        force = np.full(n, self.force_N_now())
        rows = np.empty((n, 3), dtype=np.int64)
        for ch, x, sigma in ((0, p_s, PRESSURE_NOISE_PA), (1, p_a, PRESSURE_NOISE_PA), (2, force, LOAD_NOISE_N)):
            g, o = self.cal[ch]
            v = x + self.rng.normal(0.0, sigma, n)
            if ch == 1:
                v = v + self.faults.offset_Pa
            rows[:, ch] = to_counts(v, g, o)
        if self.faults.stuck:
            if self._stuck_row is None:
                self._stuck_row = rows[0, 1].copy()
            rows[:, 1] = self._stuck_row
        return [tuple(int(c) for c in r) for r in rows]

    def squeeze_to(self, p_Pa: float) -> None:
        """Push the actuator's pressure up to ``p_Pa`` from outside the valves (the overpressure fault)."""
        self.state.add_volume(max(0.0, self.state.volume_at(p_Pa) - self.state.volume_m3))
