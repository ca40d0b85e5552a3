"""The experiments the host runs on the rig; each schedules control's laws (:mod:`rig.drive`), none has a
law of its own.

An experiment gives the valve bits of each device tick ``j`` of the run (``command(j, t_s, obs)``, called
``lead`` ticks ahead), and names its fixture and whether it needs the camera:

- ``chirp``: the paper's reference (150-250 kPa, 0 -> 1 Hz over the run;
  :func:`control.controllers.mbc.chirp_reference`) through the model-based law
  (:func:`control.laws.model_based.model_based_step`), with the controller model of control's ``chirp``
  scenario (the paper's linear C_A, or the design's secant at 250 kPa);
- ``staircase``: the same law on pressure steps (default 50 kPa to 250 kPa and back);
- ``position``: the switching law, eq. (2) (:func:`control.laws.switching.switching_law`), every 100 ms on
  the camera's tip y, its valve modulated (:class:`control.controllers.modulation.Modulation`);
- ``cascade``: the PI law (:func:`control.laws.pi.pi_step`) on the camera's tip y setting the model-based
  law's pressure reference;
- ``force-test`` / ``bending-test``: the appendix's pressure steps (0.5-3 bar in 0.5 bar, held) through the
  model-based law, with the load cell (tip held straight) or the camera; their steps go to the bench
  store (:mod:`rig.store`).

The model-based law decides at each tick's start with the reference 1 ms into the tick, the instant control's
offline loop uses (its first 1 ms plant tick's end, :func:`control.plant.loop.run_ticks`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import ParameterError
from rig import protocol as P
from rig.drive import (
    MBCParams,
    chirp_reference,
    default_targets,
    linearised,
    model_based_step,
    pi_step,
    switching_controller,
    switching_law,
)

NAMES = ("chirp", "staircase", "position", "cascade", "force-test", "bending-test")
DEFAULT_DURATION_S = {
    "chirp": 20.0,
    "staircase": 10.0,
    "position": 8.0,
    "cascade": 8.0,
    "force-test": 12.0,
    "bending-test": 12.0,
}
REF_OFFSET_S = 1e-3


@dataclass
class Observation:
    """What the host knows at a decision: the latest samples (SI) and camera tip (m, None before any)."""

    supply_Pa: float = math.nan
    actuator_Pa: float = math.nan
    load_N: float = math.nan
    tip_y_m: float | None = None
    tip_x_m: float | None = None
    angle_rad: float | None = None


@dataclass
class TickRecord:
    p_ref_Pa: float = math.nan
    p_hat_Pa: float = math.nan
    target_m: float = math.nan


class ModelBased:
    """The model-based pressure law's state on the host (control's MBCParams and its initial state)."""

    def __init__(self, act, tick_s: float, p0_Pa: float = 0.0, tol_Pa: float | None = None, model: str = "linear"):
        kw = {} if tol_Pa is None else {"tol_Pa": tol_Pa}
        # "linear": the paper's controller (C_A, or a design's secant at 250 kPa); "design": it knows the p(V)
        ctl_act = linearised(act) if model == "linear" else act
        self.mbc = MBCParams(actuator=ctl_act, period_s=max(tick_s, 0.005), **kw).validate()
        self.v_tab = np.ascontiguousarray(self.mbc.actuator.volume_m3, dtype=float)
        self.p_tab = np.ascontiguousarray(self.mbc.actuator.pressure_Pa, dtype=float)
        self.v_hat = float(self.mbc.actuator.volume(p0_Pa))
        self.p_hat = float(p0_Pa)
        self.T = tick_s
        # compile (or load) the law now: its first call takes longer than a tick, and would starve the
        # device's watchdog in the run's first tick
        m = self.mbc
        model_based_step(
            0.0, 0.0, 0.0, m.supply_Pa, m.tank_Pa, m.kv_hp, m.kv_lp, m.p_tr_Pa, tick_s, m.tol_Pa, self.v_tab, self.p_tab
        )

    def bits(self, p_ref: float) -> int:
        m = self.mbc
        choice, self.v_hat, self.p_hat = model_based_step(
            float(p_ref),
            self.v_hat,
            self.p_hat,
            m.supply_Pa,
            m.tank_Pa,
            m.kv_hp,
            m.kv_lp,
            m.p_tr_Pa,
            self.T,
            m.tol_Pa,
            self.v_tab,
            self.p_tab,
        )
        return P.HP if choice == 1 else P.LP if choice == 2 else 0


class Experiment:
    """Base: ``fixture``, ``camera`` (needs the camera), ``duration_s``; subclasses give ``command``."""

    name = ""
    fixture = "free"
    camera = False
    steps_Pa: tuple = ()

    def __init__(self, act, tick_s: float, duration_s: float):
        self.act, self.tick_s, self.duration_s = act, tick_s, duration_s
        self.total_s = duration_s  # the run's length (an experiment may add a fill before its part)
        self.record = TickRecord()

    def command(self, j: int, t_s: float, obs: Observation) -> int:
        raise NotImplementedError

    def options(self) -> dict:
        return {}


class Chirp(Experiment):
    """The chirp after ``settle_s`` holding its first value: the rig starts vented, control's offline chirp
    starts at 200 kPa, so the run fills first and its metrics skip the fill (``p_ref`` logged NaN there)."""

    name = "chirp"
    settle_s = 1.0

    def __init__(self, act, tick_s, duration_s):
        super().__init__(act, tick_s, duration_s)
        self.law = ModelBased(act, tick_s, p0_Pa=0.0)
        self.total_s = duration_s + self.settle_s

    def reference(self, t_s: float) -> float:
        return float(chirp_reference(max(t_s, 0.0) + REF_OFFSET_S, duration_s=self.duration_s))

    def command(self, j, t_s, obs):
        p_ref = self.reference(t_s - self.settle_s)
        bits = self.law.bits(p_ref)
        logged = p_ref if t_s >= self.settle_s else math.nan
        self.record = TickRecord(logged, self.law.p_hat)
        return bits


class Staircase(Chirp):
    name = "staircase"
    settle_s = 0.0
    levels_Pa = (50e3, 100e3, 150e3, 200e3, 250e3, 200e3, 150e3, 100e3, 50e3)

    def reference(self, t_s):
        i = min(int(t_s / self.duration_s * len(self.levels_Pa)), len(self.levels_Pa) - 1)
        return self.levels_Pa[i]


class StepTest(Chirp):
    """Pressure steps held (the appendix's force and bending tests); the last 40 % of each step is read. The
    law's model is the design's own p(V) (control's ``controller_model="design"``): a test's steps must sit
    on their nominal pressures, which the linear model misses on a nonlinear tube."""

    steps_Pa = tuple(float(p) for p in np.arange(50e3, 300e3 + 1, 50e3))
    settle_s = 0.0

    def __init__(self, act, tick_s, duration_s):
        super().__init__(act, tick_s, duration_s)
        self.law = ModelBased(act, tick_s, p0_Pa=0.0, model="design")

    def reference(self, t_s):
        n = len(self.steps_Pa)
        i = min(int(t_s / self.duration_s * n), n - 1)
        return self.steps_Pa[i]

    def step_of(self, t_s: float) -> tuple[int, bool]:
        """(step index, whether ``t_s`` is in the step's read window)."""
        n = len(self.steps_Pa)
        span = self.duration_s / n
        i = min(int(t_s / span), n - 1)
        return i, (t_s - i * span) >= 0.6 * span


class ForceTest(StepTest):
    name = "force-test"
    fixture = "load-cell"


class BendingTest(StepTest):
    name = "bending-test"
    camera = True


class Position(Experiment):
    """Switching control to one target tip y (default: control's first default target, 50 kPa's tip)."""

    name = "position"
    camera = True

    def __init__(self, act, tick_s, duration_s, target_m: float | None = None, threshold_mm: float = 0.5):
        super().__init__(act, tick_s, duration_s)
        self.target_m = float(default_targets(act)[0] if target_m is None else target_m)
        self.ctl = switching_controller(threshold_mm=threshold_mm)
        self.period = int(round(self.ctl.period_s / tick_s))
        if self.period < 1 or abs(self.period * tick_s - self.ctl.period_s) > 1e-9:
            raise ParameterError("tick_us", tick_s * 1e6, f"a divisor of the {self.ctl.period_s:g} s switching period")
        self.pattern = None
        switching_law(0.0, self.ctl.threshold_m)  # compiled before the run (see ModelBased)

    def command(self, j, t_s, obs):
        if j % self.period == 0:
            y = obs.tip_y_m
            u = 0 if y is None else switching_law(self.target_m - y, self.ctl.threshold_m)
            self.pattern = self.ctl.modulation.pattern(u, self.ctl.period_s, self.tick_s)
        hp, lp = self.pattern[j % self.period]
        self.record = TickRecord(target_m=self.target_m)
        return (P.HP if hp else 0) | (P.LP if lp else 0)

    def options(self):
        return {
            "target_m": self.target_m,
            "threshold_m": self.ctl.threshold_m,
            "modulation": self.ctl.modulation.describe(),
        }


@dataclass
class _PI:
    integral: float = 0.0
    p_ref: float = 0.0
    last_j: int = field(default=-1)


class Cascade(Experiment):
    """PI on the camera's tip y over the model-based pressure law (control's CascadeController defaults)."""

    name = "cascade"
    camera = True

    def __init__(self, act, tick_s, duration_s, target_m: float | None = None):
        from rig.drive import CascadeController

        super().__init__(act, tick_s, duration_s)
        self.cc = CascadeController().validate()
        self.target_m = float(default_targets(act)[0] if target_m is None else target_m)
        self.period = max(1, int(round(self.cc.period_s / tick_s)))
        self.law = ModelBased(act, tick_s, tol_Pa=self.cc.mbc.tol_Pa)
        self.u_ff = float(act.pressure_for_tip_y(self.target_m)) if self.cc.feedforward else 0.0
        self.p_max = min(self.cc.p_max_Pa, act.max_tip_y_pressure())
        self.pi = _PI(p_ref=self.u_ff)

    def command(self, j, t_s, obs):
        if j % self.period == 0 and obs.tip_y_m is not None:
            e = self.target_m - obs.tip_y_m
            self.pi.p_ref, self.pi.integral = pi_step(
                self.pi.integral,
                e,
                self.period * self.tick_s,
                self.cc.kp_Pa_per_m,
                self.cc.ki_Pa_per_m_s,
                self.u_ff,
                self.cc.p_min_Pa,
                self.p_max,
            )
        bits = self.law.bits(self.pi.p_ref)
        self.record = TickRecord(self.pi.p_ref, self.law.p_hat, self.target_m)
        return bits

    def options(self):
        return {"target_m": self.target_m, "kp_Pa_per_m": self.cc.kp_Pa_per_m, "ki_Pa_per_m_s": self.cc.ki_Pa_per_m_s}


CLASSES = {c.name: c for c in (Chirp, Staircase, Position, Cascade, ForceTest, BendingTest)}


def make(name: str, act, tick_s: float, duration_s: float | None = None, **options) -> Experiment:
    if name not in CLASSES:
        raise ParameterError("experiment", name, f"one of {', '.join(NAMES)}")
    d = DEFAULT_DURATION_S[name] if duration_s is None else float(duration_s)
    if not (math.isfinite(d) and 0 < d <= 3600):
        raise ParameterError("duration_s", d, "in (0, 3600] s")
    return CLASSES[name](act, tick_s, d, **options)
