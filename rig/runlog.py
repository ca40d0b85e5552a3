"""The run's log on disk: every sample with its device timestamp, the commands and camera frames, the events.

Files in the run's folder (CSV, SI units in the column names):

- ``samples.csv``: ``tick, t_us, supply_Pa, actuator_Pa, load_N, valves, status`` -- one row a sample;
- ``ticks.csv``: ``tick, t_s, bits, p_ref_Pa, p_hat_Pa, target_m, tip_y_m`` -- the command the host sent for
  each device tick and what its law saw;
- ``camera.csv``: ``i, t_us, tip_x_m, tip_y_m, angle_rad, ok, age_us`` (``age_us``: device time when the host
  had the frame, from its latest samples, minus the exposure);
- ``events.csv``: ``t_host_s, tick, source, code, value, text``;
- ``run.json``: the run's record (written atomically at the start and at the end);
- ``frame.json``: the latest rendered camera frame (JPEG, base64) with what the host measured on it
  (``centreline_px``, ``tip_px``, ``ok``), replaced atomically at most every :data:`FRAME_S` of device time
  (the app shows it).

Durability: rows are written to the operating system at least every :data:`FLUSH_S` of device time (and
on every event), so a host killed with ``kill -9`` loses at most that much; the kernel keeps what was
written. A power cut can lose more (no fsync on every flush: 1 kHz of fsyncs would stall the loop).
"""

from __future__ import annotations

import base64
import csv
import json
import time
from pathlib import Path

from hea_core.atomic import write_text

FLUSH_S = 0.1
FRAME_S = 0.5
SAMPLE_COLUMNS = ("tick", "t_us", "supply_Pa", "actuator_Pa", "load_N", "valves", "status")
TICK_COLUMNS = ("tick", "t_s", "bits", "p_ref_Pa", "p_hat_Pa", "target_m", "tip_y_m")
CAMERA_COLUMNS = ("i", "t_us", "tip_x_m", "tip_y_m", "angle_rad", "ok", "age_us")
EVENT_COLUMNS = ("t_host_s", "tick", "source", "code", "value", "text")
#: samples and ticks a second of a run (the device's 1 kHz)
ROWS_PER_S = 1000
#: characters of a samples.csv row plus a ticks.csv row as written: 7 and 7 numbers of up to 18 digits
#: (repr of a float64 in SI), commas and the line end
ROW_PAIR_BYTES = 2 * 7 * 18


def log_bytes(duration_s: float) -> float:
    """Bytes of a run's log on disk for ``duration_s`` of device time: ``ROWS_PER_S`` sample and tick rows a
    second, :data:`ROW_PAIR_BYTES` a pair (the camera's and the events' rows are a few per cent more)."""
    return float(duration_s) * ROWS_PER_S * ROW_PAIR_BYTES


class _Table:
    def __init__(self, path: Path, columns):
        self.f = open(path, "w", encoding="utf-8", newline="")
        self.w = csv.writer(self.f)
        self.w.writerow(columns)
        self.rows = 0

    def add(self, row) -> None:
        self.w.writerow(row)
        self.rows += 1

    def flush(self) -> None:
        self.f.flush()

    def close(self) -> None:
        self.f.close()


class RunLog:
    """The open log of one run in ``out_dir`` (module docstring)."""

    def __init__(self, out_dir, record: dict):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.samples = _Table(self.dir / "samples.csv", SAMPLE_COLUMNS)
        self.ticks = _Table(self.dir / "ticks.csv", TICK_COLUMNS)
        self.camera = _Table(self.dir / "camera.csv", CAMERA_COLUMNS)
        self.events = _Table(self.dir / "events.csv", EVENT_COLUMNS)
        self.record = dict(record)
        self._last_flush_us: int | None = None
        self._last_frame_us: int | None = None
        self.t0 = time.monotonic()
        self.write_record()

    def write_record(self) -> None:
        write_text(self.dir / "run.json", json.dumps(self.record, indent=2, sort_keys=True, default=str) + "\n")

    def sample_rows(self, s, cal) -> None:
        """The rows of one SAMPLES frame in SI (``cal``: ``{ch: (gain, offset)}``)."""
        (g0, o0), (g1, o1), (g2, o2) = cal[0], cal[1], cal[2]
        for i, (c0, c1, c2) in enumerate(s.counts):
            self.samples.add(
                (s.tick, s.t_us + i * s.dt_us, g0 * c0 + o0, g1 * c1 + o1, g2 * c2 + o2, s.valves, s.status)
            )
        if self._last_flush_us is None:
            self._last_flush_us = s.t_us
        if (s.t_us - self._last_flush_us) % (1 << 32) >= FLUSH_S * 1e6:
            self.flush()
            self._last_flush_us = s.t_us

    def latest_frame(self, head: dict, image: bytes, measured: dict) -> None:
        """Keep the camera frame ``image`` (JPEG) with its measurement as ``frame.json`` (module docstring)."""
        t = int(head["t_us"])
        if self._last_frame_us is not None and t - self._last_frame_us < FRAME_S * 1e6:
            return
        self._last_frame_us = t
        doc = {
            "i": head.get("i"),
            "t_us": t,
            "scale": head.get("scale", 1.0),
            "ok": bool(measured.get("ok")),
            "flags": measured.get("flags", []),
            "tip_y_mm": measured.get("tip_y_mm"),
            "centreline_px": measured.get("centreline_px"),
            "tip_px": measured.get("tip_px"),
            "jpeg_base64": base64.b64encode(image).decode("ascii"),
        }
        write_text(self.dir / "frame.json", json.dumps(doc))

    def event(self, tick, source: str, code, value, text: str) -> None:
        self.events.add((round(time.monotonic() - self.t0, 6), tick, source, code, value, text))
        self.flush()

    def flush(self) -> None:
        for t in (self.samples, self.ticks, self.camera, self.events):
            t.flush()

    def close(self, **record) -> None:
        self.flush()
        for t in (self.samples, self.ticks, self.camera, self.events):
            t.close()
        self.record.update(record)
        self.write_record()
