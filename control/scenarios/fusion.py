"""``fusion``: the cascade fed by the Kalman-fused estimate.

Estimate errors against truth for vision only (delayed, 30 fps), model only, and fused.
"""

from __future__ import annotations

import numpy as np

from control.controllers.position import (
    Camera,
)
from control.scenarios import cascade
from control.scenarios.common import ScenarioResult
from control.scenarios.position import plot  # noqa: F401  (the registry's plot of this scenario)

NAME = "fusion"


def run(act, duration_s=None, targets=None, noise_mm=0.2, camera=None, sensor=None, hysteresis=None) -> ScenarioResult:
    """Cascade on the fused estimate; the ideal camera adds ``noise_mm`` (seed 1) unless a sensor is given."""
    cam = camera or Camera(noise_m=noise_mm * 1e-3, seed=1)
    res = cascade.run(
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
