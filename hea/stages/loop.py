"""Stage 5: the closed loop with vision in the loop (render and measure every camera frame)."""

from __future__ import annotations

import math

import numpy as np

from hea.context import Section
from hea.stages.design import design_file
from hea_core.atomic import write_bytes, write_table
from hea_core.errors import ModelError


def run(ctx) -> None:
    """Closed loop with vision in the loop: render and measure every camera frame, feed the controller,
    fuse with the pressure model (Kalman); compare with the same loop on an ideal sensor."""
    from actuator_design.designfile import load_design
    from control.designfile import load_actuator
    from control.experiments import default_targets, run_scenario, tip_step_mm
    from control.position import Camera
    from hea.vision_loop import VisionSensor
    from hea_core import plotting
    from vision.rig import synthetic_rig

    lp = ctx.cfg["loop"]
    sec = Section("5. Closed loop with vision in the loop")
    if not lp["enabled"]:
        sec.notes.append("Disabled in the configuration ([loop].enabled = false).")
        ctx.save_section("loop", sec)
        return
    out = ctx.stage_dir("loop")
    dfile = design_file(ctx)
    geo = load_design(dfile).doc["design"]
    L, r_o = float(geo["length_m"]), float(geo["r_out_m"])
    rig = synthetic_rig()
    cam_file = ctx.cfg["camera"]["calibration"]
    if cam_file:
        from dataclasses import replace

        from vision.calibration import load_calibration

        rig = replace(rig, calib=load_calibration(cam_file))
    act = load_actuator(dfile)
    targets = [v * 1e-3 for v in lp["targets_mm"]] or default_targets(act)
    if ctx.cfg.get("quick"):
        targets = targets[:1]
    camera = Camera(fps=lp["fps"], latency_s=lp["latency_ms"] * 1e-3, can_delay_s=lp["can_delay_ms"] * 1e-3)
    from hea.vision_loop import ShapeLibrary

    sensor = VisionSensor(
        rig,
        L,
        r_o,
        shapes=ShapeLibrary.from_design_file(dfile),
        keep_every=max(1, int(lp["fps"] * lp["duration_s"] / 2)),
    )
    ctx.progress(f"      loop: ideal sensor, {len(targets)} target(s)")
    ideal = run_scenario(
        "fusion", design=dfile, duration_s=lp["duration_s"], targets=targets, camera=camera, noise_mm=0.0
    )
    ctx.progress(f"      loop: vision in the loop ({lp['fps']:g} fps x {lp['duration_s']:g} s x {len(targets)})")
    n_frames = int(math.ceil(lp["fps"] * lp["duration_s"])) * len(targets)
    with ctx.bar(n_frames, "loop: vision in the loop", unit="frame") as bar:
        sensor.on_frame = bar.update
        vis = run_scenario(
            "fusion", design=dfile, duration_s=lp["duration_s"], targets=targets, camera=camera, sensor=sensor
        )
    frames = sensor.frame_table()
    write_table(frames, out / "vision_frames.csv")
    vstats = sensor.error_stats()

    # figure: true, measured (as delivered), fused, for both sensors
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
    if sensor.kept:
        import cv2

        from vision.measure import draw_overlay

        i, img, m = sensor.kept[-1]
        over = draw_overlay(img, m, rig.calib, rig.plane_offset_mm)
        ok, buf = cv2.imencode(".png", over)
        if not ok:
            raise ModelError("could not encode the overlay frame as PNG")
        write_bytes(out / "frame_overlay.png", buf.tobytes())
        ctx.add_figure(
            sec,
            out / "frame_overlay.png",
            f"Rendered frame {i} (synthetic, 800x600) with the measured centreline, arc and tip",
        )
    rows = []
    for label, res in (("ideal sensor", ideal), ("vision in the loop", vis)):
        t = res.tables["errors"]
        for r in t.itertuples():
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
    import pandas as pd

    table = pd.DataFrame(rows)
    ctx.add_table(
        sec,
        "loop",
        "errors",
        table,
        "Final position errors and estimator RMS errors against the "
        "truth (every 1 ms tick), ideal sensor vs vision in the loop",
    )
    steps = [tip_step_mm(act, y) for y in targets]
    ideal_err = float(np.mean(np.abs(ideal.metrics["final_error_mm"])))
    vis_err = float(np.mean(np.abs(vis.metrics["final_error_mm"])))
    sec.paragraphs.append(
        f"Camera {lp['fps']:g} fps, processing latency {lp['latency_ms']:g} ms, CAN delay {lp['can_delay_ms']:g} ms; "
        f"controller: PI position loop over the model-based pressure loop, fed by the Kalman fusion of the "
        f"camera with the pressure-model tip estimate. {vstats.get('frames_measured', 0)} of "
        f"{vstats.get('frames', 0)} frames measured; vision's own tip-y error on them: mean "
        f"{vstats.get('tip_y_error_mean_mm', float('nan')):.3f} mm, "
        f"RMS {vstats.get('tip_y_error_rms_mm', float('nan')):.3f} mm, "
        f"max {vstats.get('tip_y_error_max_mm', float('nan')):.3f} mm."
    )
    if vstats.get("frames_measured"):
        a = frames.loc[frames["delivered"], "angle_error_deg"]
        sec.paragraphs.append(
            f"Vision reports the bending angle of the constant-curvature arc it fits ({a.mean():+.2f} deg mean "
            "against the truth); the simulated tube hangs under its own water-filled weight, an elastica whose "
            "tip tangent differs from the best-fit arc's by about that much. This is a model difference, not a "
            f"measurement error; vision's tip position is what the controller uses. "
            f"{vstats.get('frames_flagged', 0)} frame(s) that the measurement flagged (ok = false) were "
            "withheld from the controller, as a careful lab would."
        )
    sec.paragraphs.append(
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
    ctx.summary["loop"] = {
        "targets_mm": [round(t * 1e3, 3) for t in targets],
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
    ctx.save_section("loop", sec)
