"""The pressure scenarios' shared run, figures, provenance and plot (``chirp``, ``chirp-mismatch``)."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, replace

import numpy as np
import pandas as pd

from control.controllers.mbc import MBCParams, chirp_reference
from control.models.sensors import PressureSensor
from control.plant import loop
from control.plant.drive import Drive, count_switches, log_frame
from control.plant.params import DriveParams
from control.scenarios.common import TICK_S, warm_up


def pressure_metrics(df: pd.DataFrame, skip_s: float = 0.0, skip_rows: int = 0, period_rows: int = 0) -> dict:
    """Errors against the true pressure per 1 ms tick, from ``skip_s`` (log time) and row ``skip_rows`` on.

    With ``period_rows`` (the controller's ticks per decision) and a sensor column in the log, also the error
    as a device logs it: per controller period, the reference of its decision against the mean of the
    period's sensor readings (``sensor_period_rms_error_kPa``; the rig's ``rms_error_kPa``)."""
    sel = (df["time_s"] > skip_s) & (np.arange(len(df)) >= skip_rows)
    e = (df["p_ref_kPa"] - df["pressure_kPa"])[sel]
    est = (df["p_hat_kPa"] - df["pressure_kPa"])[sel]
    u = df["u_hp"].to_numpy(), df["u_lp"].to_numpy()
    out = {
        "rms_error_kPa": float(np.sqrt(np.mean(e**2))),
        "max_error_kPa": float(np.max(np.abs(e))),
        "estimate_rms_error_kPa": float(np.sqrt(np.mean(est**2))),
        "valve_switches": count_switches(u[0]) + count_switches(u[1]),
        "min_command_ms": min_run_ms(u[0], u[1]),
    }
    if period_rows and "pressure_sensor_kPa" in df:
        n = (len(df) - skip_rows) // period_rows
        rows = slice(skip_rows, skip_rows + n * period_rows)
        mean = df["pressure_sensor_kPa"].to_numpy()[rows].reshape(n, period_rows).mean(axis=1)
        ref = df["p_ref_kPa"].to_numpy()[rows][::period_rows]
        out["sensor_period_rms_error_kPa"] = float(np.sqrt(np.mean((ref - mean) ** 2)))
    return out


def min_run_ms(*us) -> float:
    """Shortest run of 1s in any command sequence (ms), the pulse length the valves were asked for."""
    best = math.inf
    for u in us:
        u = np.concatenate([[0], np.asarray(u, dtype=int), [0]])
        d = np.diff(u)
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        if starts.size:
            best = min(best, float(np.min(ends - starts)) * TICK_S * 1e3)
    return best if math.isfinite(best) else 0.0


def chirp_run(act, duration, plant_params, mbc, p0=200e3, sensor: PressureSensor | None = None, fill_s=0.0, vent_s=0.0):
    """The model-based law following the chirp from ``p0`` (Pa; the controller believes it too).

    ``fill_s``: the chirp's first value held that long first (a tube starting vented fills); ``vent_s``:
    before the law starts, the plant runs that long with the LP valve open (a bench's handshake and arming
    with the tube vented: the pump charges the accumulator meanwhile). The log holds the law's ticks only,
    the fill first."""
    drive = Drive(plant_params, act, p_A0=p0)
    n_vent = int(round(vent_s / TICK_S))
    if n_vent:
        drive.run_commands(np.tile([0.0, 1.0], (n_vent, 1)), TICK_S)
    t = (np.arange(int(round((duration + fill_s) / TICK_S))) + 1) * TICK_S
    # the decision at each period's first tick reads the chirp 1 ms into it, with or without the fill
    ref = chirp_reference(np.maximum(t - fill_s, TICK_S), duration_s=duration)
    arrs = mbc.arrays(TICK_S)
    mbc_state = mbc.initial_state(p0)
    warm_up()
    w0 = time.perf_counter()
    log = drive.run_mbc(arrs, mbc_state, ref, TICK_S)
    wall = time.perf_counter() - w0
    df = log_frame(log)
    if sensor is not None:
        rng = np.random.default_rng(sensor.seed)
        df["pressure_sensor_kPa"] = sensor.read(log[:, loop.L.pressure_Pa], rng) / 1e3
        df["supply_sensor_kPa"] = sensor.read(log[:, loop.L.supply_Pa], rng) / 1e3
    return df, wall


def drive_provenance(pp: DriveParams, mbc: MBCParams, sensor: PressureSensor | None) -> dict:
    c = asdict(replace(mbc, actuator=None))
    c["actuator"] = mbc.actuator.source
    return {
        "drive_params": asdict(pp),
        "controller": c,
        "sensor": sensor.to_dict() if sensor else None,
        "tick_s": TICK_S,
    }


def plot(res, plotting, path):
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
