"""The device emulator: :class:`rig.device.EmulatedDevice` on :class:`rig.physics.EmulatedBench`, with the
camera side channel and the injected faults, stepped one device tick at a time.

:class:`Emulator` is the lockstep core (``step(host_bytes) -> (device_bytes, camera_bytes)``, no clock);
:func:`serve` runs it in real time behind two pseudo-terminals (``hea rig emulate``). Everything here is
synthetic: the bench is control's model, the sensors' noise is seeded.
"""

from __future__ import annotations

import os
import select
import sys
import time
import tty
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from rig import protocol as P
from rig.camera import CameraSpec, encode_frame
from rig.device import EmulatedDevice
from rig.faults import FaultPlan, FrameFilter
from rig.physics import EmulatedBench, SensorFaults

GENERATOR = "hea rig emulate (rig.emulator)"
#: camera bytes the real-time loop holds for a host that reads slowly (about ten rendered frames)
CAMERA_BACKLOG_BYTES = 1 << 20


@dataclass
class Transition:
    """A change of the device's status bits or valves, or an injected fault, at a device tick."""

    tick: int
    t_us: int
    what: str
    status: int
    valves: int


@dataclass
class EmulatorLog:
    transitions: list[Transition] = field(default_factory=list)

    def first(self, prefix: str) -> Transition | None:
        return next((t for t in self.transitions if t.what.startswith(prefix)), None)


class Emulator:
    """One emulated bench and device; ``step`` advances one device tick.

    Parameters
    ----------
    design : design.json or None (the paper's C_A).
    fixture : "free" or "load-cell".
    faults : the faults to inject (:class:`rig.faults.FaultPlan`).
    camera : the camera side channel (:class:`rig.camera.CameraSpec`).
    seed : noise seed of the sensors and the camera.
    on_transition : called with each :class:`Transition` (the CLI prints them).
    """

    def __init__(
        self,
        design=None,
        fixture: str = "free",
        faults: FaultPlan | None = None,
        camera: CameraSpec | None = None,
        seed: int = 0,
        on_transition=None,
        keep_sent: bool = False,
    ):
        self.faults = (faults or FaultPlan()).validate()
        self.camera = (camera or CameraSpec(seed=seed)).validate()
        self.bench = EmulatedBench(design, fixture, seed)
        self.dev = EmulatedDevice()
        rng = np.random.default_rng(self.faults.seed)
        self.to_dev = FrameFilter(self.faults.corrupt, self.faults.loss, rng)
        self.to_host = FrameFilter(self.faults.corrupt, self.faults.loss, rng)
        self.cam_rng = np.random.default_rng(self.camera.seed + 1)
        self.log = EmulatorLog()
        self.on_transition = on_transition
        self.armed_us: int | None = None
        self.connected = True
        self._last = (self.dev.status, self.dev.valves)
        self._cam_next_us = 0
        self._cam_index = 0
        self._cam_pending: deque = deque()
        self._cam_waiting: dict[int, list] = {}
        self._done: set[str] = set()
        self.renderer = None
        #: the render camera's process in real time (:meth:`start_render_worker`); None renders in the tick
        self.worker = None
        self.camera_stats = {"captured": 0, "delivered": 0, "delivered_late": 0, "dropped_busy": 0}
        self._late: list = []
        # keep_sent: the device's SAMPLES frames as sent, before the link's faults (tests compare with them)
        self.sent_samples: list[P.Samples] | None = [] if keep_sent else None
        self._mirror = P.Receiver("device") if keep_sent else None
        if self.camera.mode == "render":
            from rig.frames import Renderer

            self.renderer = Renderer(self.bench.actuator.length_m, scale=self.camera.scale)

    def start_render_worker(self, depth: int | None = None) -> None:
        """Render in a process of its own (real time): the tick loop never waits for a frame; one not back
        by its delivery time goes out marked late, one the busy worker cannot take is dropped (:meth:`_camera`)."""
        if self.camera.mode != "render" or self.worker is not None:
            return
        from rig.render_worker import DEPTH, RenderWorker

        self.worker = RenderWorker(self.bench.actuator.length_m, scale=self.camera.scale, depth=depth or DEPTH)

    def close(self) -> dict:
        """Stop the render process (if any); returns the camera's counts."""
        stats = dict(self.camera_stats)
        if self.worker is not None:
            r = sorted(self.worker.render_s)
            if r:
                stats["render_ms_p50"] = 1e3 * r[len(r) // 2]
                stats["render_ms_p95"] = 1e3 * r[min(len(r) - 1, int(0.95 * len(r)))]
            self.worker.close()
            self.worker = None
        return stats

    @property
    def tick_s(self) -> float:
        return self.dev.config.tick_us * 1e-6

    def _note(self, what: str) -> None:
        t = Transition(self.dev.tick_index, self.dev.tick_start_us, what, self.dev.status, self.dev.valves)
        self.log.transitions.append(t)
        if self.on_transition:
            self.on_transition(t)

    def _since_arm(self) -> float | None:
        return None if self.armed_us is None else (self.dev.tick_start_us - self.armed_us) * 1e-6

    def _timed_faults(self) -> bool:
        """Apply the bench faults due now; returns whether host frames are silenced this tick."""
        f, t = self.faults, self._since_arm()
        if t is None:
            return False

        def due(name, start):
            if start is not None and t >= start and name not in self._done:
                self._done.add(name)
                self._note(f"fault {name}")
                return True
            return False

        if due("stuck", f.stuck_s):
            self.bench.faults = SensorFaults(True, self.bench.faults.offset_Pa)
        if f.offset and due("offset", f.offset[0]):
            self.bench.faults = SensorFaults(self.bench.faults.stuck, f.offset[1])
        if f.leak and due("leak", f.leak[0]):
            self.bench.leak_m3_per_s = f.leak[1]
        if due("overpressure", f.overpressure_s):
            self.bench.squeeze_to(1.25 * self.dev.config.p_trip_Pa)
        if due("disconnect", f.disconnect_s):
            self.connected = False
        silent = bool(f.silence_s and f.silence_s[0] <= t < f.silence_s[0] + f.silence_s[1])
        if silent and "silence" not in self._done:
            self._done.add("silence")
            self._note("fault silence")
        return silent

    def step(self, host_bytes: bytes = b"") -> tuple[bytes, bytes]:
        """One device tick: the host's bytes arrive at its start; returns the device's and the camera's bytes."""
        silent = self._timed_faults()
        if self.connected:
            self.dev.feed(self.to_dev(host_bytes, drop_all=silent))
        if self.dev.armed and self.armed_us is None:
            self.armed_us = self.dev.tick_start_us
        self._watch("tick start")
        cfg = self.dev.config
        counts = self.bench.tick(self.dev.valves, self.tick_s, cfg.samples_per_tick)
        self.dev.tick(counts)
        self._watch("tick end")
        out = self.dev.read()
        if self._mirror is not None:
            self.sent_samples += [m for _, m in self._mirror.feed(out) if isinstance(m, P.Samples)]
        cam = self._camera()
        if not self.connected:
            return b"", b""
        return self.to_host(out), cam

    def _watch(self, when: str) -> None:
        now = (self.dev.status, self.dev.valves)
        if now != self._last:
            self._last = now
            s = now[0]
            names = [
                n for b, n in ((1, "safe"), (2, "armed"), (4, "overpressure"), (8, "watchdog"), (16, "estop")) if s & b
            ]
            self._note(f"status {'+'.join(names) or 'none'} valves {now[1]:02b} ({when})")

    def _camera(self) -> bytes:
        """Expose the frames due by this tick's start and send those whose latency has passed.

        Each entry of the pending queue is ``[delivery us, header, image]``; a render camera's image is None
        until its worker returns it. A frame not back by its delivery time is sent when it is back, marked
        ``late_us`` (how late); one that could not be handed over (the worker busy) is dropped; both counted.
        """
        spec = self.camera
        if spec.mode == "off":
            return b""
        now = self.dev.tick_start_us
        st = self.camera_stats
        while now >= self._cam_next_us:
            ang, tx, ty = self.bench.tip()
            i = self._cam_index
            head = {"i": i, "t_us": self._cam_next_us, "fps": spec.fps}
            entry = [self._cam_next_us + int(spec.latency_s * 1e6), head, b""]
            st["captured"] += 1
            if spec.mode == "ideal":
                n = self.cam_rng.normal(0.0, spec.noise_m, 2)
                head.update(tip_x_m=tx + n[0], tip_y_m=ty + n[1], angle_rad=ang)
            else:
                head["scale"] = spec.scale
                if self.worker is None:
                    entry[2] = self.renderer.jpeg(ang, spec.seed + i)
                elif self.worker.submit(i, ang, spec.seed + i):
                    entry[2] = None
                    self._cam_waiting[i] = entry
                else:
                    entry = None
                    st["dropped_busy"] += 1
            if entry is not None:
                self._cam_pending.append(entry)
            self._cam_index += 1
            self._cam_next_us = int(round(self._cam_index * 1e6 / spec.fps))
        out = bytearray()
        if self.worker is not None:
            for i, img in self.worker.results():
                entry = self._cam_waiting.pop(i, None)
                if entry is None:
                    continue
                entry[2] = img
                if entry[0] <= now and entry in self._late:
                    # past its delivery time: sent now, marked
                    self._late.remove(entry)
                    out += self._send(entry, now, late=True)
        while self._cam_pending and self._cam_pending[0][0] <= now:
            entry = self._cam_pending.popleft()
            if entry[2] is None:
                self._late.append(entry)  # still being rendered
                continue
            out += self._send(entry, now)
        return bytes(out)

    def _send(self, entry, now: int, late: bool = False) -> bytes:
        """A frame's bytes; ``late``: it missed the tick of its delivery time (``late_us`` past that time)."""
        due, head, img = entry
        st = self.camera_stats
        if late:
            head["late_us"] = now - due
            st["delivered_late"] += 1
        head["dropped"] = st["dropped_busy"]
        st["delivered"] += 1
        return encode_frame(head, img)


def open_fifo() -> tuple[int, str]:
    """(fd, path) of a named pipe for the camera's frames, in a new folder of its own, its buffer raised to
    1 MiB: a pty holds 4 KiB, so a rendered frame of 20-40 KiB crossed it in pieces, one a host read,
    arriving some 25 ms late."""
    import fcntl
    import tempfile

    path = os.path.join(tempfile.mkdtemp(prefix="hea-camera-"), "camera")
    os.mkfifo(path, 0o600)
    # read-write: opening needs no reader yet, and writes never fail for want of one
    fd = os.open(path, os.O_RDWR | os.O_NONBLOCK)
    try:
        fcntl.fcntl(fd, getattr(fcntl, "F_SETPIPE_SZ", 1031), CAMERA_BACKLOG_BYTES)
    except OSError:
        pass  # the system's limit is lower: the default 64 KiB holds two frames
    return fd, path


def close_fifo(fd: int, path: str) -> None:
    os.close(fd)
    for f in (os.unlink, os.rmdir):
        try:
            f(path if f is os.unlink else os.path.dirname(path))
        except OSError:
            pass


def open_pty() -> tuple[int, int, str]:
    """(master fd, slave fd, slave path) of a raw pseudo-terminal; the slave stays open so the path lives."""
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    return master, slave, os.ttyname(slave)


def _write(fd: int, data: bytes) -> int:
    """Write what the pty takes now; the rest is dropped (a USB device drops what the host does not read)."""
    try:
        return os.write(fd, data) if data else 0
    except (BlockingIOError, OSError):
        return 0


def _drain(fd: int | None, backlog: bytearray, deadline: float) -> None:
    """Until ``deadline`` (monotonic s): write the camera's ``backlog`` as its channel takes it (a frame
    written once a tick would arrive ticks late), else sleep."""
    while True:
        rest = deadline - time.monotonic()
        if rest <= 0:
            return
        if fd is None or not backlog:
            time.sleep(rest)
            return
        _, w, _ = select.select([], [fd], [], rest)
        if w:
            del backlog[: _write(fd, backlog)]
            if backlog:  # the channel is full: the host reads it within about a millisecond
                time.sleep(min(rest, 1e-3))


def serve(emu: Emulator, dev_fd: int, cam_fd: int | None, duration_s: float | None = None, stop=None) -> dict:
    """Run ``emu`` in real time on the pty masters until ``duration_s`` or ``stop()``; returns counts."""
    t0 = time.monotonic()
    k = 0
    overruns = dropped = cam_dropped_bytes = 0
    cam_backlog = bytearray()
    while duration_s is None or k * emu.tick_s < duration_s:
        if stop is not None and stop():
            break
        deadline = t0 + (k + 1) * emu.tick_s
        host = bytearray()
        while True:
            try:
                chunk = os.read(dev_fd, 4096)
            except (BlockingIOError, OSError):
                break
            if not chunk:
                break
            host += chunk
        out, cam = emu.step(bytes(host))
        dropped += len(out) - _write(dev_fd, out)
        if cam_fd is not None:
            # what the channel does not take now goes out at the next ticks (a frame cut short would be lost
            # whole); a host that stops reading loses the backlog beyond a few frames
            cam_backlog += cam
            del cam_backlog[: _write(cam_fd, cam_backlog)]
            if len(cam_backlog) > CAMERA_BACKLOG_BYTES:
                cam_dropped_bytes += len(cam_backlog)
                cam_backlog.clear()
        k += 1
        late = time.monotonic() - deadline
        if late > 0:
            overruns += 1
            emu.dev.overrun()
            if late > emu.tick_s:
                # far behind (the machine stalled): restart the schedule instead of racing to catch up
                t0 = time.monotonic() - k * emu.tick_s
        else:
            _drain(cam_fd, cam_backlog, deadline)
    return {"ticks": k, "overruns": overruns, "dropped_bytes": dropped, "camera_dropped_bytes": cam_dropped_bytes}


def print_transition(t: Transition) -> None:
    print(f"emulator: tick {t.tick} t={t.t_us / 1e6:.3f} s {t.what}", file=sys.stderr, flush=True)


__all__ = ["GENERATOR", "Emulator", "close_fifo", "open_fifo", "open_pty", "serve", "P"]
