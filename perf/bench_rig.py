"""The rig's numbers (perf/RESULTS.md, section rig).

1. ``latency``: the host loop against the real-time emulator behind a pty (a separate process, as a device
   is), 200 Hz ticks: sample-to-command latency (from the read that brought a SAMPLES frame to the write of
   the commands it triggered) p50/p99/max, host ticks over 5 ms, commands the device found late, emulator
   tick overruns; idle, and with the other core busy (``--busy``: a spinning process).
2. ``frames``: 10^6 SAMPLES frames through a link that corrupts (one flipped bit) and drops frames at 1 %
   each: every corrupted and lost frame detected and counted, none used (each frame handed on compared with
   the one sent under its sequence number).
3. ``compare``: the same experiment on the emulator (lockstep: the same device, plant, sensors and host
   code without the clock) and in control's offline simulation, same design, seeds 0..runs-1: chirp RMS
   error as the rig defines it (per 5 ms tick, the mean of its five sensor readings against the reference;
   the offline chirp started, sensed and scored as the rig's), and position final errors over 20 runs to the
   same targets.
4. ``camera``: the render camera in real time (the emulator's render process at ``--scales``, default
   0.625 of 800x600): frames a second the host received and measured, frames dropped and missing, render
   time, the emulator's tick overruns, while the host runs the staircase (open-loop steps) and measures every
   frame; and
   the host's measurement accuracy on rendered frames of known tip (``--baseline`` adds a run with the
   ideal camera).

Run: ``.venv/bin/python perf/bench_rig.py latency --ticks 100000 [--busy]``, ``... frames --n 1000000``,
``... compare --runs 20 [--parts chirp,position]``, ``... camera --duration-s 20 --scales 0.625,1
[--baseline]``. Each prints one JSON document.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd


def latency(ticks: int, busy: bool, watchdog_ms: int = 50) -> dict:
    """``watchdog_ms``: the device's watchdog and the host's silence limit; a long run on a shared machine
    meets host stalls longer than the default 50 ms (each would end the run in the safe state), so the
    figures over 10^5 ticks are taken with a longer one and the stalls are counted instead."""
    from rig.link import SerialLink
    from rig.runtime import HostConfig
    from rig.session import Links, run_experiment, start_emulator

    proc, dev, _ = start_emulator(["--camera", "off"])
    spin = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    links = Links(SerialLink(dev), None, process=proc, port=dev)
    cfg = HostConfig(watchdog_ms=watchdog_ms, silence_s=max(0.05, watchdog_ms / 1e3))
    t0 = time.time()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            doc = run_experiment(links, "staircase", tmp, duration_s=ticks * cfg.tick_s, config=cfg, keep_latency=True)
            lat = np.asarray(doc.pop("_latency_s", []))
    finally:
        links.close()
        if spin is not None:
            spin.kill()
            spin.wait()
    m = doc["metrics"]
    return {
        "ticks": m["ticks"],
        "busy": busy,
        "wall_s": time.time() - t0,
        "latency_ms": {k: m[f"latency_{k}_ms"] for k in ("p50", "p99", "max")},
        "watchdog_ms": watchdog_ms,
        "host_ticks_over_5ms": m["host_overruns"],
        "host_stalls_over_50ms": int(np.sum(lat > 0.05)),
        "late_commands_device": doc["counters_device"].get("late"),
        "late_events": m["late_events"],
        "emulator_overruns": doc["counters_device"].get("overruns"),
        "frames_lost_host": doc["counters_host"]["lost"],
        "frames_lost_device": doc["counters_device"].get("lost"),
        "load_1min": os.getloadavg()[0],
    }


def camera(duration_s: float, scale: float, mode: str = "render") -> dict:
    """The staircase (pressure steps 50-250 kPa, open loop; the host reads and measures every camera frame) for
    ``duration_s`` against the real-time emulator with its ``mode`` camera (render: in its own process at
    ``scale`` of 800x600): frames the host received and measured a second,
    frames dropped (the emulator's count) and missing (the host's count of skipped indices), the render
    time a frame, the emulator's tick overruns, the host's latency."""
    import re

    from rig.link import FdLink, SerialLink
    from rig.runtime import Host, HostConfig
    from rig.session import Links, run_experiment, start_emulator

    t_start = time.monotonic()
    proc, dev, cam = start_emulator(["--camera", mode, "--camera-scale", str(scale)])
    start_s = time.monotonic() - t_start
    links = Links(SerialLink(dev), FdLink(cam), process=proc, port=dev)
    # a shared machine stalls the host past the default watchdog (the run would end in the safe state): the
    # camera's figures need the run to go on, as the latency benchmark's do
    cfg = HostConfig(watchdog_ms=1000, silence_s=1.0)
    load0 = os.getloadavg()[0]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            # the staircase (open loop, 50-250 kPa) with the camera read and every frame measured by the host
            host = Host(links.device, links.camera, cfg)
            doc = run_experiment(links, "staircase", tmp, duration_s=duration_s, config=cfg, host=host)
            cam_log = pd.read_csv(f"{tmp}/camera.csv")
    finally:
        links.device.close()
        links.camera.close()
        proc.terminate()
        proc.wait(30)
        proc.stderr.seek(0)
        text = proc.stderr.read()
        proc.stdout.close()
        proc.stderr.close()
    stopped = re.findall(r"emulator: stopped (\{.*\})", text)
    emu = json.loads(stopped[-1]) if stopped else {}
    m = doc["metrics"]
    span_s = (cam_log["t_us"].max() - cam_log["t_us"].min()) * 1e-6 if len(cam_log) > 1 else math.nan
    return {
        "mode": mode,
        "scale": scale,
        "image_px": [round(800 * scale), round(600 * scale)],
        "duration_s": duration_s,
        "emulator_start_s": start_s,
        "frames_received": m["camera_frames"],
        "frames_per_s": (len(cam_log) - 1) / span_s if span_s > 0 else math.nan,
        "frames_measured_ok": int(cam_log["ok"].sum()),
        "frame_age_at_host_ms": _stats(cam_log["age_us"].dropna() * 1e-3) if cam_log["age_us"].notna().any() else None,
        "frames_dropped_emulator": m.get("camera_dropped"),
        "frames_missing_host": m.get("camera_missing"),
        "emulator_camera": emu.get("camera"),
        "emulator_ticks": emu.get("ticks"),
        "emulator_tick_overruns": doc["counters_device"].get("overruns"),
        "late_commands_device": doc["counters_device"].get("late"),
        "host_latency_ms": {k: m[f"latency_{k}_ms"] for k in ("p50", "p99", "max")},
        "load_1min": [load0, os.getloadavg()[0]],
    }


def camera_accuracy(scale: float, n: int = 41) -> dict:
    """The host's measurement of rendered frames (:class:`rig.frames.Renderer`, ``scale`` of 800x600)
    against the tube drawn: the paper's tube at ``n`` pressures over 0-200 kPa (the position loop's range),
    each frame's own noise seed; render and measure times a frame in this process."""
    from control.models.actuator import paper_actuator
    from rig.frames import Renderer

    act = paper_actuator()
    r = Renderer(scale=scale)
    r.jpeg(0.0, 0)
    err, t_render, t_measure, failed = [], [], [], 0
    for i, p in enumerate(np.linspace(0.0, 200e3, n)):
        angle, _, y = (float(v) for v in act.tip(p))
        t0 = time.perf_counter()
        img = r.jpeg(angle, 1000 + i)
        t1 = time.perf_counter()
        y_meas, _ = r.measure(img)
        t_render.append(t1 - t0)
        t_measure.append(time.perf_counter() - t1)
        if y_meas is None:
            failed += 1
        else:
            err.append((y_meas - y) * 1e3)
    e = np.abs(err)
    return {
        "scale": scale,
        "frames": n,
        "not_measured": failed,
        "tip_y_abs_error_mm": _stats(e),
        "tip_y_bias_mm": float(np.mean(err)),
        "render_ms_p50": 1e3 * float(np.median(t_render)),
        "measure_ms_p50": 1e3 * float(np.median(t_measure)),
        "noise_model": "vision.render: blur 0.8 px, Gaussian 2 DN per channel, JPEG quality 90",
    }


def frames(n: int, rate: float = 0.01, seed: int = 0) -> dict:
    from rig import protocol as P
    from rig.faults import FrameFilter

    rng = np.random.default_rng(seed)
    tx = P.Sender()
    rx = P.Receiver("device")
    filt = FrameFilter(rate, rate, rng)
    sent: dict[int, P.Samples] = {}
    used = wrong = 0
    t0 = time.perf_counter()
    batch = 1000
    for b in range(0, n, batch):
        wire = bytearray()
        for k in range(b, min(n, b + batch)):
            msg = P.Samples(
                k, (k * 5000) % (1 << 32), 1000, k & 3, 2, tuple((k % 1024, (k * 7) % 1024, 512) for _ in range(5))
            )
            sent[tx.seq] = msg
            wire += tx.encode(msg)
        for seq, msg in rx.feed(filt(bytes(wire))):
            used += 1
            wrong += sent.get(seq) != msg
        sent.clear()
    c = rx.counters
    return {
        "frames": n,
        "rate_each": rate,
        "corrupted": filt.corrupted,
        "dropped": filt.dropped,
        "detected_crc": c.crc,
        "detected_malformed": c.malformed,
        "counted_lost": c.lost,
        "out_of_order": c.out_of_order,
        "used": used,
        "used_but_not_as_sent": int(wrong),
        "expected_used": n - filt.corrupted - filt.dropped,
        "wall_s": time.perf_counter() - t0,
    }


def rig_sensor(seed: int):
    """The rig's actuator channel as control's sensor model: 2 kPa RMS noise (rig.physics), the 10-bit ADC's
    steps and its count 0 (the paper's bench, rig.device.PAPER_CHANNELS)."""
    from control.models.sensors import PressureSensor
    from rig.device import PAPER_CHANNELS
    from rig.physics import PRESSURE_NOISE_PA

    ch = PAPER_CHANNELS[1]
    return PressureSensor(noise_Pa=PRESSURE_NOISE_PA, quantum_Pa=ch.gain, seed=seed, zero_Pa=ch.offset)


def _stats(x) -> dict:
    x = np.asarray(x, dtype=float)
    return {
        "median": float(np.median(x)),
        "p95": float(np.percentile(x, 95)),
        "min": float(x.min()),
        "max": float(x.max()),
    }


def compare_chirp(runs: int, duration_s: float = 20.0) -> dict:
    """The chirp on both sides, seeds 0..runs-1: the rig on the lockstep emulator (its noise seeded with the
    seed), control's chirp scenario set up as the rig runs it (vented start, the rig's fill and its vented
    time before the first command, the rig's sensor, the error per 5 ms tick of five samples; its noise
    seeded with the same number, a different random stream). Also, for seed 0, the offline figure as each
    difference of the old comparison is removed in turn."""
    from rig.drive import run_scenario
    from rig.experiments import Chirp
    from rig.session import lockstep_emulator, open_links, run_experiment

    rig_rms, off_rms, off_true, vent = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for s in range(runs):
            emu = lockstep_emulator("chirp", seed=s)
            doc = run_experiment(open_links("lockstep", lockstep=emu), "chirp", f"{tmp}/c{s}", duration_s=duration_s)
            # the device ran vented (its safe state) from power-up to the first commanded tick
            first = int(pd.read_csv(f"{tmp}/c{s}/ticks.csv", usecols=["tick"])["tick"].min())
            vent_s = first * emu.tick_s
            m = run_scenario(
                "chirp",
                duration_s=duration_s,
                start_kPa=0.0,
                fill_s=Chirp.settle_s,
                vent_s=vent_s,
                sensor=rig_sensor(s),
            ).metrics
            rig_rms.append(doc["metrics"]["rms_error_kPa"])
            off_rms.append(m["sensor_period_rms_error_kPa"])
            off_true.append(m["rms_error_kPa"])
            vent.append(vent_s)
    diff = np.asarray(rig_rms) - np.asarray(off_rms)
    steps = [
        ("control's chirp as before: starts at 200 kPa, 12-bit sensor, error per 1 ms tick", {}, "sensor_1ms"),
        ("+ the rig's sensor (10-bit ADC, count 0 at -125 kPa, 2 kPa noise)", {"sensor": rig_sensor(0)}, "sensor_1ms"),
        ("+ the rig's error: per 5 ms tick, mean of its five readings", {"sensor": rig_sensor(0)}, "period"),
        ("+ vented start, 1 s fill", {"sensor": rig_sensor(0), "start_kPa": 0.0, "fill_s": Chirp.settle_s}, "period"),
        (
            f"+ vented {vent[0] * 1e3:.0f} ms before the first command (handshake, arming)",
            {"sensor": rig_sensor(0), "start_kPa": 0.0, "fill_s": Chirp.settle_s, "vent_s": vent[0]},
            "period",
        ),
    ]
    table = []
    for what, kw, metric in steps:
        r = run_scenario("chirp", duration_s=duration_s, **kw)
        if metric == "period":
            v = r.metrics["sensor_period_rms_error_kPa"]
        else:
            df = r.log.iloc[int(round(kw.get("fill_s", 0.0) / 1e-3)) :]
            v = float(np.sqrt(np.mean((df["p_ref_kPa"] - df["pressure_sensor_kPa"]) ** 2)))
        table.append({"offline": what, "rms_error_kPa": v, "true_pressure_rms_error_kPa": r.metrics["rms_error_kPa"]})
    return {
        "duration_s": duration_s,
        "runs": runs,
        "seeds": f"0..{runs - 1}",
        "noise_model": "pressure sensors: Gaussian 2 kPa RMS per 1 ms sample, then the 10-bit ADC "
        "(1221.9 Pa a count, count 0 = -125 kPa), on both sides; independent streams with the same seed",
        "rig_rms_error_kPa": _stats(rig_rms),
        "offline_rms_error_kPa": _stats(off_rms),
        "offline_true_pressure_rms_error_kPa": _stats(off_true),
        "rig_minus_offline_kPa": _stats(diff),
        "abs_difference_kPa": _stats(np.abs(diff)),
        "vent_s": sorted(set(vent)),
        "rig_seed0_kPa": rig_rms[0],
        "offline_steps_seed0": table,
    }


def compare(runs: int, seed: int = 0, parts=("chirp", "position")) -> dict:
    from rig.camera import CameraSpec
    from rig.drive import run_scenario
    from rig.session import lockstep_emulator, open_links, run_experiment

    out: dict = {}
    if "chirp" in parts:
        out["chirp"] = compare_chirp(runs)
    if "position" not in parts:
        return out
    with tempfile.TemporaryDirectory() as tmp:
        off = run_scenario("position", repeats=runs, seed=seed)
        table = off.tables["runs"]
        rig_err = []
        for i, (y, s) in enumerate(zip(table["target_mm"] * 1e-3, table["seed"])):
            emu = lockstep_emulator("position", seed=int(s), camera=CameraSpec(seed=int(s)))
            d = run_experiment(
                open_links("lockstep", lockstep=emu), "position", f"{tmp}/p{i}", duration_s=8.0, target_m=float(y)
            )
            rig_err.append(abs(d["metrics"]["final_error_mm"]))
        off_err = np.abs(table["final_error_mm"].to_numpy())
        out["position"] = {
            "runs": runs,
            "rig_final_error_mm_median": float(np.median(rig_err)),
            "offline_final_error_mm_median": float(np.median(off_err)),
            "rig_final_error_mm_p95": float(np.percentile(rig_err, 95)),
            "offline_final_error_mm_p95": float(np.percentile(off_err, 95)),
        }
    return out


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else "frames"
    args = sys.argv[2:]

    def opt(name, default):
        return type(default)(args[args.index(name) + 1]) if name in args else default

    if cmd == "latency":
        res = latency(opt("--ticks", 100_000), "--busy" in args, opt("--watchdog-ms", 50))
    elif cmd == "frames":
        res = frames(opt("--n", 1_000_000))
    elif cmd == "camera":
        scales = [float(x) for x in opt("--scales", "0.625").split(",")]
        res = {
            "accuracy": [camera_accuracy(s) for s in scales],
            "runs": [camera(opt("--duration-s", 20.0), s) for s in scales],
        }
        if "--baseline" in args:
            res["runs"].append(camera(opt("--duration-s", 20.0), 1.0, "ideal"))
    else:
        res = compare(opt("--runs", 20), parts=tuple(opt("--parts", "chirp,position").split(",")))
    res["date_utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    print(json.dumps(res, indent=2))
