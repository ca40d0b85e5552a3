"""What reproduces the paper's 0.30 / 0.36 mm position errors, from statistics over many runs per setting.

The paper reports two runs of its switching controller (Table "Manipulator data while unloaded": 0.30 and
0.36 mm). :func:`position_findings` runs each of a few settings (schedule, dead band, camera noise) 50 times
(:func:`control.statistics.repeats.position_statistics`) and writes the findings as sentences whose numbers come from
those runs, so they follow the design they were computed for.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from control.models.actuator import Actuator
from control.scenarios.position import camera_from, switching_controller
from control.statistics.repeats import MIN_REPEATS_FOR_FINDINGS, position_statistics
from hea_core import paper

PAPER_ERRORS_MM = tuple(round(e * 1e3, 9) for e in paper.FINAL_ERRORS_M)

#: (key, label, controller options, camera options); unnamed options are the defaults: 20 % block,
#: dead band 0.5 mm, camera noise 0.1 mm RMS, 30 fps, 44 ms delay
SETTINGS = (
    ("block", "20 % block, dead band 0.5 mm, noise 0.1 mm", {}, {}),
    ("spread", "20 % as spread 5 ms pulses", {"schedule": "spread"}, {}),
    ("noise_0", "20 % block, noise-free camera", {}, {"noise_mm": 0.0}),
    ("band_0_75", "20 % block, dead band 0.75 mm", {"threshold_mm": 0.75}, {}),
    ("band_0_25", "20 % block, dead band 0.25 mm", {"threshold_mm": 0.25}, {}),
    ("band_1_0", "20 % block, dead band 1.0 mm", {"threshold_mm": 1.0}, {}),
    ("noise_0_3", "20 % block, noise 0.3 mm", {}, {"noise_mm": 0.3}),
    ("pulse_5ms", "one 5 ms pulse per period (4 %)", {"duty": 0.05}, {}),
)
#: a setting reproduces the paper's two errors when both lie between these percentiles of its settled
#: runs' errors and at least :data:`MIN_SETTLED` of its runs settle
TYPICAL_PERCENTILES = (10.0, 90.0)
MIN_SETTLED = 0.5


def position_findings(act: Actuator, repeats=MIN_REPEATS_FOR_FINDINGS, duration_s=8.0, seed=0, settings=SETTINGS):
    """Statistics of every setting and the sentences they support; returns ``(table, summaries, sentences,
    runs)``: one table row per setting, ``{key: summary}``, the findings, and every run (with its setting)."""
    summaries, rows, all_runs = {}, [], []
    for key, label, ctl_kw, cam_kw in settings:
        runs, s, _ = position_statistics(
            act, switching_controller(**ctl_kw), camera_from(**cam_kw), repeats, seed, duration_s, keep_logs=0
        )
        s["label"] = label
        settled = runs.loc[runs["settled"], "final_error_mm"].to_numpy()
        s["paper_error_percentiles"] = [
            float(100.0 * (settled < e).mean()) if settled.size else None for e in PAPER_ERRORS_MM
        ]
        lo, hi = TYPICAL_PERCENTILES
        s["reproduces_paper"] = bool(
            settled.size
            and s["settled_fraction"] >= MIN_SETTLED
            and all(lo <= q <= hi for q in s["paper_error_percentiles"])
        )
        summaries[key] = s
        all_runs.append(runs.assign(setting=key))
        rows.append(
            {
                "setting": label,
                "runs": s["repeats"],
                "final_error_mm_p50": s["final_error_mm_p50"],
                "final_error_mm_p95": s["final_error_mm_p95"],
                "settled_fraction": s["settled_fraction"],
                "settled_final_error_mm_p50": s["settled_final_error_mm_p50"],
                "tip_step_per_period_mm": "-".join(f"{v:.1f}" for v in sorted(s["tip_step_per_period_mm"])),
                "settling_by_luck": s["settling_by_luck"],
                "paper_0_30_percentile": s["paper_error_percentiles"][0],
                "paper_0_36_percentile": s["paper_error_percentiles"][1],
                "reproduces_paper": s["reproduces_paper"],
            }
        )
    return pd.DataFrame(rows), summaries, _sentences(summaries), pd.concat(all_runs, ignore_index=True)


def _pct(x) -> str:
    return f"{100 * x:.0f} %"


def _mm(x) -> str:
    return "n/a" if x is None else f"{x:.2f} mm"


def _sentences(s: dict) -> list[str]:
    out = []
    b = s.get("block")
    if b is None:
        return out
    n = b["repeats"]
    lo, hi = min(b["tip_step_per_period_mm"]), max(b["tip_step_per_period_mm"])
    out.append(
        f"Switching control with the paper's 20 % modulation as one block at the start of each 100 ms period, "
        f"dead band {b['threshold_mm']:g} mm, camera noise {b['camera_noise_mm']:g} mm RMS (assumed), "
        f"{b['fps']:g} fps with {b['latency_ms'] + b['can_delay_ms']:g} ms delay, {n} runs from the "
        f"depressurised tube to random targets ({b['target_pressure_range_kPa'][0]:g}-"
        f"{b['target_pressure_range_kPa'][1]:g} kPa): final error median {_mm(b['final_error_mm_p50'])}, "
        f"95th percentile {_mm(b['final_error_mm_p95'])}; {_pct(b['settled_fraction'])} of the runs settle "
        f"(no valve switch in the last 0.5 s of {b['duration_s']:g} s)."
    )
    sp = s.get("spread")
    if sp is not None:
        text = (
            f"The same 20 % as 5 ms pulses spread through the period: median {_mm(sp['final_error_mm_p50'])}, "
            f"95th percentile {_mm(sp['final_error_mm_p95'])}, {_pct(sp['settled_fraction'])} settle."
        )
        if b["settled_fraction"] - sp["settled_fraction"] >= 0.3:
            text += (
                " The last pulses land after the camera frame the next decision reads, so each decision acts on a "
                "tip still moving and the loop limit-cycles; the block is over before that frame is taken. With "
                "tip steps of the same size the schedule makes the difference."
            )
        out.append(text)
    step = f"between {lo:.1f} and {hi:.1f} mm" + (
        " (below zero at the top target, where the tube curls past the top of its rise)" if lo < 0 else ""
    )
    if b["settling_by_luck"]:
        out.append(
            f"One period of the block moves the tip {step} near the targets, more than twice the "
            f"dead band: the loop cannot resolve the band and stops only when a step happens to land in it. A "
            f"settled run's error is therefore luck, somewhere inside the band (settled runs: median "
            f"{_mm(b['settled_final_error_mm_p50'])} for a {b['threshold_mm']:g} mm band), not the controller's "
            "resolution."
        )
    else:
        out.append(
            f"One period of the block moves the tip {step} near the targets, less than twice the "
            "dead band, so the loop cannot step over the band: it settles by construction."
        )
    yes = [v["label"] for v in s.values() if v["reproduces_paper"]]
    no = [v["label"] for v in s.values() if not v["reproduces_paper"]]
    lo, hi = TYPICAL_PERCENTILES
    out.append(
        f"The paper's {PAPER_ERRORS_MM[0]:.2f} and {PAPER_ERRORS_MM[1]:.2f} mm are typical results (both between "
        f"the {lo:g}th and {hi:g}th percentile of the settled runs' errors, and at least {_pct(MIN_SETTLED)} of "
        f"the runs settle) for: {'; '.join(yes) if yes else 'none of these settings'}. Not for: "
        f"{'; '.join(no) if no else 'none'}. Either way a sub-millimetre error of this loop comes from landing in "
        "the dead band by chance; two runs cannot tell these settings apart, the 95th percentiles can."
    )
    return out


def plot_findings(runs: pd.DataFrame, summaries: dict, path):
    """Final errors of every run, one column per setting, settled and still switching apart, with each
    setting's dead band and the paper's two errors; returns the path (PNG/SVG/PDF by suffix)."""
    from matplotlib.ticker import FuncFormatter

    from hea_core import plotting

    keys = list(summaries)
    fig, ax = plotting.new_figure(1, 1, size=(11.0, 4.8))
    rng = np.random.default_rng(0)  # horizontal jitter of the dots only
    floor = 0.005  # errors below 5 um are drawn at the axis floor
    for i, key in enumerate(keys):
        g = runs[runs["setting"] == key]
        x = i + rng.uniform(-0.18, 0.18, len(g))
        st = g["settled"].to_numpy()
        e = np.maximum(g["final_error_mm"].to_numpy(), floor)
        ax.plot(x[st], e[st], "o", ms=3, color="C0", label="settled" if i == 0 else None)
        ax.plot(x[~st], e[~st], "x", ms=4, color="C3", label="still switching" if i == 0 else None)
        band = summaries[key]["threshold_mm"]
        ax.plot([i - 0.3, i + 0.3], [band, band], "k-", lw=1.0, label="dead band" if i == 0 else None)
    for j, e in enumerate(PAPER_ERRORS_MM):
        ax.axhline(e, color="C2", ls="--", lw=0.8, label="paper: 0.30 and 0.36 mm" if j == 0 else None)
    ax.set_yscale("log")
    ax.set_ylim(floor * 0.8, 30.0)
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.set_xticks(range(len(keys)))
    ax.set_xticklabels([summaries[k]["label"] for k in keys], rotation=25, ha="right", fontsize=7)
    ax.set_ylabel("final error (mm), mean |tip - target|\nover the last 0.5 s")
    n = max(s["repeats"] for s in summaries.values())
    ax.set_title(f"Switching position control, {n} runs per setting (random targets and camera-noise seeds)")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    return plotting.save(fig, path)
