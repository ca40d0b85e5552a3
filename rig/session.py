"""One experiment on the rig, from opening the link to the store: ``hea rig run``.

:func:`open_links` opens the device (a serial port, ``emulator``: a ``hea rig emulate`` process started
for the run, or an in-process lockstep emulator for tests); :func:`run_experiment` records the run
(:mod:`rig.store`), logs it (:mod:`rig.runlog`), runs it (:class:`rig.runtime.Host`) and reduces the log
to its metrics and, for the force and bending tests, to a bench test.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import uuid
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from hea_core.errors import InputError
from hea_core.outpath import check_output
from rig import store
from rig.camera import CameraSpec
from rig.drive import actuator_for
from rig.emulator import GENERATOR, Emulator
from rig.experiments import Experiment, StepTest, make
from rig.faults import FaultPlan
from rig.link import FdLink, LockstepLink, SerialLink
from rig.physics import CONTACT_ANGLE_RAD
from rig.runlog import RunLog, log_bytes
from rig.runtime import Host, HostConfig, RigFault


class Links:
    """The open device and camera links, and the emulator process behind them (if any)."""

    def __init__(self, device, camera=None, process=None, emulator=None, port=""):
        self.device, self.camera, self.process, self.emulator, self.port = device, camera, process, emulator, port

    def close(self) -> None:
        for link in (self.device, self.camera):
            if link is not None:
                link.close()
        if self.process is not None:
            self.process.terminate()
            try:
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(5)
            for f in (self.process.stdout, self.process.stderr):
                f.close()


def start_emulator(args: list[str], timeout_s: float = 120.0) -> tuple[subprocess.Popen, str, str | None]:
    """Start ``hea rig emulate ARGS``; returns (process, device path, camera path) from its first line."""
    # its messages go to a file, not a pipe nobody reads (a full pipe would stall the emulator's loop)
    err_file = tempfile.TemporaryFile("w+")
    proc = subprocess.Popen(
        [sys.executable, "-m", "hea", "rig", "emulate", "--json", "--with-parent", *args],
        stdin=subprocess.PIPE,  # held open by this process: its end, however it ends, stops the emulator
        stdout=subprocess.PIPE,
        stderr=err_file,
        text=True,
    )
    proc.stderr = err_file
    line = proc.stdout.readline()
    if not line:
        proc.wait(5)
        err_file.seek(0)
        err = err_file.read().strip().splitlines()
        raise InputError(f"the emulator did not start: {err[-1] if err else 'no output'}", column="--port")
    doc = json.loads(line)
    return proc, doc["device"], doc.get("camera")


def open_links(port: str, fixture: str = "free", design=None, emulator_args=(), lockstep: Emulator | None = None):
    """Open ``port``: a serial device path, ``emulator`` (a new emulator process) or a lockstep emulator."""
    if lockstep is not None:
        link = LockstepLink(lockstep)
        return Links(link, link.camera, emulator=lockstep, port="lockstep")
    if port == "emulator":
        args = ["--fixture", fixture, *emulator_args]
        if design is not None:
            args += ["--design", str(design)]
        proc, dev, cam = start_emulator(args)
        return Links(SerialLink(dev), FdLink(cam) if cam else None, process=proc, port=f"emulator {dev}")
    return Links(SerialLink(port), port=port)


def _file_sha(path) -> str | None:
    return None if path is None else hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run_experiment(
    links: Links,
    name: str,
    out_dir,
    db=None,
    design=None,
    duration_s: float | None = None,
    config: HostConfig | None = None,
    material: str = "PDMS",
    fiber_turns: int = 240,
    emulated: dict | None = None,
    progress=None,
    host: Host | None = None,
    keep_latency: bool = False,
    **options,
) -> dict:
    """Run experiment ``name`` and return its document (status, metrics, files, counters)."""
    cfg = config or HostConfig()
    act = actuator_for(design)
    exp = make(name, act, cfg.tick_s, duration_s, **options)
    out = Path(out_dir)
    # the log streams to disk: a folder without room for it fails now, not an hour into the run
    check_output(out, folder=True, need_bytes=int(log_bytes(exp.total_s)), what="--out")
    run_id = f"{time.strftime('%Y%m%dT%H%M%S')}-{uuid.uuid4().hex[:6]}"
    conf = {
        "host": asdict(cfg),
        "experiment": name,
        "duration_s": exp.duration_s,
        "options": exp.options(),
        "design": None if design is None else str(design),
        "design_sha256": _file_sha(design),
        "actuator": act.source,
        "emulated": emulated,
    }
    if db is not None:
        store.begin_run(db, run_id, name, links.port, out, conf)
    log = RunLog(out, {"run_id": run_id, "status": "aborted", "port": links.port, "config": conf, "pid": os.getpid()})
    host = host or Host(links.device, links.camera if exp.camera else None, cfg)
    doc = {"run_id": run_id, "experiment": name, "out_dir": str(out), "port": links.port}
    try:
        ack = host.connect()
        doc["firmware"] = ack.fw_version
        log.record["firmware"] = ack.fw_version
        log.write_record()
        host.arm()
        stats = host.run(exp, log, progress)
    except RigFault as e:
        log.close(status="fault", message=str(e))
        doc.update(status="fault", message=str(e), counters_host=host.rx.counters.as_dict())
        if db is not None:
            store.finish_run(db, run_id, f"fault: {e}", doc.get("firmware"), log.samples.rows, {})
        raise
    log.close(status="complete")
    metrics = analyse(out, exp, cfg)
    metrics.update(
        ticks=stats.ticks,
        late_events=stats.late_events,
        camera_frames=stats.camera_frames,
        camera_missing=stats.camera_missing,
        camera_dropped=stats.camera_dropped,
        camera_late=stats.camera_late,
        camera_skipped=stats.camera_skipped,
        latency_p50_ms=_pct(stats.latency_s, 50),
        latency_p99_ms=_pct(stats.latency_s, 99),
        latency_max_ms=_pct(stats.latency_s, 100),
        host_overruns=int(np.sum(np.asarray(stats.latency_s) > cfg.tick_s)),
    )
    doc.update(
        status="complete",
        metrics=metrics,
        counters_host=stats.counters_host,
        counters_device=stats.counters_device,
        samples=log.samples.rows,
    )
    if keep_latency:
        doc["_latency_s"] = list(stats.latency_s)
    test_id = None
    status = "complete"
    if db is not None and isinstance(exp, StepTest):
        frame, meta = bench_test(out, exp, run_id, ack.fw_version, conf, material, fiber_turns, emulated)
        try:
            test_id = store.ingest_test(db, out / f"{name}.csv", frame, meta)
            doc["test_id"] = test_id
        except InputError as e:
            # the run is complete and logged; its steps did not pass the bench's checks (kept in the file)
            doc["bench_rejected"] = str(e)
            status = "complete; bench test rejected"
    if db is not None:
        store.finish_run(db, run_id, status, ack.fw_version, log.samples.rows, metrics, test_id)
    log.record.update(status="complete", metrics=metrics, test_id=test_id)
    log.write_record()
    return doc


def _pct(x, q) -> float:
    return float(np.percentile(np.asarray(x) * 1e3, q)) if len(x) else math.nan


def tick_table(out) -> pd.DataFrame:
    """Per device tick: the command and reference (ticks.csv) with the tick's mean readings (samples.csv)."""
    s = pd.read_csv(Path(out) / "samples.csv")
    t = pd.read_csv(Path(out) / "ticks.csv")
    m = s.groupby("tick", as_index=False)[["supply_Pa", "actuator_Pa", "load_N"]].mean()
    return t.merge(m, on="tick", how="inner")


def analyse(out, exp: Experiment, cfg: HostConfig) -> dict:
    """The run's metrics from its log (RMS pressure error, final tip error, ...)."""
    df = tick_table(out)
    m: dict = {"n_ticks_logged": int(len(df))}
    if df["p_ref_Pa"].notna().any():
        e = (df["p_ref_Pa"] - df["actuator_Pa"]).dropna()
        m["rms_error_kPa"] = float(np.sqrt(np.mean(e**2)) / 1e3)
        m["max_error_kPa"] = float(np.max(np.abs(e)) / 1e3)
    if df["target_m"].notna().any():
        cam = pd.read_csv(Path(out) / "camera.csv")
        cam = cam[cam["ok"] == 1]
        if len(cam):
            t_end = cam["t_us"].max()
            last = cam[cam["t_us"] >= t_end - 0.5e6]
            target = float(df["target_m"].dropna().iloc[-1])
            m["target_mm"] = target * 1e3
            m["final_tip_y_mm"] = float(last["tip_y_m"].median() * 1e3)
            m["final_error_mm"] = m["final_tip_y_mm"] - m["target_mm"]
    m["valve_switches"] = int((df["bits"].to_numpy()[1:] != df["bits"].to_numpy()[:-1]).sum())
    return m


def bench_test(out, exp: StepTest, run_id, firmware, conf, material, fiber_turns, emulated):
    """(frame, metadata) of the bench file of a force or bending test: the steps' read windows at 10 Hz."""
    df = tick_table(out)
    t = df["t_s"].to_numpy()
    win = np.array([exp.step_of(x)[1] for x in t])
    df = df[win].copy()
    df["step"] = [exp.step_of(x)[0] for x in df["t_s"]]
    df["bin"] = (df["t_s"] / 0.1).astype(int)
    g = df.groupby("bin", as_index=False).mean(numeric_only=True)
    frame = pd.DataFrame({"time_s": g["t_s"].round(3), "pressure_kPa": g["actuator_Pa"] / 1e3})
    if exp.fixture == "load-cell":
        frame["force_N"] = g["load_N"]
    else:
        cam = pd.read_csv(Path(out) / "camera.csv")
        cam = cam[cam["ok"] == 1]
        t0 = df["tick"].min()
        # the camera's frame times on the ticks' clock: device us since the run's first commanded tick
        s = pd.read_csv(Path(out) / "samples.csv", usecols=["tick", "t_us"]).drop_duplicates("tick")
        t_us0 = int(s.loc[s["tick"] == t0, "t_us"].iloc[0]) - int(round(df["t_s"].min() * 1e6))
        ct = (cam["t_us"] - t_us0) * 1e-6
        L = conf.get("length_m") or 0.17
        frame["tip_dx_mm"] = np.interp(g["t_s"], ct, cam["tip_x_m"]) * 1e3 - L * 1e3
        frame["tip_dy_mm"] = np.interp(g["t_s"], ct, cam["tip_y_m"]) * 1e3
    frame["direction"] = "load"
    frame["repeat"] = 1
    steps = exp.steps_Pa
    meta = {
        "test_id": f"rig-{run_id}-{exp.name}",
        "material": material,
        "fiber_turns": fiber_turns,
        "steps": {
            "start": steps[0] / 1e3,
            "stop": steps[-1] / 1e3,
            "step": (steps[1] - steps[0]) / 1e3,
            "unit": "kPa",
            "tolerance": 20.0,
        },
        # the open-loop law leaves the held pressure off its step by its model's error (the paper's 10 kPa
        # tolerance plus the valves' mismatch): the range covers the readings, the tolerance the steps
        "pressure_range": {"min": 0.0, "max": steps[-1] / 1e3 + 50.0, "unit": "kPa"},
        "instrument": f"hea rig ({firmware}), {conf['host']['samples_per_tick']} samples a "
        f"{conf['host']['tick_us']} us tick",
        "synthetic": bool(emulated),
        "notes": f"rig run {run_id}; git {store.git_revision()}; config {json.dumps(conf['host'], sort_keys=True)}"
        + (f"; SYNTHETIC: emulated bench ({GENERATOR}, seed {emulated.get('seed')})" if emulated else ""),
    }
    if exp.fixture == "load-cell":
        meta["contact_angle_deg"] = math.degrees(CONTACT_ANGLE_RAD)
    if emulated:
        meta["generator"] = GENERATOR
        meta["seed"] = int(emulated.get("seed", 0))
    return frame, meta


def lockstep_emulator(name: str, design=None, faults: FaultPlan | None = None, seed: int = 0, camera=None, **kw):
    """An in-process emulator with the fixture the experiment needs (tests, offline comparison)."""
    fixture = "load-cell" if name == "force-test" else "free"
    return Emulator(design, fixture, faults, camera or CameraSpec(seed=seed), seed, **kw)
