"""``position``: switching position control to two targets, each from the depressurised state.

Switching control (100 ms, the chosen valve modulated by a named schedule); table of final position errors
(paper: 0.30 and 0.36 mm). With ``repeats=N``: N runs over random targets and seeds
(:mod:`control.statistics.repeats`), median and 95th percentile of the final error and the settled
fraction. The runs, the controller and camera builders and the plot are shared by ``loaded``, ``cascade``
and ``fusion``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from control.controllers.fusion import BiasKalman
from control.controllers.modulation import Modulation
from control.controllers.position import (
    Camera,
    SwitchingController,
    run_position,
    run_switching_ideal,
)
from control.models.actuator import Actuator
from control.plant.drive import Drive, count_switches
from control.plant.params import DriveParams
from control.scenarios.common import TICK_S, ScenarioResult, check_duration, warm_up
from control.statistics.repeats import KEEP_LOGS, period_tip_step_mm, position_statistics
from hea_core import paper
from hea_core.errors import ParameterError

NAME = "position"
PAPER_POSITION_ERRORS_MM = tuple(round(e * 1e3, 9) for e in paper.FINAL_ERRORS_M)
#: simulated time of one position-control run unless ``duration_s`` says otherwise
POSITION_DURATION_S = 8.0


def default_targets(act: Actuator, payload_kg: float = 0.0):
    """Two targets (m): the tip y the static map gives at 50 and 100 kPa.

    (The FEM-corrected paper tube bends 24 and 56 deg there under its own weight, tip y 33 and 75 mm. The
    earlier, stiffer model's 100 and 200 kPa moved down: at 200 kPa the tube's tip y is at its maximum,
    122 mm at 139 deg, where no tip-y loop can hold it: ``Actuator.max_tip_y_pressure``.)
    """
    return [float(act.tip(50e3, payload_kg)[2]), float(act.tip(100e3, payload_kg)[2])]


def check_reachable(targets, act: Actuator, payload_kg: float = 0.0) -> None:
    """Refuse tip-y targets (m) outside the actuator's rising branch (0 kPa to the tip-y maximum,
    :meth:`Actuator.max_tip_y_pressure`): a loop never reaches them, and its final error would only say how
    far away they are."""
    p_top = act.max_tip_y_pressure(payload_kg)
    y_lo, y_hi = float(act.tip(0.0, payload_kg)[2]), float(act.tip(p_top, payload_kg)[2])
    bad = [round(t * 1e3, 3) for t in targets if not y_lo <= t <= y_hi]
    if bad:
        raise ParameterError(
            "targets_mm",
            bad,
            f"tip y between {y_lo * 1e3:.1f} and {y_hi * 1e3:.1f} mm (0 kPa and the tip-y maximum at "
            f"{p_top / 1e3:.0f} kPa of this actuator)",
        )


def position_runs(
    act, duration, controller, payload_kg, targets, camera, sensor, name, kalman_r_m2=None, hysteresis=None
):
    targets = targets or default_targets(act)
    check_reachable(targets, act, payload_kg)
    runs, rows, frames = [], [], []
    warm_up()
    wall = 0.0
    for i, y in enumerate(targets, start=1):
        kf = BiasKalman(r_m2=kalman_r_m2) if kalman_r_m2 else None  # a fresh filter per run
        w0 = time.perf_counter()
        r = run_position(
            [(0.0, y)],
            duration,
            controller,
            actuator=act,
            payload_kg=payload_kg,
            camera=camera,
            sensor=sensor,
            kalman=kf,
            hysteresis=hysteresis,
        )
        wall += time.perf_counter() - w0
        runs.append(r.log.assign(run=i))
        frames.append(r.frames.assign(run=i))
        rows.append(
            {
                "point": f"Desired Point {i}",
                "target_mm": y * 1e3,
                "final_tip_y_mm": r.metrics["final_tip_y_mm"][0],
                "position_error_mm": r.metrics["final_error_mm"][0],
                "switches_last_0_5_s": r.metrics["switches_last_window"][0],
                "paper_error_mm": PAPER_POSITION_ERRORS_MM[i - 1] if i <= 2 else math.nan,
                "valve_capacity_fraction": r.metrics.get("valve_capacity_fraction", math.nan),
                "initial_tip_y_mm": float(r.log["tip_y_mm"].iloc[0]),
            }
        )
    df = pd.concat(runs, ignore_index=True)
    table = pd.DataFrame(rows)
    m = {
        "final_error_mm": table["position_error_mm"].tolist(),
        "target_mm": table["target_mm"].tolist(),
        "paper_final_error_mm": list(PAPER_POSITION_ERRORS_MM),
        "valve_switches": int(sum(count_switches(g[c]) for _, g in df.groupby("run") for c in ("u_hp", "u_lp"))),
        "payload_kg": payload_kg,
        "duration_s": duration * len(targets),
        "sim_wall_s": wall,
        "realtime_factor": duration * len(targets) / wall,
        "limit_cycling": bool((table["switches_last_0_5_s"] > 0).any()),
    }
    cap = table["valve_capacity_fraction"].dropna()
    if len(cap):
        m["valve_capacity_fraction"] = float(cap.mean())
    return ScenarioResult(name, df, m, {"errors": table, "frames": pd.concat(frames, ignore_index=True)})


def switching_controller(
    threshold_mm=0.5,
    schedule="block",
    duty=0.2,
    pulse_ms=paper.MIN_VALVE_COMMAND_S * 1e3,
    pwm_period_ms=25.0,
    period_s=paper.SWITCHING_PERIOD_S,
    min_command_ms=paper.MIN_VALVE_COMMAND_S * 1e3,
) -> SwitchingController:
    """The switching controller from the options people type (mm, ms)."""
    mod = Modulation(
        schedule=schedule,
        duty=duty,
        pulse_s=pulse_ms * 1e-3,
        pwm_period_s=pwm_period_ms * 1e-3,
        min_command_s=min_command_ms * 1e-3,
    )
    return SwitchingController(period_s=period_s, threshold_m=threshold_mm * 1e-3, modulation=mod).validate()


def camera_from(noise_mm=0.1, fps=30.0, latency_ms=40.0, can_delay_ms=paper.CAN_DELAY_S * 1e3, seed=0) -> Camera:
    """The camera from the options people type (mm, ms)."""
    return Camera(fps, latency_ms * 1e-3, can_delay_ms * 1e-3, noise_mm * 1e-3, seed).validate()


def run(
    act,
    duration_s=None,
    targets=None,
    threshold_mm=0.5,
    schedule="block",
    duty=0.2,
    pulse_ms=5.0,
    pwm_period_ms=25.0,
    min_command_ms=5.0,
    period_s=paper.SWITCHING_PERIOD_S,
    camera=None,
    noise_mm=0.1,
    fps=30.0,
    latency_ms=40.0,
    sensor=None,
    payload_kg=0.0,
    hysteresis=None,
    repeats=None,
    seed=0,
    target_range_kPa=(100.0, paper.CHIRP_MAX_PA / 1e3),
    pwm_period_s=None,
    name="position",
) -> ScenarioResult:
    """Switching control; ``targets`` in m (default :func:`default_targets`); the modulation by name
    (``schedule``, ``duty``, ``pulse_ms``, ``pwm_period_ms``; :mod:`control.controllers.modulation`); the camera by
    ``noise_mm``, ``fps``, ``latency_ms`` unless ``camera`` is given. ``repeats``: that many runs over
    random targets (static tip at pressures uniform in ``target_range_kPa``) and seeds instead
    (:func:`control.statistics.repeats.position_statistics`). ``pwm_period_s`` (the former option) selects the "pwm"
    schedule with that carrier."""
    if pwm_period_s is not None:
        # the former option (a pulse train of duty x period): the "pwm" schedule with that carrier
        schedule, pwm_period_ms = "pwm", pwm_period_s * 1e3
    ctl = switching_controller(threshold_mm, schedule, duty, pulse_ms, pwm_period_ms, period_s, min_command_ms)
    cam = camera or camera_from(noise_mm, fps, latency_ms, seed=seed)
    duration = duration_s or POSITION_DURATION_S
    if repeats is not None:
        if sensor is not None or targets is not None:
            raise ParameterError("repeats", repeats, "without a sensor or fixed targets (runs draw their own)")
        check_duration(duration, min(int(repeats), KEEP_LOGS))
        run_switching_ideal(0.01, 0.2)  # compile the loop before the clock starts
        w0 = time.perf_counter()
        lo, hi = target_range_kPa
        runs, summ, logs = position_statistics(
            act, ctl, cam, int(repeats), seed, duration, (lo * 1e3, hi * 1e3), payload_kg, hysteresis
        )
        wall = time.perf_counter() - w0
        summ.update(
            sim_wall_s=wall,
            realtime_factor=duration * int(repeats) / wall,
            paper_final_error_mm=list(PAPER_POSITION_ERRORS_MM),
            payload_kg=payload_kg,
        )
        return ScenarioResult(name, pd.concat(logs, ignore_index=True), summ, {"runs": runs})
    res = position_runs(act, duration, ctl, payload_kg, targets, cam, sensor, name, hysteresis=hysteresis)
    res.metrics["threshold_mm"] = threshold_mm
    res.metrics["schedule"] = schedule
    res.metrics["modulation"] = ctl.modulation.describe()
    # why the error is what it is: tip motion of one modulated controller period near each target
    res.metrics["tip_step_per_period_mm"] = [
        period_tip_step_mm(act, y * 1e-3, ctl, payload_kg) for y in res.metrics["target_mm"]
    ]
    return res


def tip_step_mm(act, tip_y_m: float, commands=None, payload_kg: float = 0.0) -> float:
    """Tip-y change (mm) caused by valve ``commands`` ((n, 2) array of u_HP, u_LP per 1 ms tick; default
    one 5 ms HP pulse), starting at rest at the pressure that puts the tip at ``tip_y_m``, after 20 ms of
    settling: the position resolution of a loop that drives these valves with those commands."""
    if commands is None:
        commands = np.array([[1, 0]] * 5)
    p0 = float(act.pressure_for_tip_y(tip_y_m, payload_kg))
    d = Drive(DriveParams(), act, p_A0=p0)
    d.run_commands(np.asarray(commands), TICK_S)
    d.run_commands(np.zeros((20, 2)), TICK_S)
    return float((act.tip(d.pressure_Pa, payload_kg)[2] - act.tip(p0, payload_kg)[2]) * 1e3)


def plot(res, plotting, path):
    if "runs" in res.tables:
        return plot_repeats(res, plotting, path)
    fig, axes = plotting.new_figure(2, 1, size=(7.0, 5.0), sharex=True)
    groups = res.log.groupby(["payload_kg", "run"]) if "payload_kg" in res.log else res.log.groupby("run")
    for key, g in groups:
        # key: the target's number, or (payload kg, target number) for the loaded scenario
        lab = f"target {key[1]}, {key[0] * 1e3:g} g payload" if isinstance(key, tuple) else f"target {key}"
        axes[0].plot(g["time_s"], g["tip_y_mm"], lw=0.8, label=lab)
        axes[0].plot(g["time_s"], g["target_mm"], "k:", lw=0.6)
        if "tip_y_fused_mm" in g and res.name == "fusion":
            axes[0].plot(g["time_s"], g["tip_y_fused_mm"], lw=0.6, alpha=0.7, label=f"{lab}, fused estimate")
        axes[1].plot(g["time_s"], g["pressure_kPa"], lw=0.8)
    axes[0].set_ylabel("tip y (mm)")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    frac = res.metrics.get("valve_capacity_fraction")
    how = f", valves at {100 * frac:.0f} % of capacity" if isinstance(frac, float) and frac == frac else ""
    title = {"position": "switching control", "loaded": "switching control, loaded and unloaded"}.get(
        res.name, res.name
    )
    mod = res.metrics.get("modulation")
    axes[0].set_title(f"{title}: tip position{how}" + (f", {mod}" if mod else "") + " (simulation)", fontsize=9)
    axes[1].set_ylabel("tube pressure (kPa)")
    axes[1].set_xlabel("time (s)")
    return plotting.save(fig, path)


def plot_repeats(res, plotting, path):
    runs = res.tables["runs"]
    m = res.metrics
    fig, axes = plotting.new_figure(1, 2, size=(10.0, 3.8))
    for run, g in res.log.groupby("run"):
        axes[0].plot(g["time_s"], g["tip_y_mm"] - g["target_mm"], lw=0.8, label=f"run {run}")
    axes[0].axhspan(-m["threshold_mm"], m["threshold_mm"], color="0.85", label="dead band")
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("tip y - target (mm)")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"{m['modulation']}: first runs")
    err = runs["final_error_mm"].to_numpy()
    bins = np.linspace(0, max(float(err.max()), m["threshold_mm"]) * 1.05 + 1e-9, 26)
    axes[1].hist(err[runs["settled"]], bins=bins, color="C0", label="settled")
    axes[1].hist(err[~runs["settled"]], bins=bins, color="C3", alpha=0.7, label="still switching")
    axes[1].axvline(m["threshold_mm"], color="k", ls=":", lw=0.8, label="dead band")
    for e in m.get("paper_final_error_mm", []):
        axes[1].axvline(e, color="C2", ls="--", lw=0.8)
    axes[1].set_xlabel("final error, last 0.5 s (mm); dashed: the paper's 0.30, 0.36")
    axes[1].set_ylabel("runs")
    axes[1].legend(fontsize=7)
    axes[1].set_title(
        f"{m['repeats']} runs: p50 {m['final_error_mm_p50']:.2f} mm, p95 {m['final_error_mm_p95']:.2f} mm, "
        f"settled {m['settled_fraction']:.0%}",
        fontsize=9,
    )
    return plotting.save(fig, path)
