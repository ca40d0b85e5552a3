"""Stage 5: the closed loop with vision in the loop (render and measure every camera frame).

Steps: :func:`_setup` (the chosen design, the camera rig and the vision sensor), :func:`_run_both` (the
same fused PI cascade on an ideal sensor and on rendered-and-measured frames), :func:`_figures` (tip traces
and one measured frame), :func:`_error_table`, :func:`_paragraphs` (the section's text) and
:func:`_summary` (the headline numbers of ``summary.json``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np
import pandas as pd

from actuator_design.designfile import load_design
from control.controllers.position import Camera
from control.formats.designfile import load_actuator
from control.scenarios.position import default_targets, tip_step_mm
from control.scenarios.run import run_scenario
from hea.context import Section
from hea.stages.design import design_file
from hea.vision_loop import ShapeLibrary, VisionSensor
from hea_core import plotting
from hea_core.atomic import write_bytes, write_table
from hea_core.errors import InputError, ModelError
from hea_core.imagetext import mark_synthetic
from vision.calibration import load_calibration
from vision.measure import draw_overlay
from vision.rig import synthetic_rig

#: the earlier stages whose files this stage reads (it reads design/design.json, [loop] and [camera])
DEPENDS_ON: tuple[str, ...] = ("design",)


@dataclass
class _Setup:
    """What both runs share: the design file, its actuator, the targets, the camera and the sensor."""

    dfile: object
    act: object
    rig: object
    targets: list
    camera: Camera
    sensor: VisionSensor


def run(ctx) -> None:
    """Closed loop with vision in the loop: render and measure every camera frame, feed the controller,
    fuse with the pressure model (Kalman); compare with the same loop on an ideal sensor."""
    lp = ctx.cfg["loop"]
    sec = Section("5. Closed loop with vision in the loop")
    if not lp["enabled"]:
        sec.notes.append("Disabled in the configuration ([loop].enabled = false).")
        ctx.save_section("loop", sec)
        return
    out = ctx.stage_dir("loop")
    st = _setup(ctx, lp)
    ideal, vis = _run_both(ctx, lp, st)
    frames = st.sensor.frame_table()
    write_table(frames, out / "vision_frames.csv")
    vstats = st.sensor.error_stats()
    _figures(ctx, sec, out, st, ideal, vis)
    _error_table(ctx, sec, ideal, vis)
    steps = [tip_step_mm(st.act, y) for y in st.targets]
    ideal_err = float(np.mean(np.abs(ideal.metrics["final_error_mm"])))
    vis_err = float(np.mean(np.abs(vis.metrics["final_error_mm"])))
    p_top = st.act.max_tip_y_pressure()
    ceiling = (p_top, float(st.act.tip(p_top)[2]))
    sec.paragraphs += _paragraphs(lp, vstats, frames, steps, ideal_err, vis_err, ceiling)
    ctx.summary["loop"] = _summary(lp, st, steps, ideal, vis, ideal_err, vis_err, vstats)
    ctx.save_section("loop", sec)


def _setup(ctx, lp) -> _Setup:
    """The chosen design, the rig (the synthetic camera or the configured calibration) and the sensor that
    renders the design's own equilibrium shapes."""
    dfile = design_file(ctx)
    geo = load_design(dfile).doc["design"]
    L, r_o = float(geo["length_m"]), float(geo["r_out_m"])
    rig = synthetic_rig()
    cam_file = ctx.cfg["camera"]["calibration"]
    if cam_file:
        rig = replace(rig, calib=load_calibration(cam_file))
    act = load_actuator(dfile)
    targets = [v * 1e-3 for v in lp["targets_mm"]] or default_targets(act)
    if ctx.cfg.get("quick"):
        targets = targets[:1]
    check_targets(targets, act)
    # the ideal sensor is noise-free here (the Camera default adds 0.1 mm RMS); vision brings its own errors
    camera = Camera(
        fps=lp["fps"], latency_s=lp["latency_ms"] * 1e-3, can_delay_s=lp["can_delay_ms"] * 1e-3, noise_m=0.0
    )
    sensor = VisionSensor(
        rig,
        L,
        r_o,
        shapes=ShapeLibrary.from_design_file(dfile),
        keep_every=max(1, int(lp["fps"] * lp["duration_s"] / 2)),
    )
    return _Setup(dfile, act, rig, targets, camera, sensor)


def check_targets(targets, act) -> None:
    """Targets on the rising branch of the design's tip-y map, strictly inside: the loop holds its pressure
    below the tip-y maximum (``Actuator.max_tip_y_pressure``), so a target at or past it is never reached."""
    p_top = act.max_tip_y_pressure()
    y_lo, y_hi = float(act.tip(0.0)[2]), float(act.tip(p_top)[2])
    bad = [round(t * 1e3, 3) for t in targets if not y_lo < t < y_hi]
    if bad:
        raise InputError(
            f"[loop].targets_mm: {bad} not reachable by this design; expected tip y between {y_lo * 1e3:.1f} "
            f"and {y_hi * 1e3:.1f} mm (0 kPa and the tip-y maximum at {p_top / 1e3:.0f} kPa)"
        )


def _run_both(ctx, lp, st: _Setup):
    """The fusion scenario on an ideal (noise-free) camera, then on the vision sensor."""
    ctx.progress(f"      loop: ideal sensor, {len(st.targets)} target(s)")
    common = dict(design=st.dfile, duration_s=lp["duration_s"], targets=st.targets, camera=st.camera)
    ideal = run_scenario("fusion", **common, noise_mm=0.0)
    ctx.progress(f"      loop: vision in the loop ({lp['fps']:g} fps x {lp['duration_s']:g} s x {len(st.targets)})")
    n_frames = int(math.ceil(lp["fps"] * lp["duration_s"])) * len(st.targets)
    with ctx.bar(n_frames, "loop: vision in the loop", unit="frame") as bar:
        st.sensor.on_frame = bar.update
        vis = run_scenario("fusion", **common, sensor=st.sensor)
    return ideal, vis


def _figures(ctx, sec, out, st: _Setup, ideal, vis) -> None:
    """Tip y of both runs (truth, camera as delivered, fused) and the last kept frame with its overlay."""
    fig, axes = plotting.new_figure(1, 2, size=(10, 3.8), sharey=True)
    for ax, res, label in ((axes[0], ideal, "ideal sensor"), (axes[1], vis, "vision in the loop")):
        df = res.log
        for run, g in df.groupby("run"):
            ax.plot(g["time_s"], g["tip_y_mm"], "k-", lw=1.2, label="true" if run == 1 else None)
            ax.plot(g["time_s"], g["tip_y_fused_mm"], "C1-", lw=0.9, label="fused (Kalman)" if run == 1 else None)
            ax.plot(
                g["time_s"],
                g["tip_y_vision_mm"],
                "C0-",
                lw=0.7,
                drawstyle="steps-post",
                label="camera as delivered" if run == 1 else None,
            )
            ax.axhline(g["target_mm"].iloc[0], color="grey", ls=":", lw=0.8)
        ax.set_title(label)
        ax.set_xlabel("time (s)")
    axes[0].set_ylabel("tip y (mm)")
    axes[0].legend(loc="lower right")
    png = plotting.save(fig, out / "loop_tip.png")
    ctx.add_figure(
        sec,
        png,
        "Tip y: truth, the delayed camera readings the controller receives, and the fused "
        "estimate, for an ideal sensor and for rendered-and-measured frames",
    )
    if not st.sensor.kept:
        return
    i, img, m = st.sensor.kept[-1]
    over = draw_overlay(img, m, st.rig.calib, st.rig.plane_offset_mm)
    ok, buf = cv2.imencode(".png", over)
    if not ok:
        raise ModelError("could not encode the overlay frame as PNG")
    s = st.sensor
    data = mark_synthetic(
        buf.tobytes(),
        ".png",
        "hea pipeline, loop stage: vision.render ray-cast frame of the simulated actuator, "
        "measured by vision.measure (overlay: centreline, arc, tip)",
        {
            "frame": int(i),
            "seed": int(s.seed + i),
            "supersample": s.supersample,
            "noise_dn": s.noise_dn,
            "blur_px": s.blur_px,
            "jpeg_quality": s.jpeg_quality,
            "camera": st.rig.calib.source,
        },
    )
    write_bytes(out / "frame_overlay.png", data)
    ctx.add_figure(
        sec,
        out / "frame_overlay.png",
        f"Rendered frame {i} (synthetic, 800x600) with the measured centreline, arc and tip",
    )


def _error_table(ctx, sec, ideal, vis) -> None:
    """Final position errors per target and the estimators' RMS errors, for both sensors."""
    rows = []
    for label, res in (("ideal sensor", ideal), ("vision in the loop", vis)):
        for r in res.tables["errors"].itertuples():
            rows.append(
                {
                    "sensor": label,
                    "point": r.point,
                    "target_mm": r.target_mm,
                    "final_tip_y_mm": r.final_tip_y_mm,
                    "position_error_mm": r.position_error_mm,
                    "fused_rms_error_mm": res.metrics["fused_rms_error_mm"],
                    "vision_only_rms_error_mm": res.metrics["vision_rms_error_mm"],
                    "model_only_rms_error_mm": res.metrics["model_rms_error_mm"],
                }
            )
    ctx.add_table(
        sec,
        "loop",
        "errors",
        pd.DataFrame(rows),
        "Final position errors and estimator RMS errors against the "
        "truth (every 1 ms tick), ideal sensor vs vision in the loop",
    )


def _paragraphs(lp, vstats, frames, steps, ideal_err, vis_err, ceiling) -> list[str]:
    """The section's text: the set-up and vision's own error, the angle's model difference, the pulse step;
    ``ceiling`` is (pressure Pa, tip y m) of the design's tip-y maximum."""
    out = [
        f"Camera {lp['fps']:g} fps, processing latency {lp['latency_ms']:g} ms, CAN delay {lp['can_delay_ms']:g} ms; "
        f"controller: PI position loop over the model-based pressure loop, fed by the Kalman fusion of the "
        f"camera with the pressure-model tip estimate; its pressure reference stays below {ceiling[0] / 1e3:.0f} kPa, "
        f"where the design's tip y peaks ({ceiling[1] * 1e3:.1f} mm; beyond it more pressure curls the tip back "
        f"toward the clamp). {vstats.get('frames_measured', 0)} of "
        f"{vstats.get('frames', 0)} frames measured; vision's own tip-y error on them: mean "
        f"{vstats.get('tip_y_error_mean_mm', float('nan')):.3f} mm, "
        f"RMS {vstats.get('tip_y_error_rms_mm', float('nan')):.3f} mm, "
        f"max {vstats.get('tip_y_error_max_mm', float('nan')):.3f} mm."
    ]
    if vstats.get("frames_measured"):
        a = frames.loc[frames["delivered"], "angle_error_deg"]
        out.append(
            f"Vision reports the bending angle of the constant-curvature arc it fits ({a.mean():+.2f} deg mean "
            "against the truth); the simulated tube hangs under its own water-filled weight, an elastica whose "
            "tip tangent differs from the best-fit arc's by about that much. This is a model difference, not a "
            f"measurement error; vision's tip position is what the controller uses. "
            f"{vstats.get('frames_flagged', 0)} frame(s) that the measurement flagged (ok = false) were "
            "withheld from the controller, as a careful lab would."
        )
    out.append(
        f"Mean final position error: ideal sensor {ideal_err:.3f} mm, vision in the loop {vis_err:.3f} mm "
        f"(difference {vis_err - ideal_err:+.3f} mm). Near the targets one 5 ms HP pulse moves the tip by "
        + ", ".join(f"{v:.2f}" for v in steps)
        + " mm, so the loop can only stop on a pulse boundary: both runs "
        "end within about one pulse step of the target, and vision's small bias and noise decide on which "
        "side of the target the last pulse lands, which is the difference between them. The 'camera as "
        "delivered' trace lags the "
        "truth by the frame interval plus latency plus CAN delay, which is why vision alone has a large RMS "
        "error while moving and the fusion with the fast pressure model has a small one."
    )
    return out


def _summary(lp, st: _Setup, steps, ideal, vis, ideal_err, vis_err, vstats) -> dict:
    """The loop's headline numbers for ``summary.json``."""
    return {
        "targets_mm": [round(t * 1e3, 3) for t in st.targets],
        "pressure_ceiling_kPa": round(st.act.max_tip_y_pressure() / 1e3, 3),
        "fps": lp["fps"],
        "latency_ms": lp["latency_ms"],
        "pulse_tip_step_mm": steps,
        "can_delay_ms": lp["can_delay_ms"],
        "final_error_ideal_mm": ideal.metrics["final_error_mm"],
        "final_error_vision_mm": vis.metrics["final_error_mm"],
        "mean_final_error_ideal_mm": ideal_err,
        "mean_final_error_vision_mm": vis_err,
        "fused_rms_error_ideal_mm": ideal.metrics["fused_rms_error_mm"],
        "fused_rms_error_vision_mm": vis.metrics["fused_rms_error_mm"],
        "vision_only_rms_error_mm": vis.metrics["vision_rms_error_mm"],
        "model_only_rms_error_mm": vis.metrics["model_rms_error_mm"],
        **{f"vision_{k}": v for k, v in vstats.items()},
    }
