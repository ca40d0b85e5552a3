"""Closed-loop tip-position control with a camera in the loop (paper, Sections III-D and IV-C).

Controllers:

* :class:`SwitchingController` (Section III-D, eq. 2): every ``period_s`` (100 ms) the sign of the
  position error ``e = y_target - y_measured`` with a dead band ``threshold_m`` picks HP (``e > thr``),
  LP (``e < -thr``) or both closed. (The paper's eq. 2 prints ``threshold > e_p`` for the first case;
  we read it as ``e_p > threshold``.) The chosen valve is *modulated*: a PWM with period
  ``pwm_period_s`` and on-time ``duty * pwm_period_s`` (>= 5 ms, the shortest accepted command); with
  the default armature timings a 5 ms / 25 ms PWM passes 17 % of the valve's capacity, inside the paper's
  15-22 %.
* :class:`CascadeController`: PI on position (static feedforward from the design's tip map plus
  ``kp e + ki int e``, clamped, integration stopped while clamped) giving the pressure reference of the
  model-based inner loop (:mod:`control.mbc`), which needs no pressure sensor. Feedback is either the
  latest camera measurement or the Kalman-fused estimate (:mod:`control.fusion`).

The camera (:class:`Camera`) samples at ``fps`` (frame times rounded to the simulation tick, 1 ms); the
``sensor(t, state)`` callable receives the true state (``pressure_Pa``, ``angle_rad``, ``tip_x_m``,
``tip_y_m``) and returns a tip-y measurement (m) or ``None`` (no detection). Its result reaches the
controller ``latency_s + can_delay_s`` later (processing, and the paper's 4 ms CAN round trip). Without
a sensor the ideal sensor returns the true tip y plus Gaussian noise ``noise_m`` (seeded). The plant runs
compiled between these events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from control import plant
from control.actuator import Actuator, paper_actuator
from control.fusion import BiasKalman
from control.hysteresis import PIHysteresis, default_pi
from control.mbc import MBCParams
from control.params import DriveParams
from control.simulator import Drive, log_frame, ticks_per
from hea_core.errors import InputError, ParameterError

TICK_S = 1e-3


@dataclass(frozen=True)
class Camera:
    """Vision timing (s) and the ideal sensor's noise (m). Latency 40 ms is assumed (the paper says only
    "heavy processing time"); the CAN delay is the paper's 4 ms."""

    fps: float = 30.0
    latency_s: float = 0.040
    can_delay_s: float = 0.004
    noise_m: float = 0.0
    seed: int = 0

    def validate(self):
        if not (math.isfinite(self.fps) and 0 < self.fps <= 1000):
            raise ParameterError("fps", self.fps, "in (0, 1000]")
        for n in ("latency_s", "can_delay_s", "noise_m"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(n, v, ">= 0")
        return self


@dataclass(frozen=True)
class SwitchingController:
    """Sign controller with dead band (SI); see the module docstring."""

    period_s: float = 0.1
    threshold_m: float = 0.5e-3
    duty: float = 0.2
    pwm_period_s: float = 0.025

    def validate(self):
        if not (math.isfinite(self.threshold_m) and self.threshold_m >= 0):
            raise ParameterError("threshold_m", self.threshold_m, ">= 0")
        if not (0 < self.duty <= 1):
            raise ParameterError("duty", self.duty, "in (0, 1]")
        if self.duty < 1 and self.duty * self.pwm_period_s < 5e-3 - 1e-12:
            raise ParameterError("duty", self.duty, f">= {5e-3 / self.pwm_period_s:.3g} so the on-time is >= 5 ms")
        ticks_per(self.period_s, TICK_S, "period_s")
        ticks_per(self.pwm_period_s, TICK_S, "pwm_period_s")
        if self.period_s / self.pwm_period_s % 1 > 1e-9 and abs(self.period_s / self.pwm_period_s % 1 - 1) > 1e-9:
            raise ParameterError("pwm_period_s", self.pwm_period_s, "a divisor of period_s")
        ticks_per(self.duty * self.pwm_period_s, TICK_S, "duty * pwm_period_s")
        return self

    def pattern(self, u: int) -> np.ndarray:
        """Per-tick (HP, LP) commands over one period for decision ``u`` in {-1, 0, 1}."""
        n = ticks_per(self.period_s, TICK_S, "period_s")
        cmd = np.zeros((n, 2))
        if u == 0:
            return cmd
        m = ticks_per(self.pwm_period_s, TICK_S, "pwm_period_s")
        on = int(round(self.duty * m))
        col = 0 if u > 0 else 1
        for start in range(0, n, m):
            cmd[start : start + on, col] = 1.0
        return cmd


@dataclass(frozen=True)
class CascadeController:
    """PI position loop (gains in Pa/m and Pa/(m s)) over the model-based pressure loop."""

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


def _target_at(targets, t):
    y = targets[0][1]
    for ts, yt in targets:
        if t >= ts - 1e-12:
            y = yt
    return y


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
    settle_window_s: float = 0.5,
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
    hyst = hysteresis or default_pi()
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
    drive = Drive(params, act, p_A0=p_A0)
    rng = np.random.default_rng(camera.seed)
    if sensor is None:

        def sensor(t, state):
            return state["tip_y_m"] + (rng.normal(0.0, camera.noise_m) if camera.noise_m > 0 else 0.0)

    frame_ticks = sorted(set(int(round(k / camera.fps / TICK_S)) for k in range(int(duration_s * camera.fps) + 1)))
    frame_ticks = [f for f in frame_ticks if f < n_ticks]
    delay_ticks = int(round((camera.latency_s + camera.can_delay_s) / TICK_S))
    period = ticks_per(controller.period_s, TICK_S, "period_s")
    cascade = isinstance(controller, CascadeController)
    kf = kalman or BiasKalman()
    if cascade:
        mbc = controller.mbc
        arrs = mbc.arrays(TICK_S)
        cs = mbc.initial_state(p_A0)
    else:
        arrs = None
        cs = None
    p_eff0, hyst_state = hyst.apply(np.array([p_A0]), hyst.initial_state())
    p_eff_now = float(p_eff0[0])
    u = 0

    logs = []
    frames = []
    pending = []  # (arrival_tick, frame_tick, z, y_model_at_frame)
    latest_meas = None
    integ = 0.0
    p_ref = float(p_A0)
    cmd_pattern = np.zeros((period, 2))
    pattern_start = 0
    k = 0
    fi = 0
    while k < n_ticks:
        t = k * TICK_S
        y_model = float(act.tip(cs[plant.CS_PHAT], 0.0)[2]) if cascade else math.nan
        # measurements arriving now
        while pending and pending[0][0] <= k:
            _, ftick, z, ym_f = pending.pop(0)
            latest_meas = z
            if cascade:
                kf.update(t, z, ym_f)
        # camera frame
        if fi < len(frame_ticks) and frame_ticks[fi] == k:
            ang, tx, ty = act.tip(p_eff_now, payload_kg)
            state = {
                "pressure_Pa": drive.pressure_Pa,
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
                pending.append((k + delay_ticks, k, z, y_model))
            frames.append((t, float(ty), z if z is not None else math.nan, (k + delay_ticks) * TICK_S))
            fi += 1
        # controller
        if k % period == 0:
            y_t = _target_at(targets, t)
            if cascade:
                if controller.feedback == "fused" and latest_meas is not None:
                    y_fb = kf.estimate(y_model)
                else:
                    y_fb = latest_meas
                ff = float(act.pressure_for_tip_y(y_t)) if controller.feedforward else 0.0
                if y_fb is None:
                    p_ref = ff
                else:
                    e = y_t - y_fb
                    trial = (
                        ff + controller.kp_Pa_per_m * e + controller.ki_Pa_per_m_s * (integ + e * controller.period_s)
                    )
                    if controller.p_min_Pa < trial < controller.p_max_Pa:
                        integ += e * controller.period_s
                    p_ref = ff + controller.kp_Pa_per_m * e + controller.ki_Pa_per_m_s * integ
                p_ref = min(max(p_ref, controller.p_min_Pa), controller.p_max_Pa)
            else:
                u = 0
                if latest_meas is not None:
                    e = y_t - latest_meas
                    u = 1 if e > controller.threshold_m else (-1 if e < -controller.threshold_m else 0)
                cmd_pattern = controller.pattern(u)
                pattern_start = k
        # run the plant to the next event
        nxt = n_ticks
        if fi < len(frame_ticks):
            nxt = min(nxt, frame_ticks[fi])
        nxt = min(nxt, (k // period + 1) * period)
        if pending:
            nxt = min(nxt, pending[0][0])
        nxt = max(nxt, k + 1)
        if cascade:
            lg = drive.run_mbc(arrs, cs, np.full(nxt - k, p_ref), TICK_S)
        else:
            lg = drive.run_commands(cmd_pattern[k - pattern_start : nxt - pattern_start], TICK_S)
        p_eff_chunk, hyst_state = hyst.apply(lg[:, plant.L_PA], hyst_state)
        p_eff_now = float(p_eff_chunk[-1])
        logs.append(
            np.column_stack(
                [lg, p_eff_chunk, np.full(lg.shape[0], p_ref), np.full(lg.shape[0], u), np.full(lg.shape[0], kf.b)]
            )
        )
        k = nxt

    L = np.vstack(logs)
    df = log_frame(L[:, : plant.L_SIZE])
    p_eff = L[:, plant.L_SIZE]
    ang, tx, ty = act.tip(p_eff, payload_kg)
    df["p_eff_kPa"] = p_eff / 1e3
    df["angle_deg"] = np.degrees(ang)
    df["tip_x_mm"] = tx * 1e3
    df["tip_y_mm"] = ty * 1e3
    df["target_mm"] = [1e3 * _target_at(targets, t - TICK_S) for t in df["time_s"]]
    if cascade:
        df["p_ref_kPa"] = L[:, plant.L_SIZE + 1] / 1e3
        df["tip_y_model_mm"] = act.tip(L[:, plant.L_PHAT], 0.0)[2] * 1e3
        df["tip_y_fused_mm"] = df["tip_y_model_mm"] + L[:, plant.L_SIZE + 3] * 1e3
    else:
        df["decision"] = L[:, plant.L_SIZE + 2].astype(int)
    fr = pd.DataFrame(frames, columns=["time_s", "true_tip_y_m", "measured_tip_y_m", "arrival_s"])
    fr["true_tip_y_mm"] = fr.pop("true_tip_y_m") * 1e3
    fr["measured_tip_y_mm"] = fr.pop("measured_tip_y_m") * 1e3
    metrics = position_metrics(df, targets, duration_s, settle_window_s)
    metrics["controller"] = type(controller).__name__
    metrics["payload_kg"] = payload_kg
    metrics["frames"] = int(len(fr))
    if not cascade:
        active = df["decision"].to_numpy() != 0
        if active.any():
            # mean opening while a valve is being modulated: the fraction of its capacity actually used
            metrics["valve_capacity_fraction"] = float((df["op_hp"] + df["op_lp"]).to_numpy()[active].mean())
    return PositionRun(df, fr, metrics)


def position_metrics(df: pd.DataFrame, targets, duration_s, window_s) -> dict:
    """Final position error of each target segment: mean |target - tip_y| over its last ``window_s``."""
    ends = [t for t, _ in targets[1:]] + [duration_s]
    out = {"final_error_mm": [], "final_tip_y_mm": [], "target_mm": [], "valve_switches": 0, "switches_last_window": []}
    t = df["time_s"].to_numpy()
    for (t0, y), t1 in zip(targets, ends):
        sel = (t > max(t0, t1 - window_s)) & (t <= t1 + 1e-9)
        if not sel.any():
            continue
        err = np.abs(y * 1e3 - df["tip_y_mm"].to_numpy()[sel])
        out["final_error_mm"].append(float(err.mean()))
        out["final_tip_y_mm"].append(float(df["tip_y_mm"].to_numpy()[sel][-1]))
        out["target_mm"].append(y * 1e3)
        u = df["u_hp"].to_numpy()[sel] + df["u_lp"].to_numpy()[sel]
        out["switches_last_window"].append(int(np.sum(np.diff(u) > 0)))
    for c in ("u_hp", "u_lp"):
        u = df[c].to_numpy()
        out["valve_switches"] += int(np.sum(np.diff(u) > 0) + (u[0] > 0))
    return out
