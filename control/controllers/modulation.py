"""How the switching controller's chosen valve is modulated within its 100 ms period (a named schedule).

Paper (Section III-D): "we found that the existing valve capacity was too high and made the manipulator tip
move too fast to be tracked by the camera. Therefore, we decided to modulate the valve control signals to
get only 15-22 % of their capacity." The paper does not say how. Three readings, each a per-tick command
pattern over one decision period (tick 1 ms):

* ``block`` (default): one opening command of ``duty * period`` at the start of the period. The whole
  action is over (armature closed) by ``duty * period + t_d,close + t_m,close`` (22.5 ms at 20 %), long
  before the frame that the next decision reads (taken at most ``period - latency - CAN delay`` = 56 ms
  after the period start with the default camera), so every decision sees the result of the previous one.
* ``spread``: pulses of ``pulse_s`` (5 ms, the shortest accepted command) spread evenly through the period,
  ``round(duty * period / pulse_s)`` of them (5 ms every 25 ms at 20 %). The last pulses land after the
  frame the next decision reads, so each decision acts on a tip that is still moving.
* ``pwm``: a carrier of period ``pwm_period_s`` with on-time ``duty * pwm_period_s`` through the whole
  period. With on and off times of at least 5 ms the armature opens fully in every pulse (full stroke in
  3.5 ms, :mod:`control.components.valve`), so this is ``spread`` with a different pulse count; only a
  carrier faster than the armature (on/off below about 3.5 ms) would hold it partly open, and that needs
  ``min_command_s`` below the paper's 5 ms: allowed only when asked for, and then outside the paper.

The fraction of capacity a schedule uses is the mean opening while a valve is commanded (the armature
passes 4.25 ms of a 5 ms pulse), measured by :func:`capacity_fraction`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from control.components.valve import V_SIZE, valve_init, valve_step
from control.plant.params import ValveTiming
from hea_core import paper
from hea_core.errors import ParameterError

SCHEDULES = ("block", "spread", "pwm")


def _ticks(seconds: float, tick_s: float, name: str) -> int:
    n = seconds / tick_s
    k = int(round(n))
    if k < 1 or abs(n - k) > 1e-6 * max(1.0, n):
        raise ParameterError(name, seconds, f"a positive multiple of the {tick_s * 1e3:g} ms tick")
    return k


@dataclass(frozen=True)
class Modulation:
    """A modulation schedule (module docstring). Times in s, ``duty`` the commanded fraction of the period.

    Attributes
    ----------
    schedule : "block", "spread" or "pwm".
    duty : fraction of each decision period (block, spread) or carrier period (pwm) the valve is commanded
        open, in (0, 1].
    pulse_s : on-time of each ``spread`` pulse.
    pwm_period_s : ``pwm`` carrier period.
    min_command_s : shortest accepted on or off command (the paper's 5 ms); lower it only on purpose.
    """

    schedule: str = "block"
    duty: float = 0.2
    pulse_s: float = paper.MIN_VALVE_COMMAND_S
    pwm_period_s: float = 0.025
    min_command_s: float = paper.MIN_VALVE_COMMAND_S

    def validate(self, period_s: float, tick_s: float) -> Modulation:
        if self.schedule not in SCHEDULES:
            raise ParameterError("schedule", self.schedule, f"one of {', '.join(SCHEDULES)}")
        if not (math.isfinite(self.duty) and 0 < self.duty <= 1):
            raise ParameterError("duty", self.duty, "in (0, 1]")
        if not (math.isfinite(self.min_command_s) and 0 < self.min_command_s):
            raise ParameterError("min_command_s", self.min_command_s, "> 0 s")
        self.pattern(1, period_s, tick_s)  # raises on a pattern that breaks the limits
        return self

    def on_ticks(self, period_s: float, tick_s: float) -> np.ndarray:
        """Boolean mask of the ticks of one period during which the chosen valve is commanded open."""
        n = _ticks(period_s, tick_s, "period_s")
        on = np.zeros(n, dtype=bool)
        if self.schedule == "block":
            m = int(round(self.duty * n))
            on[:m] = True
        elif self.schedule == "spread":
            w = _ticks(self.pulse_s, tick_s, "pulse_s")
            count = int(round(self.duty * n / w))
            if count < 1:
                raise ParameterError("duty", self.duty, f">= {w / n:.3g} (one {self.pulse_s * 1e3:g} ms pulse)")
            for i in range(count):
                s = int(round(i * n / count))
                on[s : s + w] = True
        else:
            c = _ticks(self.pwm_period_s, tick_s, "pwm_period_s")
            if n % c:
                raise ParameterError("pwm_period_s", self.pwm_period_s, f"a divisor of the {period_s:g} s period")
            m = int(round(self.duty * c))
            for s in range(0, n, c):
                on[s : s + m] = True
        self._check_limits(on, tick_s)
        return on

    def _check_limits(self, on: np.ndarray, tick_s: float) -> None:
        if not on.any():
            raise ParameterError("duty", self.duty, "large enough for at least one tick of opening")
        lim = int(math.ceil(self.min_command_s / tick_s - 1e-9))
        edges = np.diff(np.concatenate([[0], on.astype(int), [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        shortest_on = int(np.min(ends - starts))
        if shortest_on < lim:
            raise ParameterError(
                "duty",
                self.duty,
                f"on-times of at least {self.min_command_s * 1e3:g} ms (the shortest accepted valve command; this "
                f"{self.schedule} schedule commands {shortest_on * tick_s * 1e3:g} ms)",
            )
        # off-times between pulses inside the period (the one after the period's last pulse continues
        # into the next period, which may open again: not checked here)
        gaps = starts[1:] - ends[:-1]
        if gaps.size and int(gaps.min()) < lim:
            raise ParameterError(
                "duty",
                self.duty,
                f"off-times of at least {self.min_command_s * 1e3:g} ms between pulses (this {self.schedule} "
                f"schedule leaves {int(gaps.min()) * tick_s * 1e3:g} ms)",
            )

    def pattern(self, u: int, period_s: float, tick_s: float) -> np.ndarray:
        """Per-tick (HP, LP) commands over one period for decision ``u`` in {-1, 0, 1}."""
        on = self.on_ticks(period_s, tick_s)
        cmd = np.zeros((on.size, 2))
        if u > 0:
            cmd[on, 0] = 1.0
        elif u < 0:
            cmd[on, 1] = 1.0
        return cmd

    def describe(self) -> str:
        if self.schedule == "block":
            return f"block of {self.duty:.0%} at the period start"
        if self.schedule == "spread":
            return f"{self.pulse_s * 1e3:g} ms pulses spread through the period, {self.duty:.0%} commanded"
        return f"PWM {self.pwm_period_s * 1e3:g} ms carrier at {self.duty:.0%}"


@functools.lru_cache(maxsize=64)
def capacity_fraction(mod: Modulation, period_s: float, timing: ValveTiming | None = None, tick_s=1e-3) -> float:
    """Mean valve opening over a period in which the schedule commands one valve (from rest, closed at the
    end), by the compiled armature model: the fraction of the valve's capacity the schedule uses."""
    timing = timing or ValveTiming()
    on = mod.on_ticks(period_s, tick_s)
    dt = 1e-5
    sub = int(round(tick_s / dt))
    vs = np.zeros(V_SIZE)
    valve_init(vs, np.int64(0), 0.0)
    tim = timing.as_array()
    total = 0.0
    k = 0
    # one period, then as long again closed so the last pulse's closing is counted
    for u in np.concatenate([on, np.zeros(on.size, dtype=bool)]):
        for _ in range(sub):
            total += valve_step(vs, np.int64(0), 1.0 if u else 0.0, k * dt, dt, *tim) * dt
            k += 1
    return total / period_s
