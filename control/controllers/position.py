"""Closed-loop tip-position control with a camera in the loop (paper, Sections III-D and IV-C).

Controllers (the laws are in :mod:`control.laws`; this module only schedules them):

* :class:`SwitchingController` (Section III-D, eq. 2): every ``period_s`` (100 ms) the sign law with dead
  band ``threshold_m`` (:func:`control.laws.switching.switching_law`) picks HP, LP or both closed; the chosen
  valve is modulated within the period by a named schedule (:mod:`control.controllers.modulation`; default one block at
  the period start).
* :class:`CascadeController`: the PI law (:func:`control.laws.pi.pi_step`, static feedforward from the
  design's tip map, anti-windup) gives the pressure reference of the model-based inner loop
  (:mod:`control.controllers.mbc`), which needs no pressure sensor; the reference stops at the pressure of
  the tip-y maximum (:meth:`control.models.actuator.Actuator.max_tip_y_pressure`). Feedback is either the
  latest camera measurement or the Kalman-fused estimate (:mod:`control.controllers.fusion`).

The camera (:class:`Camera`) samples at ``fps`` (frame times rounded to the simulation tick, 1 ms); the
``sensor(t, state)`` callable receives the true state (``pressure_Pa``, ``angle_rad``, ``tip_x_m``,
``tip_y_m``) and returns a tip-y measurement (m) or ``None`` (no detection). Its result reaches the
controller ``latency_s + can_delay_s`` later (processing, and the paper's 4 ms CAN round trip). Without
a sensor the ideal sensor returns the true tip y plus Gaussian noise ``noise_m`` (seeded; 0.1 mm RMS by
default, an assumption: a 800x600 camera over a ~250 mm field sees ~0.3 mm per pixel, and a sub-pixel
arc fit does about a third of that). The plant runs compiled between these events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from control.controllers.fusion import BiasKalman
from control.controllers.mbc import MBCParams
from control.controllers.modulation import Modulation, capacity_fraction
from control.controllers.position_kernel import switching_loop
from control.laws.pi import pi_step
from control.laws.switching import switching_law
from control.models.actuator import Actuator, paper_actuator
from control.models.hysteresis import PIHysteresis, default_pi
from control.plant import loop
from control.plant.drive import Drive, log_frame, ticks_per
from control.plant.params import DriveParams
from hea_core import paper
from hea_core.errors import InputError, ParameterError

TICK_S = 1e-3
#: the window at the end of a run over which the final error and the settling are judged (s)
SETTLE_WINDOW_S = 0.5


@dataclass(frozen=True)
class Camera:
    """Vision timing (s) and the ideal sensor's noise (m RMS at the tip, assumed 0.1 mm). Latency 40 ms is
    assumed (the paper says only "heavy processing time"); the CAN delay is the paper's 4 ms."""

    fps: float = 30.0
    latency_s: float = 0.040
    can_delay_s: float = paper.CAN_DELAY_S
    noise_m: float = 0.1e-3
    seed: int = 0

    def validate(self):
        if not (math.isfinite(self.fps) and 0 < self.fps <= 1000):
            raise ParameterError("fps", self.fps, "in (0, 1000]")
        for n in ("latency_s", "can_delay_s", "noise_m"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(n, v, ">= 0")
        return self

    @property
    def delay_s(self) -> float:
        """Frame time to arrival at the controller (s)."""
        return self.latency_s + self.can_delay_s


@dataclass(frozen=True)
class SwitchingController:
    """Sign law with dead band, every ``period_s``, the chosen valve modulated by ``modulation``."""

    period_s: float = paper.SWITCHING_PERIOD_S
    threshold_m: float = 0.5e-3
    modulation: Modulation = field(default_factory=Modulation)

    def validate(self):
        if not (math.isfinite(self.threshold_m) and self.threshold_m >= 0):
            raise ParameterError("threshold_m", self.threshold_m, ">= 0")
        ticks_per(self.period_s, TICK_S, "period_s")
        self.modulation.validate(self.period_s, TICK_S)
        return self

    def pattern(self, u: int) -> np.ndarray:
        """Per-tick (HP, LP) commands over one period for decision ``u`` in {-1, 0, 1}."""
        return self.modulation.pattern(u, self.period_s, TICK_S)


@dataclass(frozen=True)
class CascadeController:
    """PI position loop (gains in Pa/m and Pa/(m s)) over the model-based pressure loop.

    The pressure reference is held in ``[p_min_Pa, min(p_max_Pa, actuator.max_tip_y_pressure())]``: above
    the end of the tip-y map's rising branch the loop's gain changes sign (more pressure, lower tip).
    """

    period_s: float = 0.05
    kp_Pa_per_m: float = 5e5
    ki_Pa_per_m_s: float = 2.5e6
    p_min_Pa: float = 0.0
    p_max_Pa: float = 500e3
    feedforward: bool = True
    feedback: str = "vision"
    mbc: MBCParams = field(default_factory=lambda: MBCParams(tol_Pa=3e3))

    def validate(self):
        ticks_per(self.period_s, TICK_S, "period_s")
        for n in ("kp_Pa_per_m", "ki_Pa_per_m_s"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(n, v, ">= 0")
        if not (0 <= self.p_min_Pa < self.p_max_Pa):
            raise ParameterError("p_max_Pa", self.p_max_Pa, "> p_min_Pa >= 0")
        if self.feedback not in ("vision", "fused"):
            raise ParameterError("feedback", self.feedback, "'vision' or 'fused'")
        self.mbc.validate()
        return self


@dataclass
class PositionRun:
    """Result of :func:`run_position`: per-tick log, camera frames and metrics."""

    log: pd.DataFrame
    frames: pd.DataFrame
    metrics: dict


def target_at(targets, t):
    """The piecewise-constant target (m) in force at time ``t`` (s)."""
    y = targets[0][1]
    for ts, yt in targets:
        if t >= ts - 1e-12:
            y = yt
    return y


def frame_ticks(duration_s: float, fps: float, n_ticks: int) -> list[int]:
    """Camera frame times as tick indices (rounded to the 1 ms tick), inside the run."""
    ticks = sorted(set(int(round(k / fps / TICK_S)) for k in range(int(duration_s * fps) + 1)))
    return [f for f in ticks if f < n_ticks]


@dataclass
class _Loop:
    """Mutable state of one run (explicit; owned by :func:`run_position`)."""

    drive: Drive
    act: Actuator
    hyst: PIHysteresis
    hyst_state: np.ndarray
    p_eff: float
    kf: BiasKalman
    mbc_state: np.ndarray | None
    pending: list = field(default_factory=list)  # (arrival_tick, frame_tick, z, y_model_at_frame)
    latest: float | None = None
    integral: float = 0.0
    p_ref: float = 0.0
    u: int = 0
    pattern: np.ndarray | None = None
    pattern_start: int = 0
    p_ceiling: float = math.inf  # the cascade's pressure ceiling: the end of the model's rising tip-y branch


def _model_tip_y(lp: _Loop) -> float:
    return float(lp.act.tip(lp.mbc_state[loop.CS.p_hat], 0.0)[2]) if lp.mbc_state is not None else math.nan


def _deliver(lp: _Loop, k: int) -> None:
    """Measurements whose delay has passed reach the controller (and the Kalman filter, at their arrival
    time). Called before each decision: nothing reads a measurement between decisions."""
    while lp.pending and lp.pending[0][0] <= k:
        arrival, _, z, y_model_at_frame = lp.pending.pop(0)
        lp.latest = z
        if lp.mbc_state is not None:
            lp.kf.update(arrival * TICK_S, z, y_model_at_frame)


def _take_frame(lp: _Loop, sensor, k: int, t: float, payload_kg: float, delay_ticks: int) -> tuple:
    """One camera frame of the true state; queues the measurement; returns the frame record."""
    ang, tx, ty = lp.act.tip(lp.p_eff, payload_kg)
    state = {
        "pressure_Pa": lp.drive.pressure_Pa,
        "angle_rad": float(ang),
        "tip_x_m": float(tx),
        "tip_y_m": float(ty),
        "t": t,
    }
    z = sensor(t, state)
    if z is not None:
        z = float(z)
        if not math.isfinite(z):
            raise InputError(f"sensor returned {z} at t={t:.3f} s; expected a finite tip_y_m or None")
        lp.pending.append((k + delay_ticks, k, z, _model_tip_y(lp)))
    return (t, float(ty), z if z is not None else math.nan, (k + delay_ticks) * TICK_S)


def _decide_switching(lp: _Loop, ctl: SwitchingController, y_target: float, k: int, patterns: dict) -> None:
    lp.u = switching_law(y_target - lp.latest, ctl.threshold_m) if lp.latest is not None else 0
    lp.pattern = patterns[lp.u]
    lp.pattern_start = k


def _decide_cascade(lp: _Loop, ctl: CascadeController, y_target: float) -> None:
    y_fb = lp.latest
    if ctl.feedback == "fused" and lp.latest is not None:
        y_fb = lp.kf.estimate(_model_tip_y(lp))
    ff = float(lp.act.pressure_for_tip_y(y_target)) if ctl.feedforward else 0.0
    p_hi = min(ctl.p_max_Pa, lp.p_ceiling)
    if y_fb is None:
        lp.p_ref = min(max(ff, ctl.p_min_Pa), p_hi)
        return
    lp.p_ref, lp.integral = pi_step(
        lp.integral, y_target - y_fb, ctl.period_s, ctl.kp_Pa_per_m, ctl.ki_Pa_per_m_s, ff, ctl.p_min_Pa, p_hi
    )


def _advance(lp: _Loop, k: int, nxt: int, arrs, plant_log: np.ndarray, extra: np.ndarray) -> None:
    """Run the compiled plant over ticks ``k .. nxt-1`` into the logs, and the hysteresis after it."""
    out = plant_log[k:nxt]
    if lp.mbc_state is not None:
        lp.drive.run_mbc(arrs, lp.mbc_state, np.full(nxt - k, lp.p_ref), TICK_S, out=out)
    else:
        lp.drive.run_commands(lp.pattern[k - lp.pattern_start : nxt - lp.pattern_start], TICK_S, out=out, check=False)
    p_eff = lp.hyst.advance(np.ascontiguousarray(out[:, loop.L.pressure_Pa]), lp.hyst_state)
    lp.p_eff = float(p_eff[-1])
    extra[k:nxt, 0] = p_eff
    extra[k:nxt, 1] = lp.p_ref
    extra[k:nxt, 2] = lp.u
    extra[k:nxt, 3] = lp.kf.b


def run_position(
    targets,
    duration_s: float,
    controller=None,
    params: DriveParams | None = None,
    actuator: Actuator | None = None,
    payload_kg: float = 0.0,
    hysteresis: PIHysteresis | None = None,
    camera: Camera | None = None,
    sensor=None,
    p_A0: float = 0.0,
    kalman: BiasKalman | None = None,
    settle_window_s: float = SETTLE_WINDOW_S,
) -> PositionRun:
    """Simulate position control toward piecewise-constant tip-y targets.

    Parameters
    ----------
    targets : list of (t_start_s, tip_y_m)
        Steps of the target; the first should start at 0.
    duration_s : float
        Simulated time (s).
    controller : SwitchingController or CascadeController
        Default :class:`SwitchingController`.
    sensor : callable ``sensor(t, state) -> tip_y_m | None``, optional
        Called at camera frame times with the true state; default the ideal (noisy) sensor.
    kalman : BiasKalman, optional
        Filter for ``feedback="fused"`` (default settings if omitted); also run, for its metrics, when
        the feedback is vision.
    """
    controller = (controller or SwitchingController()).validate()
    camera = (camera or Camera()).validate()
    act = actuator or paper_actuator()
    if not targets:
        raise InputError("no targets given", column="targets")
    targets = sorted((float(t), float(y)) for t, y in targets)
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ParameterError("duration_s", duration_s, "> 0")
    if not (math.isfinite(payload_kg) and payload_kg >= 0):
        raise ParameterError("payload_kg", payload_kg, ">= 0")
    n_ticks = int(round(duration_s / TICK_S))
    if n_ticks < 1:
        raise ParameterError("duration_s", duration_s, f">= {TICK_S} s (one control tick)")
    if sensor is None:
        rng = np.random.default_rng(camera.seed)

        def sensor(t, state):
            return state["tip_y_m"] + (rng.normal(0.0, camera.noise_m) if camera.noise_m > 0 else 0.0)

    cascade = isinstance(controller, CascadeController)
    hyst = hysteresis or default_pi()
    p_eff0, hyst_state = hyst.apply(np.array([p_A0]), hyst.initial_state())
    lp = _Loop(
        Drive(params, act, p_A0=p_A0),
        act,
        hyst,
        hyst_state,
        float(p_eff0[0]),
        kalman or BiasKalman(),
        controller.mbc.initial_state(p_A0) if cascade else None,
        p_ref=float(p_A0),
        # past the tip-y maximum more pressure lowers the tip: the PI would feed back positively and curl
        # the tube round (the FEM-corrected paper tube: 122 mm at 200 kPa, a full turn near 380 kPa)
        p_ceiling=max(act.max_tip_y_pressure(), controller.p_min_Pa + 1.0) if cascade else math.inf,
    )
    arrs = controller.mbc.arrays(TICK_S) if cascade else None
    patterns = {} if cascade else {u: controller.pattern(u) for u in (-1, 0, 1)}
    lp.pattern = np.zeros((ticks_per(controller.period_s, TICK_S, "period_s"), 2))
    frames_at = frame_ticks(duration_s, camera.fps, n_ticks)
    delay_ticks = int(round(camera.delay_s / TICK_S))
    period = ticks_per(controller.period_s, TICK_S, "period_s")
    plant_log = np.empty((n_ticks, loop.L_SIZE))
    extra = np.empty((n_ticks, 4))  # p_eff, p_ref, decision, Kalman bias
    frames = []
    k = 0
    fi = 0
    while k < n_ticks:
        t = k * TICK_S
        if fi < len(frames_at) and frames_at[fi] == k:
            frames.append(_take_frame(lp, sensor, k, t, payload_kg, delay_ticks))
            fi += 1
        if k % period == 0:
            _deliver(lp, k)
            y_t = target_at(targets, t)
            if cascade:
                _decide_cascade(lp, controller, y_t)
            else:
                _decide_switching(lp, controller, y_t, k, patterns)
        # run the plant to the next event: a frame or a decision
        nxt = min(n_ticks, (k // period + 1) * period)
        if fi < len(frames_at):
            nxt = min(nxt, frames_at[fi])
        nxt = max(nxt, k + 1)
        _advance(lp, k, nxt, arrs, plant_log, extra)
        k = nxt
    return _position_result(plant_log, extra, frames, act, targets, duration_s, settle_window_s, controller, payload_kg)


def run_switching_ideal(
    target_m: float,
    duration_s: float,
    controller: SwitchingController | None = None,
    params: DriveParams | None = None,
    actuator: Actuator | None = None,
    payload_kg: float = 0.0,
    hysteresis: PIHysteresis | None = None,
    camera: Camera | None = None,
    p_A0: float = 0.0,
    settle_window_s: float = SETTLE_WINDOW_S,
    with_log: bool = True,
) -> PositionRun:
    """:func:`run_position` for the switching controller with the ideal (noisy) camera and one target, in
    one compiled call (:func:`control.controllers.position_kernel.switching_loop`); same log and metrics, no frame
    table. The camera noise is drawn in frame order from ``numpy.random.default_rng(camera.seed)``, as
    the ideal sensor of :func:`run_position` draws it. ``with_log=False``: metrics only (``log`` None)."""
    controller = (controller or SwitchingController()).validate()
    camera = (camera or Camera()).validate()
    act = actuator or paper_actuator()
    if not (math.isfinite(duration_s) and duration_s >= TICK_S):
        raise ParameterError("duration_s", duration_s, f">= {TICK_S} s (one control tick)")
    if not math.isfinite(target_m):
        raise ParameterError("target_m", target_m, "finite (m)")
    n_ticks = int(round(duration_s / TICK_S))
    hyst = hysteresis or default_pi()
    drive = Drive(params, act, p_A0=p_A0)
    frames_at = np.array(frame_ticks(duration_s, camera.fps, n_ticks), dtype=np.int64)
    rng = np.random.default_rng(camera.seed)
    noise = rng.normal(0.0, camera.noise_m, frames_at.size) if camera.noise_m > 0 else np.zeros(frames_at.size)
    patterns = np.ascontiguousarray(np.stack([controller.pattern(u) for u in (-1, 0, 1)]))
    tip_p, tip_y = act.tip_y_table(payload_kg)
    plant_log = np.empty((n_ticks, loop.L_SIZE))
    p_eff = np.empty(n_ticks)
    decision = np.empty(n_ticks, dtype=np.int64)
    switching_loop(
        drive.x, drive.packed_params, drive.table_volume, drive.table_pressure, drive.steps_per_tick(TICK_S), n_ticks,
        ticks_per(controller.period_s, TICK_S, "period_s"), patterns, float(controller.threshold_m),
        float(target_m), frames_at, noise, int(round(camera.delay_s / TICK_S)), tip_p, tip_y,
        float(hyst.w0), hyst.thresholds, hyst.weights, hyst.initial_state(), plant_log, p_eff, decision,
    )  # fmt: skip
    if not with_log:
        tip_mm = np.interp(p_eff, tip_p, tip_y) * 1e3
        m = segment_metrics(
            plant_log[:, loop.L.time_s], tip_mm, plant_log[:, loop.L.u_hp], plant_log[:, loop.L.u_lp],
            [(0.0, float(target_m))], duration_s, settle_window_s,
        )  # fmt: skip
        return PositionRun(None, None, m)
    extra = np.column_stack([p_eff, np.zeros(n_ticks), decision, np.zeros(n_ticks)])
    return _position_result(
        plant_log, extra, [], act, [(0.0, float(target_m))], duration_s, settle_window_s, controller, payload_kg
    )


def _position_result(plant_log, extra, frames, act, targets, duration_s, window_s, controller, payload_kg):
    cascade = isinstance(controller, CascadeController)
    df = log_frame(plant_log)
    p_eff = extra[:, 0]
    ang, tx, ty = act.tip(p_eff, payload_kg)
    df["p_eff_kPa"] = p_eff / 1e3
    df["angle_deg"] = np.degrees(ang)
    df["tip_x_mm"] = tx * 1e3
    df["tip_y_mm"] = ty * 1e3
    t = df["time_s"].to_numpy()
    tgt = np.full(t.size, targets[0][1])
    for ts, yt in targets:
        tgt[t - TICK_S >= ts - 1e-12] = yt
    df["target_mm"] = tgt * 1e3
    if cascade:
        df["p_ref_kPa"] = extra[:, 1] / 1e3
        df["tip_y_model_mm"] = act.tip(plant_log[:, loop.L.p_hat_Pa], 0.0)[2] * 1e3
        df["tip_y_fused_mm"] = df["tip_y_model_mm"] + extra[:, 3] * 1e3
    else:
        df["decision"] = extra[:, 2].astype(int)
    fr = pd.DataFrame(frames, columns=["time_s", "true_tip_y_m", "measured_tip_y_m", "arrival_s"])
    fr["true_tip_y_mm"] = fr.pop("true_tip_y_m") * 1e3
    fr["measured_tip_y_mm"] = fr.pop("measured_tip_y_m") * 1e3
    metrics = position_metrics(df, targets, duration_s, window_s)
    metrics["controller"] = type(controller).__name__
    metrics["payload_kg"] = payload_kg
    metrics["frames"] = int(len(fr))
    if not cascade:
        metrics["schedule"] = controller.modulation.schedule
        metrics["valve_capacity_fraction"] = capacity_fraction(controller.modulation, controller.period_s)
    return PositionRun(df, fr, metrics)


def position_metrics(df: pd.DataFrame, targets, duration_s, window_s=SETTLE_WINDOW_S) -> dict:
    """Per target segment: final error (mean |target - tip_y| over its last ``window_s``, mm), the tip at
    its end, and the valve switches (0 -> 1 command edges) in that window: none means it settled."""
    return segment_metrics(
        df["time_s"].to_numpy(), df["tip_y_mm"].to_numpy(), df["u_hp"].to_numpy(), df["u_lp"].to_numpy(),
        targets, duration_s, window_s,
    )  # fmt: skip


def segment_metrics(t, tip_mm, u_hp, u_lp, targets, duration_s, window_s=SETTLE_WINDOW_S) -> dict:
    """:func:`position_metrics` on arrays: times (s), tip y (mm), commands (0/1)."""
    ends = [t for t, _ in targets[1:]] + [duration_s]
    out = {
        "final_error_mm": [],
        "final_tip_y_mm": [],
        "target_mm": [],
        "valve_switches": 0,
        "switches_last_window": [],
        "settled": [],
    }
    u = u_hp + u_lp
    for (t0, y), t1 in zip(targets, ends):
        sel = np.flatnonzero((t > max(t0, t1 - window_s)) & (t <= t1 + 1e-9))
        if not sel.size:
            continue
        out["final_error_mm"].append(float(np.abs(y * 1e3 - tip_mm[sel]).mean()))
        out["final_tip_y_mm"].append(float(tip_mm[sel][-1]))
        out["target_mm"].append(y * 1e3)
        # an edge at the window's first tick counts: compare with the tick before it
        useg = u[max(sel[0] - 1, 0) : sel[-1] + 1]
        n_sw = int(np.sum(np.diff(useg) > 0))
        out["switches_last_window"].append(n_sw)
        out["settled"].append(n_sw == 0)
    for uc in (u_hp, u_lp):
        out["valve_switches"] += int(np.sum(np.diff(uc) > 0) + (uc[0] > 0))
    return out
