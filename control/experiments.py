"""The paper's experiments (Sections III-C and IV) as functions returning tidy DataFrames and figures.

``run_scenario(name, design=None, duration_s=None, **options) -> ScenarioResult`` with names:

* ``chirp``: model-based open-loop pressure control of a 150-250 kPa sine whose frequency rises 0 -> 1 Hz
  (Fig. "Open-loop pressure control response", simulation), controller model equal to the plant's
  flow factors (the armature dynamics are not in the controller's model, as in the paper).
* ``chirp-mismatch``: Section IV-A. The plant is physical (both 0.7 mm valve seats at Cd = 0.65); the
  controller's presumed flow factors are 1/1.08 (HP) and 1/1.58 (LP) of the plant's, i.e. the paper's
  +8 % / +58 % correction lives in the *controller's model of the whole valve path* (valve, fittings and
  hose), which presumed less conductance than the path has (Cd-equivalents 0.60 and 0.41). It cannot live
  on the orifice: 0.65 x 1.58 = Cd 1.03, which no valve seat has (<= 0.8). The factors are then identified
  from a realistic log (sensor noise 2 kPa RMS and 12-bit quantisation, initial state unknown, the
  identifier using the controller's linear p(V), not the design's) with 95 % intervals, and the chirp is
  repeated with the corrected controller: error before/after.
* ``position``: switching position control (100 ms, the chosen valve modulated by a named schedule) to
  two targets, each from the depressurised state; table of final position errors (paper: 0.30 and 0.36
  mm). With ``repeats=N``: N runs over random targets and seeds (:mod:`control.repeats`), median and 95th
  percentile of the final error and the settled fraction.
* ``loaded``: the same with a 10 g tip payload, beside the unloaded run.
* ``hysteresis``: pressure staircases in different orders through the model-based controller; tip
  against pressure, and the spread of tip positions reached at the same pressure.
* ``cascade``: PI position loop over the model-based pressure loop (no pressure sensor), vision feedback.
* ``fusion``: the cascade fed by the Kalman-fused estimate; estimate errors against truth for vision
  only (delayed, 30 fps), model only, and fused.

Without ``design`` the actuator is the paper's linear ``C_A`` with the assumed tip map
(:func:`control.actuator.paper_actuator`); ``metrics["actuator"]`` says which was used. Every result carries
its ``provenance`` (scenario, options, design file and its p(V), drive and controller parameters, sensor
and seeds), which :mod:`control.logfile` writes into the log's header.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from control import plant
from control.actuator import Actuator, paper_actuator
from control.components.orifice import cd_from_kv
from control.designfile import load_actuator
from control.fusion import BiasKalman
from control.hysteresis import default_pi
from control.identify import identify_kv
from control.mbc import MBCParams, chirp_reference
from control.modulation import Modulation
from control.params import KV_PAPER, RHO_WATER, DriveParams, ValveTiming
from control.position import Camera, CascadeController, SwitchingController, run_position, run_switching_ideal
from control.repeats import period_tip_step_mm, position_statistics
from control.sensors import PressureSensor
from control.simulator import Drive, count_switches, log_frame
from hea_core import paper
from hea_core.errors import InputError, ParameterError
from hea_core.output import nan_to_none

SCENARIOS = ("chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion")
PAPER_POSITION_ERRORS_MM = tuple(round(e * 1e3, 9) for e in paper.FINAL_ERRORS_M)
MISMATCH = (paper.KV_HP_FACTOR, paper.KV_LP_FACTOR)
TICK_S = 1e-3
#: longest simulated time of one run: every scenario logs one row per 1 ms tick
MAX_DURATION_S = 2000.0
#: bytes of one log row (about 20 float columns)
LOG_ROW_BYTES = 20 * 8
#: simulated time of one position-control run unless ``duration_s`` says otherwise
POSITION_DURATION_S = 8.0


@dataclass
class ScenarioResult:
    """A scenario's tidy log (SI or unit-suffixed columns), its figures, its provenance and ``plot(path)``."""

    name: str
    log: pd.DataFrame
    metrics: dict
    tables: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def plot(self, path):
        """Write the scenario's figure (PNG, SVG or PDF by suffix) and return the path."""
        from hea_core import plotting

        return _PLOTTERS[self.name](self, plotting, Path(path))

    def document(self) -> dict:
        """The scenario's JSON document (``hea control simulate --json``): its metrics and its tables, with a
        table's NaN (a deliberate "not applicable", e.g. no paper value for a third point) as null; a NaN
        metric is a model that produced no value and stays an error. Frame logs and per-run tables stay in
        :attr:`tables`."""
        doc = {"scenario": self.name, **self.metrics}
        for k, t in self.tables.items():
            if k not in ("frames", "runs"):
                doc[k] = nan_to_none(t.to_dict(orient="records"))
        return doc


def warm_up() -> None:
    """Compile the plant's loop before a timed run (the real-time factor measures the loop alone)."""
    Drive().run_commands(np.zeros((2, 2)), TICK_S)


def _actuator(design) -> Actuator:
    if design is None:
        return paper_actuator()
    if isinstance(design, Actuator):
        return design
    return load_actuator(design)


def check_duration(duration_s, runs: int = 1) -> None:
    """Refuse durations whose log could not be held (one row per 1 ms tick), naming the size."""
    if duration_s is None:
        return
    if not (math.isfinite(duration_s) and duration_s >= TICK_S):
        raise ParameterError("duration_s", duration_s, f">= {TICK_S} s (one control tick)")
    if duration_s > MAX_DURATION_S:
        rows = duration_s / TICK_S * runs
        raise ParameterError(
            "duration_s",
            duration_s,
            f"<= {MAX_DURATION_S:g} s per run: the log has one row per {TICK_S * 1e3:g} ms tick, so {duration_s:g} s "
            f"would be {rows:.3g} rows (about {rows * LOG_ROW_BYTES / 2**30:.3g} GiB)",
        )


def run_scenario(name: str, design=None, duration_s: float | None = None, **options) -> ScenarioResult:
    """Run one of :data:`SCENARIOS` (see the module docstring); ``options`` go to the scenario function."""
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}", column="scenario")
    check_duration(duration_s)
    act = _actuator(design)
    res = _RUNNERS[name](act, duration_s, **options)
    res.metrics["actuator"] = act.source
    res.provenance = {
        "generator": "control.experiments.run_scenario",
        "scenario": name,
        "duration_s": duration_s,
        "options": {k: _describe(v) for k, v in options.items()},
        "actuator": actuator_provenance(act, design),
        **res.provenance,
    }
    return res


def _describe(v):
    if callable(v) and not isinstance(v, type):
        return f"<{type(v).__name__}>"
    if hasattr(v, "__dataclass_fields__"):
        return {"type": type(v).__name__, **asdict(v)}
    return v


def actuator_provenance(act: Actuator, design=None) -> dict:
    """What a log needs to say about the actuator it was made with: source, file hash, p(V) table."""
    out = {"source": act.source, "volume_m3": act.volume_m3.tolist(), "pressure_Pa": act.pressure_Pa.tolist()}
    if design is not None and not isinstance(design, Actuator):
        p = Path(design)
        out["design_file"] = str(p)
        out["design_sha256"] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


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


def _chirp_run(act, duration, plant_params, mbc, p0=200e3, sensor: PressureSensor | None = None):
    drive = Drive(plant_params, act, p_A0=p0)
    t = (np.arange(int(round(duration / TICK_S))) + 1) * TICK_S
    ref = chirp_reference(t, duration_s=duration)
    arrs = mbc.arrays(TICK_S)
    cs = mbc.initial_state(p0)
    warm_up()
    w0 = time.perf_counter()
    log = drive.run_mbc(arrs, cs, ref, TICK_S)
    wall = time.perf_counter() - w0
    df = log_frame(log)
    if sensor is not None:
        rng = np.random.default_rng(sensor.seed)
        df["pressure_sensor_kPa"] = sensor.read(log[:, plant.L_PA], rng) / 1e3
        df["supply_sensor_kPa"] = sensor.read(log[:, plant.L_PS], rng) / 1e3
    return df, wall


def _drive_provenance(pp: DriveParams, mbc: MBCParams, sensor: PressureSensor | None) -> dict:
    c = asdict(replace(mbc, actuator=None))
    c["actuator"] = mbc.actuator.source
    return {
        "drive_params": asdict(pp),
        "controller": c,
        "sensor": sensor.to_dict() if sensor else None,
        "tick_s": TICK_S,
    }


def chirp(
    act,
    duration_s=None,
    kv_hp=KV_PAPER,
    kv_lp=KV_PAPER,
    tol_kPa=paper.MBC_TOLERANCE_PA / 1e3,
    ideal_valves=False,
    use_measured_supply=False,
    controller_model="linear",
    sensor: PressureSensor | None = None,
) -> ScenarioResult:
    """``controller_model``: "linear" (the paper's p = C_A V; with a design, its secant at 250 kPa) or
    "design" (the controller knows the design's nonlinear p(V)). ``sensor`` adds the pressure sensors'
    readings to the log (default 2 kPa RMS, 12 bit, seed 0)."""
    duration = duration_s or 20.0
    if controller_model not in ("linear", "design"):
        raise ParameterError("controller_model", controller_model, "'linear' or 'design'")
    pp = DriveParams(kv_hp=kv_hp, kv_lp=kv_lp)
    if ideal_valves:
        pp = pp.with_(valve_hp=ValveTiming.ideal(), valve_lp=ValveTiming.ideal())
    mbc = MBCParams(
        kv_hp=kv_hp,
        kv_lp=kv_lp,
        tol_Pa=tol_kPa * 1e3,
        actuator=linearised(act) if controller_model == "linear" else act,
        use_measured_supply=use_measured_supply,
    )
    sensor = sensor or PressureSensor()
    df, wall = _chirp_run(act, duration, pp, mbc, sensor=sensor)
    m = _pressure_metrics(df)
    m.update(
        duration_s=duration,
        sim_wall_s=wall,
        realtime_factor=duration / wall,
        tolerance_kPa=tol_kPa,
        controller_model=controller_model,
        ideal_valves=ideal_valves,
    )
    return ScenarioResult("chirp", df, m, provenance=_drive_provenance(pp, mbc, sensor))


def linearised(act: Actuator) -> Actuator:
    """The controller's actuator model: the paper's linear p = C_A V (C_A from the design's secant at
    250 kPa when a design is given, else the paper's 3.3e11)."""
    if act.source.startswith("paper"):
        return act
    v = float(act.volume(paper.CHIRP_MAX_PA))
    return paper_actuator(C_A_Pa_per_m3=paper.CHIRP_MAX_PA / v, length_m=act.length_m)


def chirp_mismatch(
    act,
    duration_s=None,
    factors=MISMATCH,
    sensor: PressureSensor | None = None,
    identifier_model="linear",
) -> ScenarioResult:
    """Section IV-A with the mismatch in the controller's model of the valve path (module docstring).

    ``identifier_model``: "linear" (the controller's linear p(V): the design's nonlinear p(V) is unknown to
    the identifier, as in a lab) or "true" (the plant's own p(V); a self-consistency check)."""
    duration = duration_s or 20.0
    if identifier_model not in ("linear", "true"):
        raise ParameterError("identifier_model", identifier_model, "'linear' or 'true'")
    for name, f in zip(("factors[0]", "factors[1]"), factors):
        if not (math.isfinite(f) and f > 0):
            raise ParameterError(name, f, "> 0")
    true = DriveParams()  # the physical plant: 0.7 mm seats, Cd 0.65
    model_act = linearised(act)
    presumed = (true.kv_hp / factors[0], true.kv_lp / factors[1])
    before_c = MBCParams(kv_hp=presumed[0], kv_lp=presumed[1], actuator=model_act)
    sensor = sensor or PressureSensor()
    df_b, wall_b = _chirp_run(act, duration, true, before_c, sensor=sensor)
    # identification from the sensors' log of the mismatched run (pressure sensors used offline)
    ident = identify_kv(df_b, DriveParams(), actuator=model_act if identifier_model == "linear" else act, kv0=presumed)
    after_c = replace(before_c, kv_hp=ident.kv_hp, kv_lp=ident.kv_lp)
    df_a, wall_a = _chirp_run(act, duration, true, after_c, sensor=replace(sensor, seed=sensor.seed + 1))
    mb, ma = _pressure_metrics(df_b), _pressure_metrics(df_a)
    df = pd.concat([df_b.assign(phase="presumed"), df_a.assign(phase="corrected")], ignore_index=True)
    d = true.orifice_diameter_m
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
        "identified_factor_hp_ci95": list(ident.factor_hp_ci95),
        "identified_factor_lp_ci95": list(ident.factor_lp_ci95),
        "identified_p0_kPa": ident.p0_Pa / 1e3,
        "true_p0_kPa": 200.0,
        "identifier_model": ident.actuator,
        # whether the identifier's p(V) is the plant's: only then are the injected factors the reference of
        # the identified ones; otherwise these are effective factors of the controller's linear model
        "identifier_model_is_plant": bool(identifier_model == "true" or model_act is act),
        "identification_rms_residual_kPa": ident.rms_residual_Pa / 1e3,
        "identification_residual_lag1_autocorrelation": ident.residual_lag1_autocorrelation,
        "plant_cd_hp": cd_from_kv(true.kv_hp, d, RHO_WATER),
        "plant_cd_lp": cd_from_kv(true.kv_lp, d, RHO_WATER),
        "presumed_cd_equivalent_hp": cd_from_kv(presumed[0], d, RHO_WATER),
        "presumed_cd_equivalent_lp": cd_from_kv(presumed[1], d, RHO_WATER),
        "cd_if_the_mismatch_were_the_orifice_lp": cd_from_kv(KV_PAPER * factors[1], d, RHO_WATER),
        "mismatch_lives_in": "the controller's model of the whole valve path (valve, fittings, hose)",
        "sensor_noise_kPa": sensor.noise_Pa / 1e3,
        "sensor_quantum_kPa": sensor.quantum_Pa / 1e3,
        "duration_s": duration,
        "sim_wall_s": wall_b + wall_a,
        "realtime_factor": 2 * duration / (wall_b + wall_a),
    }
    prov = _drive_provenance(true, before_c, sensor)
    prov["controller_corrected"] = {"kv_hp": ident.kv_hp, "kv_lp": ident.kv_lp}
    return ScenarioResult("chirp-mismatch", df, m, provenance=prov)


# ------------------------------------------------------------------------------------------- position
def default_targets(act: Actuator, payload_kg: float = 0.0):
    """Two targets (m): the tip y the static map gives at 50 and 100 kPa.

    (The FEM-corrected paper tube bends 24 and 56 deg there under its own weight, tip y 33 and 75 mm. The
    earlier, stiffer model's 100 and 200 kPa moved down: at 200 kPa the tube's tip y is at its maximum,
    122 mm at 139 deg, where no tip-y loop can hold it: ``Actuator.max_tip_y_pressure``.)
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


def position(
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
    (``schedule``, ``duty``, ``pulse_ms``, ``pwm_period_ms``; :mod:`control.modulation`); the camera by
    ``noise_mm``, ``fps``, ``latency_ms`` unless ``camera`` is given. ``repeats``: that many runs over
    random targets (static tip at pressures uniform in ``target_range_kPa``) and seeds instead
    (:func:`control.repeats.position_statistics`). ``pwm_period_s`` (the former option) selects the "pwm"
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
        check_duration(duration, int(repeats))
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
    res = _position_runs(act, duration, ctl, payload_kg, targets, cam, sensor, name, hysteresis=hysteresis)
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


def loaded(act, duration_s=None, payload_kg=paper.LOADED_PAYLOAD_KG, **kw) -> ScenarioResult:
    if kw.get("repeats") is not None:
        raise ParameterError("repeats", kw["repeats"], "None for 'loaded' (use 'position' with payload_kg)")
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
        mbc=MBCParams(tol_Pa=3e3, actuator=linearised(act)),
    )
    return _position_runs(
        act,
        duration_s or POSITION_DURATION_S,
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
    check_duration(hold * len(levels_kPa))
    ref = np.repeat(np.asarray(levels_kPa, dtype=float) * 1e3, n_hold)
    mbc = MBCParams(actuator=linearised(act), tol_Pa=5e3)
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
    if "runs" in res.tables:
        return _plot_repeats(res, plotting, path)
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


def _plot_repeats(res, plotting, path):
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
