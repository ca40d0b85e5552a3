"""Batch (Monte-Carlo) mode: the model-based pressure controller against many plant variants at once.

Each variant draws its flow factors, actuator compliance and valve timings from independent log-normal
(factors) or normal (timings, clipped at 0) spreads around the nominal drive; the controller keeps its
nominal model, so the spread of tracking error is the robustness of the open-loop scheme to parameter
error. The whole batch runs in one compiled call (:func:`control.plant.batch_mbc`), one core.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pandas as pd

from control import plant
from control.actuator import paper_actuator
from control.mbc import MBCParams, chirp_reference
from control.params import P_SIZE, DriveParams, ValveTiming
from control.simulator import Drive, ticks_per
from hea_core.errors import ParameterError

TICK_S = 1e-3


def draw_variants(n: int, seed: int = 0, kv_rel=0.1, c_a_rel=0.1, timing_rel=0.2, base: DriveParams | None = None):
    """``n`` plant variants: (list of DriveParams, array of C_A in Pa/m^3). Relative spreads are 1-sigma."""
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ParameterError("n", n, "an integer >= 1")
    for name, v in (("kv_rel", kv_rel), ("c_a_rel", c_a_rel), ("timing_rel", timing_rel)):
        if not (np.isfinite(v) and 0 <= v < 1):
            raise ParameterError(name, v, "in [0, 1)")
    base = base or DriveParams()
    rng = np.random.default_rng(seed)
    out = []
    c_a = paper_actuator().compliance_Pa_per_m3 * np.exp(rng.normal(0, c_a_rel, n))
    for _ in range(n):

        def tim(t: ValveTiming):
            f = np.clip(1 + rng.normal(0, timing_rel, 5), 0.0, None)
            return ValveTiming(
                *(np.array([t.delay_open_s, t.move_open_s, t.delay_close_s, t.move_close_s, t.stick_s]) * f).tolist()
            )

        out.append(
            replace(
                base,
                kv_hp=base.kv_hp * float(np.exp(rng.normal(0, kv_rel))),
                kv_lp=base.kv_lp * float(np.exp(rng.normal(0, kv_rel))),
                valve_hp=tim(base.valve_hp),
                valve_lp=tim(base.valve_lp),
            )
        )
    return out, c_a


def monte_carlo(
    n: int = 1000,
    duration_s: float = 10.0,
    seed: int = 0,
    mbc: MBCParams | None = None,
    p0_Pa: float = 200e3,
    **spreads,
) -> tuple[pd.DataFrame, dict]:
    """Run the paper's chirp for ``n`` variants; returns (per-variant DataFrame, summary dict).

    The DataFrame has the drawn parameters and ``rms_error_kPa``, ``max_error_kPa`` per variant; the
    summary has percentiles, ``sim_wall_s`` and ``realtime_factor`` (simulated s of all variants / wall s).
    """
    variants, c_a = draw_variants(n, seed, **spreads)
    mbc = (mbc or MBCParams()).validate()
    nt = ticks_per(duration_s, TICK_S, "duration_s")
    ref = chirp_reference((np.arange(nt) + 1) * TICK_S, duration_s=duration_s)
    prms = np.empty((n, P_SIZE))
    x0s = np.empty((n, plant.X_SIZE))
    aVs = np.empty((n, 2))
    aPs = np.empty((n, 2))
    for j, (v, c) in enumerate(zip(variants, c_a)):
        act = paper_actuator(C_A_Pa_per_m3=float(c))
        d = Drive(v, act, p_A0=p0_Pa)
        prms[j] = d.prm
        x0s[j] = d.x
        aVs[j] = d.aV
        aPs[j] = d.aP
    C, cV, cP, decim = mbc.arrays(TICK_S)
    cs0 = mbc.initial_state(p0_Pa)
    spt = ticks_per(TICK_S, variants[0].dt_s, "dt_s")
    plant.batch_mbc(prms[:1], x0s[:1], aVs[:1], aPs[:1], C, cV, cP, cs0, ref[:2], spt, decim, 0)  # load/compile
    w0 = time.perf_counter()
    res = plant.batch_mbc(prms, x0s, aVs, aPs, C, cV, cP, cs0, ref, spt, decim, 0)
    wall = time.perf_counter() - w0
    if not np.all(np.isfinite(res)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(res), axis=1))[0])
        raise ParameterError("variant", bad, "a plant variant that simulates to finite pressures")
    df = pd.DataFrame(
        {
            "kv_hp": [v.kv_hp for v in variants],
            "kv_lp": [v.kv_lp for v in variants],
            "C_A_Pa_per_m3": c_a,
            "delay_open_hp_s": [v.valve_hp.delay_open_s for v in variants],
            "rms_error_kPa": res[:, 0] / 1e3,
            "max_error_kPa": res[:, 1] / 1e3,
        }
    )
    summ = {
        "n": n,
        "duration_s": duration_s,
        "seed": seed,
        "sim_wall_s": wall,
        "realtime_factor": n * duration_s / wall,
        "rms_error_kPa_p50": float(np.percentile(df.rms_error_kPa, 50)),
        "rms_error_kPa_p95": float(np.percentile(df.rms_error_kPa, 95)),
        "max_error_kPa_p95": float(np.percentile(df.max_error_kPa, 95)),
    }
    return df, summ
