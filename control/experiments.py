"""The paper's experiments (Sections III-C and IV) as functions returning tidy DataFrames and figures.

``run_scenario(name, design=None, duration_s=None, **options) -> ScenarioResult`` with names:

* ``chirp``: model-based open-loop pressure control of a 150-250 kPa sine whose frequency rises 0 -> 1 Hz
  (Fig. "Open-loop pressure control response", simulation), controller model equal to the plant's
  flow factors (the armature dynamics are not in the controller's model, as in the paper).
* ``chirp-mismatch``: the plant's flow factors 8 % (HP) and 58 % (LP) above the controller's presumed
  ones (Section IV-A); the flow factors are then identified from the logged response
  (:mod:`control.identify`) and the chirp repeated with the corrected controller: error before/after.
* ``position``: switching position control (100 ms, modulated valves) to two targets, each from the
  depressurised state; table of final position errors (paper: 0.30 and 0.36 mm).
* ``loaded``: the same with a 10 g tip payload, beside the unloaded run.
* ``hysteresis``: pressure staircases in different orders through the model-based controller; tip
  against pressure, and the spread of tip positions reached at the same pressure.
* ``cascade``: PI position loop over the model-based pressure loop (no pressure sensor), vision feedback.
* ``fusion``: the cascade fed by the Kalman-fused estimate; estimate errors against truth for vision
  only (delayed, 30 fps), model only, and fused.

Without ``design`` the actuator is the paper's linear ``C_A`` with the assumed tip map
(:func:`control.actuator.paper_actuator`); ``metrics["actuator"]`` says which was used.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from control import plant
from control.actuator import Actuator, paper_actuator
from control.designfile import load_actuator
from control.fusion import BiasKalman
from control.hysteresis import default_pi
from control.identify import identify_kv
from control.mbc import MBCParams, chirp_reference, warm_up
from control.params import KV_PAPER, DriveParams
from control.position import Camera, CascadeController, SwitchingController, run_position
from control.simulator import Drive, count_switches, log_frame
from hea_core.errors import InputError, ParameterError

SCENARIOS = ("chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion")
PAPER_POSITION_ERRORS_MM = (0.30, 0.36)
MISMATCH = (1.08, 1.58)
TICK_S = 1e-3


@dataclass
class ScenarioResult:
    """A scenario's tidy log (SI or unit-suffixed columns), its figures and a ``plot(path)`` method."""

    name: str
    log: pd.DataFrame
    metrics: dict
    tables: dict = field(default_factory=dict)

    def plot(self, path):
        """Write the scenario's figure (PNG/SVG by suffix) and return the path."""
        from hea_core import plotting

        return _PLOTTERS[self.name](self, plotting, Path(path))


def _actuator(design) -> Actuator:
    if design is None:
        return paper_actuator()
    if isinstance(design, Actuator):
        return design
    return load_actuator(design)


def run_scenario(name: str, design=None, duration_s: float | None = None, **options) -> ScenarioResult:
    """Run one of :data:`SCENARIOS` (see the module docstring); ``options`` go to the scenario function."""
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}", column="scenario")
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s >= TICK_S):
        raise ParameterError("duration_s", duration_s, f">= {TICK_S} s (one control tick)")
    act = _actuator(design)
    res = _RUNNERS[name](act, duration_s, **options)
    res.metrics["actuator"] = act.source
    return res


# ---------------------------------------------------------------------------------------------- chirp
def _pressure_metrics(df: pd.DataFrame, skip_s: float = 0.0) -> dict:
    sel = df["time_s"] > skip_s
    e = (df["p_ref_kPa"] - df["pressure_kPa"])[sel]
    est = (df["p_hat_kPa"] - df["pressure_kPa"])[sel]
    u = df["u_hp"].to_numpy(), df["u_lp"].to_numpy()
    return {
        "rms_error_kPa": float(np.sqrt(np.mean(e**2))),
        "max_error_kPa": float(np.max(np.abs(e))),
        "estimate_rms_error_kPa": float(np.sqrt(np.mean(est**2))),
        "valve_switches": count_switches(u[0]) + count_switches(u[1]),
        "min_command_ms": _min_run_ms(u[0], u[1]),
    }


def _min_run_ms(*us) -> float:
    """Shortest run of 1s in any command sequence (ms), the pulse length the valves were asked for."""
    best = math.inf
    for u in us:
        u = np.concatenate([[0], np.asarray(u, dtype=int), [0]])
        d = np.diff(u)
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        if starts.size:
            best = min(best, float(np.min(ends - starts)) * TICK_S * 1e3)
    return best if math.isfinite(best) else 0.0


def _chirp_run(act, duration, plant_params, mbc, p0=200e3):
    drive = Drive(plant_params, act, p_A0=p0)
    t = (np.arange(int(round(duration / TICK_S))) + 1) * TICK_S
    ref = chirp_reference(t, duration_s=duration)
    arrs = mbc.arrays(TICK_S)
    cs = mbc.initial_state(p0)
    warm_up()
    w0 = time.perf_counter()
    log = drive.run_mbc(arrs, cs, ref, TICK_S)
    wall = time.perf_counter() - w0
    return log_frame(log), wall


def chirp(
    act,
    duration_s=None,
    kv_hp=KV_PAPER,
    kv_lp=KV_PAPER,
    tol_kPa=10.0,
    ideal_valves=False,
    use_measured_supply=False,
    controller_model="linear",
) -> ScenarioResult:
    """``controller_model``: "linear" (the paper's p = C_A V; with a design, its secant at 250 kPa) or
    "design" (the controller knows the design's nonlinear p(V))."""
    duration = duration_s or 20.0
    from control.params import ValveTiming

    if controller_model not in ("linear", "design"):
        raise ParameterError("controller_model", controller_model, "'linear' or 'design'")
    pp = DriveParams(kv_hp=kv_hp, kv_lp=kv_lp)
    if ideal_valves:
        pp = pp.with_(valve_hp=ValveTiming.ideal(), valve_lp=ValveTiming.ideal())
    mbc = MBCParams(
        kv_hp=kv_hp,
        kv_lp=kv_lp,
        tol_Pa=tol_kPa * 1e3,
        actuator=_linearised(act) if controller_model == "linear" else act,
        use_measured_supply=use_measured_supply,
    )
    df, wall = _chirp_run(act, duration, pp, mbc)
    m = _pressure_metrics(df)
    m.update(
        duration_s=duration,
        sim_wall_s=wall,
        realtime_factor=duration / wall,
        tolerance_kPa=tol_kPa,
        controller_model=controller_model,
        ideal_valves=ideal_valves,
    )
    return ScenarioResult("chirp", df, m)


def _linearised(act: Actuator) -> Actuator:
    """The controller's actuator model: the paper's linear p = C_A V (C_A from the design's secant at
    250 kPa when a design is given, else the paper's 3.3e11)."""
    if act.source.startswith("paper"):
        return act
    v = float(act.volume(250e3))
    return paper_actuator(C_A_Pa_per_m3=250e3 / v, length_m=act.length_m)


def chirp_mismatch(act, duration_s=None, factors=MISMATCH) -> ScenarioResult:
    duration = duration_s or 20.0
    true = DriveParams(kv_hp=KV_PAPER * factors[0], kv_lp=KV_PAPER * factors[1])
    model_act = _linearised(act)
    before_c = MBCParams(actuator=model_act)
    df_b, wall_b = _chirp_run(act, duration, true, before_c)
    # identification from the logged pressure response of the mismatched run (pressure sensor used offline)
    ident = identify_kv(df_b, DriveParams(), actuator=act)
    after_c = replace(before_c, kv_hp=ident.kv_hp, kv_lp=ident.kv_lp)
    df_a, wall_a = _chirp_run(act, duration, true, after_c)
    mb, ma = _pressure_metrics(df_b), _pressure_metrics(df_a)
    df = pd.concat([df_b.assign(phase="presumed"), df_a.assign(phase="corrected")], ignore_index=True)
    m = {
        "rms_error_kPa": ma["rms_error_kPa"],
        "max_error_kPa": ma["max_error_kPa"],
        "rms_error_before_kPa": mb["rms_error_kPa"],
        "max_error_before_kPa": mb["max_error_kPa"],
        "rms_error_after_kPa": ma["rms_error_kPa"],
        "max_error_after_kPa": ma["max_error_kPa"],
        "valve_switches": ma["valve_switches"],
        "valve_switches_before": mb["valve_switches"],
        "true_factor_hp": factors[0],
        "true_factor_lp": factors[1],
        "identified_factor_hp": ident.factor_hp,
        "identified_factor_lp": ident.factor_lp,
        "identification_rms_residual_kPa": ident.rms_residual_Pa / 1e3,
        "duration_s": duration,
        "sim_wall_s": wall_b + wall_a,
        "realtime_factor": 2 * duration / (wall_b + wall_a),
    }
    return ScenarioResult("chirp-mismatch", df, m)


# ------------------------------------------------------------------------------------------- position
def default_targets(act: Actuator, payload_kg: float = 0.0):
    """Two targets (m): the tip y the static map gives at 50 and 100 kPa.

    (The FEM-corrected paper tube bends 28 and 60 deg there; at 200 kPa it bends 141 deg and curls out of
    the synthetic camera's view, so the targets of the earlier, stiffer model, 100 and 200 kPa, moved down.)
    """
    return [float(act.tip(50e3, payload_kg)[2]), float(act.tip(100e3, payload_kg)[2])]


def _position_runs(
    act, duration, controller, payload_kg, targets, camera, sensor, name, kalman_r_m2=None, hysteresis=None
):
    targets = targets or default_targets(act)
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


def position(
    act,
    duration_s=None,
    targets=None,
    threshold_mm=0.5,
    duty=0.2,
    pwm_period_s=0.025,
    period_s=0.1,
    camera=None,
    sensor=None,
    payload_kg=0.0,
    hysteresis=None,
) -> ScenarioResult:
    """Switching control; ``targets`` in m (default :func:`default_targets`); ``duty``/``pwm_period_s``
    set the valve modulation (default 5 ms of every 25 ms: 17 % of capacity with the armature timings)."""
    ctl = SwitchingController(period_s=period_s, threshold_m=threshold_mm * 1e-3, duty=duty, pwm_period_s=pwm_period_s)
    res = _position_runs(
        act, duration_s or 8.0, ctl, payload_kg, targets, camera, sensor, "position", hysteresis=hysteresis
    )
    res.metrics["threshold_mm"] = threshold_mm
    # why the error is what it is: tip motion of one modulated controller period near each target
    res.metrics["tip_step_per_period_mm"] = [
        tip_step_mm(act, y * 1e-3, ctl.pattern(1), payload_kg) for y in res.metrics["target_mm"]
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


def loaded(act, duration_s=None, payload_kg=0.01, **kw) -> ScenarioResult:
    un = position(act, duration_s, **kw)
    lo = position(act, duration_s, payload_kg=payload_kg, **kw)
    df = pd.concat([un.log.assign(payload_kg=0.0), lo.log.assign(payload_kg=payload_kg)], ignore_index=True)
    tab = pd.concat(
        [un.tables["errors"].assign(payload_kg=0.0), lo.tables["errors"].assign(payload_kg=payload_kg)],
        ignore_index=True,
    )
    m = {
        "final_error_mm": lo.metrics["final_error_mm"],
        "final_error_unloaded_mm": un.metrics["final_error_mm"],
        "initial_tip_y_unloaded_mm": float(un.log["tip_y_mm"].iloc[0]),
        "initial_tip_y_loaded_mm": float(lo.log["tip_y_mm"].iloc[0]),
        "payload_kg": payload_kg,
        "valve_switches": lo.metrics["valve_switches"],
        "sim_wall_s": un.metrics["sim_wall_s"] + lo.metrics["sim_wall_s"],
        "duration_s": un.metrics["duration_s"] + lo.metrics["duration_s"],
    }
    m["realtime_factor"] = m["duration_s"] / m["sim_wall_s"]
    return ScenarioResult("loaded", df, m, {"errors": tab})


def cascade(
    act,
    duration_s=None,
    targets=None,
    feedback="vision",
    camera=None,
    sensor=None,
    kp_Pa_per_mm=500.0,
    ki_Pa_per_mm_s=2500.0,
    payload_kg=0.0,
    name="cascade",
    kalman_r_m2=None,
    hysteresis=None,
) -> ScenarioResult:
    """PI (gains per mm of tip error) over the model-based loop (tolerance 3 kPa); vision feedback."""
    ctl = CascadeController(
        kp_Pa_per_m=kp_Pa_per_mm * 1e3,
        ki_Pa_per_m_s=ki_Pa_per_mm_s * 1e3,
        feedback=feedback,
        mbc=MBCParams(tol_Pa=3e3, actuator=_linearised(act)),
    )
    return _position_runs(
        act,
        duration_s or 8.0,
        ctl,
        payload_kg,
        targets,
        camera,
        sensor,
        name,
        kalman_r_m2=kalman_r_m2,
        hysteresis=hysteresis,
    )


def fusion(
    act, duration_s=None, targets=None, noise_mm=0.2, camera=None, sensor=None, hysteresis=None
) -> ScenarioResult:
    """Cascade on the fused estimate; the ideal camera adds ``noise_mm`` (seed 1) unless a sensor is given."""
    cam = camera or Camera(noise_m=noise_mm * 1e-3, seed=1)
    res = cascade(
        act,
        duration_s,
        targets,
        feedback="fused",
        camera=cam,
        sensor=sensor,
        name="fusion",
        kalman_r_m2=max(noise_mm * 1e-3, 0.05e-3) ** 2,
        hysteresis=hysteresis,
    )
    # estimator errors against the truth, over every tick (1 kHz)
    df = res.log
    truth = df["tip_y_mm"].to_numpy()
    vision = _vision_zoh(df, res.tables["frames"])
    out = {}
    for label, est in (
        ("fused", df["tip_y_fused_mm"].to_numpy()),
        ("model", df["tip_y_model_mm"].to_numpy()),
        ("vision", vision),
    ):
        ok = np.isfinite(est)
        out[f"{label}_rms_error_mm"] = float(np.sqrt(np.mean((est[ok] - truth[ok]) ** 2)))
    res.metrics.update(out)
    res.metrics["camera_noise_mm"] = noise_mm
    res.log["tip_y_vision_mm"] = vision
    return res


def _vision_zoh(df, frames):
    """Latest delivered camera reading at each tick (NaN before the first): what vision alone gives."""
    out = np.full(len(df), np.nan)
    for run, g in df.groupby("run"):
        f = frames[(frames["run"] == run) & frames["measured_tip_y_mm"].notna()]
        t = g["time_s"].to_numpy()
        # a reading arriving at tick k is used from the start of tick k, i.e. for rows with time > arrival
        k = np.searchsorted(f["arrival_s"].to_numpy(), t - 1e-3 + 1e-9, side="right") - 1
        vals = np.where(k >= 0, f["measured_tip_y_mm"].to_numpy()[np.clip(k, 0, None)], np.nan)
        out[g.index.to_numpy()] = vals
    return out


# ----------------------------------------------------------------------------------------- hysteresis
def hysteresis(
    act, duration_s=None, levels_kPa=(0, 100, 200, 300, 200, 100, 0, 200, 300, 100, 200), hold_s=None, payload_kg=0.0
) -> ScenarioResult:
    """Pressure staircase through the model-based controller (pressure measured for the figure, as in
    the paper's experiment); the PI hysteresis makes the tip at equal pressure depend on the path."""
    hold = hold_s or ((duration_s / len(levels_kPa)) if duration_s else 1.0)
    n_hold = int(round(hold / TICK_S))
    if n_hold < 1:
        raise ParameterError(
            "hold_s" if hold_s else "duration_s",
            hold_s or duration_s,
            f"at least {TICK_S} s per pressure level ({len(levels_kPa)} levels)",
        )
    ref = np.repeat(np.asarray(levels_kPa, dtype=float) * 1e3, n_hold)
    mbc = MBCParams(actuator=_linearised(act), tol_Pa=5e3)
    drive = Drive(DriveParams(), act, p_A0=ref[0])
    warm_up()
    w0 = time.perf_counter()
    log = drive.run_mbc(mbc.arrays(TICK_S), mbc.initial_state(ref[0]), ref, TICK_S)
    wall = time.perf_counter() - w0
    df = log_frame(log)
    hy = default_pi()
    p_eff, _ = hy.apply(log[:, plant.L_PA])
    ang, tx, ty = act.tip(p_eff, payload_kg)
    df["tip_y_mm"] = ty * 1e3
    df["angle_deg"] = np.degrees(ang)
    df["step"] = np.repeat(np.arange(len(levels_kPa)), n_hold)
    # tip at the end of each hold, grouped by the nominal level
    ends = df.groupby("step").tail(1).assign(level_kPa=list(levels_kPa))
    # the path's signature: tip minus the hysteresis-free tip at the same (actual) pressure
    ends["tip_minus_static_mm"] = ends["tip_y_mm"] - act.tip(ends["pressure_kPa"].to_numpy() * 1e3, payload_kg)[2] * 1e3
    spread = ends.groupby("level_kPa")["tip_y_mm"].agg(lambda s: float(s.max() - s.min()))
    pres_spread = ends.groupby("level_kPa")["pressure_kPa"].agg(lambda s: float(s.max() - s.min()))
    off = ends["tip_minus_static_mm"]
    m = {
        "tip_spread_at_equal_level_mm": {f"{k:g}": v for k, v in spread.items()},
        "pressure_spread_at_equal_level_kPa": {f"{k:g}": v for k, v in pres_spread.items()},
        "path_offset_range_mm": float(off.max() - off.min()),
        "loop_width_kPa": 2 * float(np.dot(hy.weights, hy.thresholds)) / 1e3,
        "hysteresis_model": hy.to_dict(),
        "duration_s": float(df["time_s"].iloc[-1]),
        "sim_wall_s": wall,
        "realtime_factor": float(df["time_s"].iloc[-1]) / wall,
        "valve_switches": count_switches(df["u_hp"]) + count_switches(df["u_lp"]),
    }
    return ScenarioResult(
        "hysteresis", df, m, {"holds": ends[["step", "level_kPa", "pressure_kPa", "tip_y_mm", "tip_minus_static_mm"]]}
    )


_RUNNERS = {
    "chirp": chirp,
    "chirp-mismatch": chirp_mismatch,
    "position": position,
    "loaded": loaded,
    "hysteresis": hysteresis,
    "cascade": cascade,
    "fusion": fusion,
}


# ------------------------------------------------------------------------------------------------ plots
def _plot_pressure(res, plotting, path):
    fig, axes = plotting.new_figure(2, 1, size=(7.0, 5.0), sharex=True)
    for phase, g in res.log.groupby("phase") if "phase" in res.log else [("", res.log)]:
        axes[0].plot(g["time_s"], g["pressure_kPa"], lw=0.8, label=f"plant {phase}".strip())
    g0 = res.log[res.log.get("phase", "") == "presumed"] if "phase" in res.log else res.log
    axes[0].plot(g0["time_s"], g0["p_ref_kPa"], "k--", lw=0.8, label="reference")
    axes[0].set_ylabel("pressure (kPa)")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[0].set_title(f"{res.name}: model-based open-loop pressure control (simulation)")
    axes[1].step(g0["time_s"], g0["u_hp"], lw=0.6, label="HP valve (fill)")
    axes[1].step(g0["time_s"], -g0["u_lp"], lw=0.6, label="LP valve (drain), shown negative")
    axes[1].set_ylabel("valve command\n(1 = open)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return plotting.save(fig, path)


def _plot_position(res, plotting, path):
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
    axes[0].set_title(f"{res.name}: tip position control{how} (simulation)")
    axes[1].set_ylabel("tube pressure (kPa)")
    axes[1].set_xlabel("time (s)")
    return plotting.save(fig, path)


def _plot_hysteresis(res, plotting, path):
    fig, ax = plotting.new_figure(1, 1, size=(5.5, 4.2))
    ax.plot(res.log["pressure_kPa"], res.log["tip_y_mm"], lw=0.8)
    h = res.tables["holds"]
    ax.plot(h["pressure_kPa"], h["tip_y_mm"], "o", ms=4)
    ax.set_xlabel("tube pressure (kPa)")
    ax.set_ylabel("tip y (mm)")
    ax.set_title("System hysteresis (simulation, Prandtl-Ishlinskii, assumed weights)")
    return plotting.save(fig, path)


_PLOTTERS = {
    "chirp": _plot_pressure,
    "chirp-mismatch": _plot_pressure,
    "position": _plot_position,
    "loaded": _plot_position,
    "cascade": _plot_position,
    "fusion": _plot_position,
    "hysteresis": _plot_hysteresis,
}
