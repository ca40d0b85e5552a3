"""Statistics of switching position control over many runs: what a finding needs, not two lucky runs.

For one setting (controller, modulation schedule, dead band, camera noise, frame interval and latency)
:func:`position_statistics` runs the loop ``repeats`` times, each from the depressurised tube toward a
random target and with its own camera-noise seed:

* target: the static tip y at a pressure drawn uniformly from ``pressure_range_Pa`` (default 100-250 kPa,
  the paper's operating range: its chirp spans 150-250 kPa and its position experiments start from 0),
  its top cut at the end of the tip-y map's rising branch (:meth:`control.models.actuator.Actuator.rising_branch`;
  about 200 kPa for the FEM-corrected paper tube, which curls back past it): beyond, the same tip y is
  reached at a lower pressure and a tip-y target does not name one pose;
* camera noise: Gaussian, ``camera.noise_m`` RMS on the tip (stated assumption, default 0.1 mm), seed
  ``seed + i`` for run i; targets drawn from ``numpy.random.default_rng(seed)``.

Per run: the final error (mean |target - tip| over the last 0.5 s), whether it settled (no valve switch in
that window) and whether the tip ended inside the dead band. Summary: median and 95th percentile of the
final error (all runs, and settled runs), the settled fraction, and the tip step one controller period
moves the tip near the targets. When that step is more than twice the dead band the loop can only stop
by landing in the band by chance: a small final error is then luck, and the summary says so
(``settling_by_luck``).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from control.controllers.position import Camera, SwitchingController, run_switching_ideal
from control.models.actuator import Actuator
from control.models.hysteresis import PIHysteresis
from control.plant.drive import Drive
from control.plant.params import DriveParams
from hea_core import paper
from hea_core.errors import ParameterError

#: target pressures: from 100 kPa (assumed) to the top of the paper's chirp
PRESSURE_RANGE_PA = (100e3, paper.CHIRP_MAX_PA)
MIN_REPEATS_FOR_FINDINGS = 50


def target_range(act: Actuator, pressure_range_Pa=PRESSURE_RANGE_PA, payload_kg=0.0) -> tuple[float, float]:
    """The target pressure range (Pa) actually used: ``pressure_range_Pa`` with its top cut at the end of
    the tip-y map's rising branch (module docstring)."""
    lo, hi = (float(v) for v in pressure_range_Pa)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        raise ParameterError("pressure_range_Pa", pressure_range_Pa, "0 <= low < high (Pa)")
    top = act.max_tip_y_pressure(payload_kg)
    if top <= lo:
        raise ParameterError(
            "pressure_range_Pa", pressure_range_Pa, f"a low end below {top / 1e3:.0f} kPa, where the tip y stops rising"
        )
    return lo, min(hi, top)


#: runs whose full log a statistics run keeps (for its figures); the others keep one row each
KEEP_LOGS = 2
#: simulated seconds a wall-clock second of the compiled switching loop covers: perf/RESULTS.md (control,
#: item 5: 50 runs x 8 s in 0.20 s, 1959x real time); an order of magnitude for refusals, not a measurement
REALTIME_FACTOR = 1959.0


def repeats_seconds(repeats: float, duration_s: float = 8.0) -> float:
    """About how long (wall s) ``repeats`` runs of ``duration_s`` take: ``repeats * duration_s /
    REALTIME_FACTOR`` (time, not memory, limits the runs: only :data:`KEEP_LOGS` keep their log)."""
    return float(repeats) * float(duration_s) / REALTIME_FACTOR


def draw_targets(act: Actuator, repeats: int, seed: int, pressure_range_Pa=PRESSURE_RANGE_PA, payload_kg=0.0):
    """(pressures Pa, target tip y m) of ``repeats`` runs, pressures uniform in :func:`target_range`."""
    lo, hi = target_range(act, pressure_range_Pa, payload_kg)
    p = np.random.default_rng(seed).uniform(lo, hi, int(repeats))
    return p, np.asarray(act.tip(p, payload_kg)[2], dtype=float)


def noise_model(camera: Camera, repeats: int, seed: int, pressure_range_Pa=PRESSURE_RANGE_PA) -> str:
    """The statistics' noise model in one sentence (what a reader of the median and p95 needs)."""
    lo, hi = pressure_range_Pa
    return (
        f"camera: tip y plus Gaussian noise of {camera.noise_m * 1e3:g} mm RMS, independent per frame, "
        f"{camera.fps:g} frames/s, each reading used {camera.latency_s * 1e3:g} ms (processing) + "
        f"{camera.can_delay_s * 1e3:g} ms (CAN) after its frame; noise seed {seed} + i for run i of {int(repeats)}; "
        f"targets: the static tip at pressures uniform in {lo / 1e3:g}-{hi / 1e3:g} kPa "
        f"(numpy default_rng({seed}))"
    )


def period_tip_step_mm(act: Actuator, tip_y_m: float, controller: SwitchingController, payload_kg=0.0) -> float:
    """Tip-y change (mm) of one controller period's HP command pattern from rest at the pressure that puts
    the tip at ``tip_y_m``, after the armature has closed and 20 ms have passed (hysteresis left out)."""
    p0 = float(act.pressure_for_tip_y(tip_y_m, payload_kg))
    d = Drive(DriveParams(), act, p_A0=p0)
    d.run_commands(controller.pattern(1), 1e-3)
    d.run_commands(np.zeros((20, 2)), 1e-3)
    return float((act.tip(d.pressure_Pa, payload_kg)[2] - act.tip(p0, payload_kg)[2]) * 1e3)


def position_statistics(
    act: Actuator,
    controller: SwitchingController | None = None,
    camera: Camera | None = None,
    repeats: int = MIN_REPEATS_FOR_FINDINGS,
    seed: int = 0,
    duration_s: float = 8.0,
    pressure_range_Pa=PRESSURE_RANGE_PA,
    payload_kg: float = 0.0,
    hysteresis: PIHysteresis | None = None,
    keep_logs: int = KEEP_LOGS,
):
    """Run the setting ``repeats`` times (module docstring); returns ``(runs, summary, logs)``: one row per
    run, the summary dict, and the logs of the first ``keep_logs`` runs (for figures)."""
    if not (isinstance(repeats, (int, np.integer)) and repeats >= 1):
        raise ParameterError("repeats", repeats, "an integer >= 1")
    controller = (controller or SwitchingController()).validate()
    camera = (camera or Camera()).validate()
    pressure_range_Pa = target_range(act, pressure_range_Pa, payload_kg)
    pressures, targets = draw_targets(act, repeats, seed, pressure_range_Pa, payload_kg)
    rows, logs = [], []
    for i, (p_t, y) in enumerate(zip(pressures, targets)):
        cam = Camera(camera.fps, camera.latency_s, camera.can_delay_s, camera.noise_m, seed + i)
        r = run_switching_ideal(
            float(y),
            duration_s,
            controller,
            actuator=act,
            payload_kg=payload_kg,
            camera=cam,
            hysteresis=hysteresis,
            with_log=i < keep_logs,
        )
        err = r.metrics["final_error_mm"][0]
        final = float(abs(y * 1e3 - r.metrics["final_tip_y_mm"][0]))
        rows.append(
            {
                "run": i,
                "seed": seed + i,
                "target_pressure_kPa": p_t / 1e3,
                "target_mm": y * 1e3,
                "final_error_mm": err,
                "end_error_mm": final,
                "settled": bool(r.metrics["settled"][0]),
                "in_dead_band": bool(final <= controller.threshold_m * 1e3),
                "switches_last_0_5_s": r.metrics["switches_last_window"][0],
            }
        )
        if i < keep_logs:
            logs.append(r.log.assign(run=i + 1))
    runs = pd.DataFrame(rows)
    steps = [period_tip_step_mm(act, float(y), controller, payload_kg) for y in np.quantile(targets, [0.0, 0.5, 1.0])]
    thr_mm = controller.threshold_m * 1e3
    settled = runs[runs["settled"]]
    step_med = float(np.median(steps))
    summary = {
        "repeats": int(repeats),
        "seed": int(seed),
        "schedule": controller.modulation.schedule,
        "duty": controller.modulation.duty,
        "modulation": controller.modulation.describe(),
        "threshold_mm": thr_mm,
        "camera_noise_mm": camera.noise_m * 1e3,
        "fps": camera.fps,
        "latency_ms": camera.latency_s * 1e3,
        "can_delay_ms": camera.can_delay_s * 1e3,
        "duration_s": duration_s,
        "target_pressure_range_kPa": [pressure_range_Pa[0] / 1e3, pressure_range_Pa[1] / 1e3],
        "noise_model": noise_model(camera, repeats, seed, pressure_range_Pa),
        "final_error_mm_p50": float(np.percentile(runs["final_error_mm"], 50)),
        "final_error_mm_p95": float(np.percentile(runs["final_error_mm"], 95)),
        "final_error_mm_mean": float(runs["final_error_mm"].mean()),
        "settled_fraction": float(runs["settled"].mean()),
        "in_dead_band_fraction": float(runs["in_dead_band"].mean()),
        "settled_final_error_mm_p50": float(np.percentile(settled["final_error_mm"], 50)) if len(settled) else None,
        "settled_final_error_mm_p95": float(np.percentile(settled["final_error_mm"], 95)) if len(settled) else None,
        "tip_step_per_period_mm": steps,
        # the loop cannot step over a band wider than its step: below that ratio it stops only by chance
        "settling_by_luck": bool(step_med > 2.0 * thr_mm),
        "enough_runs_for_findings": bool(repeats >= MIN_REPEATS_FOR_FINDINGS),
    }
    return runs, summary, logs
