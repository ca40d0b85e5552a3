"""``hysteresis``: pressure staircases in different orders through the model-based controller.

Tip against pressure, and the spread of tip positions reached at the same pressure (Fig. "System
Hysteresis"; the Prandtl-Ishlinskii model of :mod:`control.models.hysteresis`).
"""

from __future__ import annotations

import time

import numpy as np

from control.controllers.mbc import MBCParams
from control.models.hysteresis import default_pi
from control.plant import loop
from control.plant.drive import Drive, count_switches, log_frame
from control.plant.params import DriveParams
from control.scenarios.common import TICK_S, ScenarioResult, check_duration, linearised, warm_up
from hea_core.errors import ParameterError

NAME = "hysteresis"


def run(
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
    p_eff, _ = hy.apply(log[:, loop.L.pressure_Pa])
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


def plot(res, plotting, path):
    fig, ax = plotting.new_figure(1, 1, size=(5.5, 4.2))
    ax.plot(res.log["pressure_kPa"], res.log["tip_y_mm"], lw=0.8, label="tip along the staircase")
    h = res.tables["holds"]
    levels = ", ".join(f"{v:g}" for v in h["level_kPa"])
    ax.plot(h["pressure_kPa"], h["tip_y_mm"], "o", ms=4, label=f"end of each hold ({levels} kPa)")
    ax.legend(loc="best", fontsize=7)
    ax.set_xlabel("tube pressure (kPa)")
    ax.set_ylabel("tip y (mm)")
    ax.set_title("System hysteresis (simulation, Prandtl-Ishlinskii, assumed weights)")
    return plotting.save(fig, path)
