"""The Rig page's actions: connect to the device (the emulator by default), run an experiment, stop it,
emergency stop, and the live state for the plots.

Connect with ``emulator`` starts ``hea rig emulate`` (its own process; its camera ``ideal``, the tip with
noise, or ``render``, frames of the tube the host measures); Start runs ``hea rig run --json`` in
its own process (the CLI itself, so the document is the CLI's), logging to ``<out>/rig/<time>``. The
host's tick loop must not share the app's interpreter: the app's background jobs (the materials fits)
would take its time and its commands would be late. The live plots read the run's log as it is written
(``samples.csv`` flushed every 100 ms, ``camera.csv``, ``events.csv``, and a render camera's latest frame
with the centreline the host measured on it, ``frame.json``); Stop sends SIGTERM (a normal end),
EMERGENCY STOP sends SIGUSR1 (the run's ESTOP), or, with no run, an ESTOP frame to the device.
"""

from __future__ import annotations

import io
import json
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd

from hea_core.errors import InputError
from rig import protocol as P
from rig.camera import FULL_SIZE_PX, layer_arc
from rig.experiments import NAMES
from rig.link import SerialLink
from rig.session import start_emulator

EXPERIMENTS = NAMES
CAMERAS = ("ideal", "render")
TAIL_BYTES = 400_000  # about 10 s of samples
_RIGS: dict[int, LiveRig] = {}


def _tail(path: Path, n_bytes: int = TAIL_BYTES) -> pd.DataFrame | None:
    """The last complete rows of a CSV being written (header from the first line)."""
    if not path.exists():
        return None
    with open(path, "rb") as f:
        header = f.readline()
        size = f.seek(0, 2)
        f.seek(max(len(header), size - n_bytes))
        body = f.read()
    if size - n_bytes > len(header):
        body = body.split(b"\n", 1)[-1]
    body = body.rsplit(b"\n", 1)[0] if not body.endswith(b"\n") else body
    try:
        return pd.read_csv(io.BytesIO(header + body))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError):
        return None


def latest_frame(run_dir: Path) -> dict | None:
    """The run's latest rendered camera frame (``frame.json``, rig.runlog) as the page draws it: the JPEG as a
    data URI, its size, and the centreline and tip the host measured on it (pixels)."""
    path = run_dir / "frame.json"
    if not path.exists():
        return None
    try:
        f = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    scale = float(f.get("scale") or 1.0)
    return {
        "i": f.get("i"),
        "t_s": f.get("t_us", 0) * 1e-6,
        "ok": bool(f.get("ok")),
        "flags": f.get("flags") or [],
        "size_px": [round(n * scale) for n in FULL_SIZE_PX],
        "src": "data:image/jpeg;base64," + f.get("jpeg_base64", ""),
        "centreline_px": f.get("centreline_px") or [],
        "tip_px": f.get("tip_px"),
    }


class LiveRig:
    """A connection (an emulator process or a port) and at most one run process."""

    def __init__(self, out_dir):
        self.out = Path(out_dir)
        self.port: str | None = None
        self.camera_port: str | None = None
        self.emulator: subprocess.Popen | None = None
        self.run: subprocess.Popen | None = None
        self.run_dir: Path | None = None
        self.experiment = ""
        self.status = "not connected"
        self.result: dict | None = None
        self.view = None
        self._builder = None
        self._watch: threading.Thread | None = None

    def watch(self, builder, period_s: float = 1.0) -> None:
        """Keep ``builder(state())`` in ``view``, refreshed every ``period_s`` by a thread: the page's timer
        returns the latest view at once, however long reading the log and building figures takes (a
        loaded machine would otherwise answer each request after the next one was sent, and Dash drops
        overtaken answers)."""
        self._builder = builder
        if self._watch is None:
            self._watch = threading.Thread(target=self._refresh, args=(period_s,), daemon=True)
            self._watch.start()

    def _refresh(self, period_s: float) -> None:
        while True:
            try:
                self.view = self._builder(self.state())
            except Exception as e:
                self.view = ("error", f"{type(e).__name__}: {e}")
            time.sleep(period_s)

    @property
    def running(self) -> bool:
        return self.run is not None and self.run.poll() is None

    def connect(self, port: str = "emulator", fixture: str = "free", camera: str = "ideal") -> dict:
        """``emulator``: start one (the tip on the load cell with ``fixture="load-cell"``, its camera
        ``camera``: ideal or render); else a serial port."""
        if self.running:
            raise InputError("a run is in progress: stop it first", column="port")
        if camera not in CAMERAS:
            raise InputError(f"unknown camera {camera!r}; expected one of {', '.join(CAMERAS)}", column="camera")
        self.disconnect()
        if port == "emulator":
            self.emulator, self.port, self.camera_port = start_emulator(["--fixture", fixture, "--camera", camera])
            self.status = f"connected: emulator {self.port} (camera {camera})"
        else:
            SerialLink(port).close()  # it opens (else InputError naming the port)
            self.port = port
            self.status = f"connected: {port}"
        return self.state()

    def disconnect(self) -> None:
        if self.emulator is not None:
            self.emulator.terminate()
            try:
                self.emulator.wait(5)
            except subprocess.TimeoutExpired:
                self.emulator.kill()
                self.emulator.wait(5)
            for f in (self.emulator.stdout, self.emulator.stderr):
                f.close()
        self.emulator = self.port = self.camera_port = None
        self.status = "not connected"

    def start(self, experiment: str, duration_s: float, db) -> dict:
        if self.port is None:
            raise InputError("not connected: press Connect first", column="port")
        if self.running:
            raise InputError("a run is in progress", column="experiment")
        if experiment not in EXPERIMENTS:
            raise InputError(f"unknown experiment {experiment!r}; expected one of {', '.join(EXPERIMENTS)}")
        self.run_dir = self.out / "rig" / time.strftime("%Y%m%dT%H%M%S")
        cmd = [sys.executable, "-m", "hea", "rig", "run", "--port", self.port, "--experiment", experiment]
        cmd += ["--duration-s", str(float(duration_s)), "--db", str(db), "--out", str(self.run_dir), "--json"]
        if self.camera_port:
            cmd += ["--camera-port", self.camera_port]
        self.run = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.experiment, self.result = experiment, None
        self.status = f"running {experiment}"
        return self.state()

    def stop(self) -> dict:
        if self.running:
            self.run.send_signal(signal.SIGTERM)
            self.status = "stopping"
        return self.state()

    def estop(self) -> dict:
        """The run's emergency stop (SIGUSR1: the host sends ESTOP); with no run, ESTOP straight to the device."""
        if self.running:
            self.run.send_signal(signal.SIGUSR1)
            self.status = "emergency stop sent to the run"
        elif self.port is not None:
            link = SerialLink(self.port)
            try:
                link.write(P.encode(P.Estop(), 0))
            finally:
                link.close()
            self.status = "emergency stop sent to the device"
        return self.state()

    def _collect(self) -> None:
        if self.run is None or self.running or self.result is not None:
            return
        out, err = self.run.communicate()
        if self.run.returncode == 0:
            self.result = json.loads(out)
            self.status = f"{self.experiment}: {self.result['status']}"
        else:
            last = err.strip().splitlines()[-1] if err.strip() else f"exit {self.run.returncode}"
            self.result = {"status": "fault", "message": last}
            self.status = f"{self.experiment}: {last.removeprefix('hea rig run: ')}"

    def state(self) -> dict:
        """Status, the latest samples (tick means), camera tip and event counts, and the run's document."""
        self._collect()
        doc: dict = {"status": self.status, "connected": self.port is not None, "running": self.running}
        series = {k: [] for k in ("t_s", "supply_kPa", "actuator_kPa", "hp", "lp", "tip_y_mm")}
        events: dict = {}
        if self.run_dir is not None:
            s = _tail(self.run_dir / "samples.csv")
            if s is not None and len(s):
                g = s.groupby("tick", sort=True).agg(
                    t_us=("t_us", "first"),
                    sup=("supply_Pa", "mean"),
                    act=("actuator_Pa", "mean"),
                    v=("valves", "first"),
                )
                t0 = int(g["t_us"].iloc[0])
                series.update(
                    t_s=(((g["t_us"] - t0) % (1 << 32)) * 1e-6).tolist(),
                    supply_kPa=(g["sup"] / 1e3).tolist(),
                    actuator_kPa=(g["act"] / 1e3).tolist(),
                    hp=(g["v"] % 2).tolist(),
                    lp=((g["v"] // 2) % 2).tolist(),
                )
                c = _tail(self.run_dir / "camera.csv", 20_000)
                if c is not None and len(c):
                    ok = c[c["ok"] == 1]
                    if len(ok):
                        doc["tip_y_mm"] = float(ok["tip_y_m"].iloc[-1] * 1e3)
                        x, y, _ = layer_arc(float(ok["angle_rad"].iloc[-1]), 0.17)
                        doc["centreline_mm"] = {"x": (x * 1e3).tolist(), "y": (y * 1e3).tolist()}
                frame = latest_frame(self.run_dir)
                if frame is not None:
                    doc["frame"] = frame
            ev = _tail(self.run_dir / "events.csv", 100_000)
            if ev is not None and len(ev):
                events = (
                    ev["text"].astype(str).str.replace(r" (at|for) tick.*", "", regex=True).value_counts().to_dict()
                )
        doc["series"] = series
        res = self.result or {}
        doc["counters"] = {
            **{f"host {k}": v for k, v in (res.get("counters_host") or {}).items()},
            **{f"device {k}": v for k, v in (res.get("counters_device") or {}).items()},
            **{f"events: {k}": int(v) for k, v in events.items()},
        }
        doc["result"] = self.result
        return doc


def live(state) -> LiveRig:
    """The app's rig (one per app state)."""
    key = id(state)
    if key not in _RIGS:
        _RIGS[key] = LiveRig(state.out)
    return _RIGS[key]
