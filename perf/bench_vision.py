"""Vision accuracy and speed on rendered 800x600 frames (targets in perf/RESULTS.md).

Frames: the synthetic rig (vision.rig), constant-curvature tubes at bending angles 0-180 deg in 5 deg steps,
three noise seeds each, rendered by vision.render with 3x3 jittered rays per pixel, blur sigma 0.8 px,
Gaussian noise 2 DN and JPEG quality 92 ("realistic"), and the same without JPEG. All frames synthetic.
Measurement: vision.measure with the calibration known (the renderer's), colour model learnt on the first
frame and reused (the board/colour are detected once, as in a video), single thread.

Run: .venv/bin/python perf/bench_vision.py          (about 40 s on a free core)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import math
import time

import numpy as np


def main() -> None:
    from vision.measure import measure
    from vision.render import Scene
    from vision.rig import render_angle, synthetic_rig

    rig = synthetic_rig()
    kw = rig.measure_kwargs()
    t0 = time.perf_counter()
    scene3 = Scene(rig.calib, 3)
    t_scene3 = time.perf_counter() - t0
    t0 = time.perf_counter()
    scene2 = Scene(rig.calib, 2)
    t_scene2 = time.perf_counter() - t0
    angles = np.arange(0.0, 180.1, 5.0)
    seeds = [0, 1, 2]
    results = {}
    frames_jpeg = []
    for label, jq in (("realistic (JPEG 92)", 92), ("no JPEG", None)):
        tip, ang, kap, arc, bad = [], [], [], [], 0
        for a in angles:
            for s in seeds:
                img, tr = render_angle(rig, math.radians(a), scene3, seed=int(1000 * a) + s, jpeg_quality=jq)
                if jq is not None:
                    frames_jpeg.append(img)
                m = measure(img, rig.calib, **kw)
                if not m.ok:
                    bad += 1
                    continue
                tip.append(math.hypot(m.tip_x_mm - tr["tip_x_mm"], m.tip_y_mm - tr["tip_y_mm"]))
                ang.append(m.angle_deg - tr["angle_deg"])
                kap.append(m.curvature_1_per_m - tr["curvature_1_per_m"])
                arc.append(m.arc_length_mm - tr["arc_length_mm"])
        tip, ang, kap, arc = map(np.asarray, (tip, ang, kap, arc))
        results[label] = {
            "frames": len(angles) * len(seeds),
            "not_ok": bad,
            "tip_rms_mm": float(np.sqrt(np.mean(tip**2))),
            "tip_max_mm": float(tip.max()),
            "angle_rms_deg": float(np.sqrt(np.mean(ang**2))),
            "angle_max_deg": float(np.abs(ang).max()),
            "curv_rms_1_per_m": float(np.sqrt(np.mean(kap**2))),
            "curv_max_1_per_m": float(np.abs(kap).max()),
            "arc_rms_mm": float(np.sqrt(np.mean(arc**2))),
        }
    # throughput: colour model from the first frame, then every frame measured with it
    m0 = measure(frames_jpeg[0], rig.calib, **kw)
    model = m0.model
    for img in frames_jpeg[:5]:
        measure(img, rig.calib, model=model, **kw)
    reps = 3
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(reps):
        for img in frames_jpeg:
            measure(img, rig.calib, model=model, **kw)
    wall = time.perf_counter() - w0
    cpu = time.process_time() - c0
    n = reps * len(frames_jpeg)
    # render speed at the closed loop's setting (2x2 rays per pixel)
    for a in (0.3, 1.2):
        render_angle(rig, a, scene2, seed=1)
    w0 = time.perf_counter()
    nr = 20
    for i in range(nr):
        render_angle(rig, math.radians(9 * i), scene2, seed=i)
    t_render2 = (time.perf_counter() - w0) / nr
    w0 = time.perf_counter()
    for i in range(5):
        render_angle(rig, math.radians(36 * i), scene3, seed=i)
    t_render3 = (time.perf_counter() - w0) / 5

    print("### accuracy (rendered 800x600, angles 0-180 deg step 5, 3 seeds)")
    print(
        "| set | frames | not ok | tip RMS mm | tip max mm | angle RMS deg | angle max deg | "
        "curvature RMS 1/m | curvature max 1/m | arc length RMS mm |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k, r in results.items():
        print(
            f"| {k} | {r['frames']} | {r['not_ok']} | {r['tip_rms_mm']:.3f} | {r['tip_max_mm']:.3f} | "
            f"{r['angle_rms_deg']:.3f} | {r['angle_max_deg']:.3f} | {r['curv_rms_1_per_m']:.3f} | "
            f"{r['curv_max_1_per_m']:.3f} | {r['arc_rms_mm']:.3f} |"
        )
    print()
    print("### speed (one thread)")
    print(
        f"- measurement: {n} frames, {n / wall:.0f} frames/s wall ({1e3 * wall / n:.2f} ms/frame), "
        f"{n / cpu:.0f} frames/s CPU time ({1e3 * cpu / n:.2f} ms/frame)"
    )
    print(
        f"- render 800x600: {1e3 * t_render2:.1f} ms/frame at 2x2 rays/px, {1e3 * t_render3:.1f} ms/frame "
        f"at 3x3; Scene (ray map + board) built once: {t_scene2:.2f} s (2x2), {t_scene3:.2f} s (3x3)"
    )


if __name__ == "__main__":
    main()
