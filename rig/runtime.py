"""The host runtime: handshake, arming, the tick loop (samples in, each tick's command out ``lead`` ticks
ahead), the camera, the host's own fault checks, the log, and a safe end.

Loop. Every SAMPLES frame of device tick ``k`` is logged; the host then commands device tick
``k + 1 + lead`` (the device is running ``k + 1``; ``lead`` = 2 by default, so a command has two whole ticks
to arrive), and every tick skipped by a lost SAMPLES frame is commanded too, in order. The commands feed the
device's watchdog; a HEARTBEAT goes out when nothing else has for ``heartbeat_s``.

The host stops the run with a message and the device's safe state (ESTOP; or the device has already
entered it) on: a device event (watchdog, overpressure, estop, arm refused), no valid device frame for
``silence_s`` (disconnected), an actuator reading stuck at one count for ``stuck_samples`` samples (a live
transducer's noise moves its counts), a reading outside the transducer's range (0 or 1023 counts, a broken
wire), and, while the model-based law runs, an actuator reading that departs from the law's own estimate
by more than ``deviation_Pa`` for ``deviation_s`` (a sensor offset or a leak). Before arming, the actuator
must read within ``zero_tolerance_Pa`` of zero with the tube vented (an offset sensor).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from hea_core.errors import HEAError
from rig import protocol as P
from rig.camera import FrameReader
from rig.experiments import Experiment, Observation
from rig.link import LinkLost
from rig.runlog import RunLog

SAFETY_EVENTS = {
    P.EventCode.WATCHDOG: "the device's watchdog tripped (no host frame for its watchdog time)",
    P.EventCode.OVERPRESSURE: "the device tripped on overpressure",
    P.EventCode.ESTOP: "emergency stop",
    P.EventCode.ARM_REFUSED: "the device refused to arm (actuator above the trip limit)",
}


class RigFault(HEAError):
    """A run stopped by a fault; ``.message`` says which and what the device did."""


@dataclass(frozen=True)
class HostConfig:
    """The device configuration the host sends (HELLO) and the host's own limits (SI)."""

    tick_us: int = 5000
    watchdog_ms: int = 50
    p_trip_Pa: int = 400_000
    safe_bits: int = P.LP
    samples_per_tick: int = 5
    lead: int = 2
    heartbeat_s: float = 0.02
    silence_s: float = 0.05
    stuck_samples: int = 50
    deviation_Pa: float = 60e3
    deviation_s: float = 0.1
    zero_tolerance_Pa: float = 20e3

    def hello(self) -> P.Hello:
        return P.Hello(
            self.tick_us, self.watchdog_ms, int(self.p_trip_Pa), self.safe_bits, self.samples_per_tick
        ).validate()

    @property
    def tick_s(self) -> float:
        return self.tick_us * 1e-6


@dataclass
class RunStats:
    ticks: int = 0
    late_events: int = 0
    queue_full: int = 0
    latency_s: list = field(default_factory=list)
    counters_host: dict = field(default_factory=dict)
    counters_device: dict = field(default_factory=dict)
    camera_frames: int = 0
    #: frames the camera's index skipped (dropped by the emulator's render camera, or lost on the way)
    camera_missing: int = 0
    #: frames the emulator reports it dropped (the last header's ``dropped``)
    camera_dropped: int = 0
    #: frames that came past the camera's latency (header ``late_us``): logged, not used by the laws
    camera_late: int = 0
    #: frames of a backlog logged without being measured (only the newest of a read is)
    camera_skipped: int = 0


class Host:
    """One connection to a device over ``link`` (and its camera over ``camera_link``)."""

    def __init__(self, link, camera_link=None, config: HostConfig | None = None):
        self.link = link
        # the lockstep link has its own clock (device time); a real link runs on the host's
        self.clock = getattr(link, "clock", time.monotonic)
        self.camera_link = camera_link
        self.cfg = config or HostConfig()
        self.rx = P.Receiver("device")
        self.tx = P.Sender()
        self.frames = FrameReader()
        self.ack: P.HelloAck | None = None
        self.cal: dict = {}
        self.last_rx = self.clock()
        self.last_tx = 0.0
        self.last_samples: P.Samples | None = None
        self.obs = Observation()
        self.stats = RunStats()
        self.events: list[P.Event] = []
        self._pending: list[P.Message] = []
        # set from another thread (the app's buttons): stop ends the run normally, estop stops it as a fault
        self.stop_requested = False
        self.estop_requested = False
        #: called with each SAMPLES frame and its SI rows (the app's live plots)
        self.on_samples = None
        self._frames_seen: set[int] = set()
        self._now_tick: int | None = None

    # -- sending and receiving ---------------------------------------------------------------------------
    def send(self, *msgs: P.Message) -> None:
        self.link.write(b"".join(self.tx.encode(m) for m in msgs))
        self.last_tx = self.clock()

    def receive(self, timeout_s: float) -> list[P.Message]:
        data = self.link.read(timeout_s)
        msgs = [m for _, m in self.rx.feed(data)]
        if msgs:
            self.last_rx = self.clock()
        return msgs

    def wait_for(self, kind, timeout_s: float = 0.5, accept=None):
        """Read until a message of ``kind`` (and ``accept(msg)``) arrives; the others are kept in order."""
        end = self.clock() + timeout_s
        while self.clock() < end:
            for m in self.receive(min(0.01, max(0.0, end - self.clock()))):
                if isinstance(m, kind) and (accept is None or accept(m)):
                    return m
                self._pending.append(m)
        return None

    # -- connection ----------------------------------------------------------------------------------------
    def connect(self, tries: int = 3) -> P.HelloAck:
        for _ in range(tries):
            self.tx.reset()
            self.send(self.cfg.hello())
            ack = self.wait_for(P.HelloAck, 0.5)
            if ack is not None:
                if ack.proto != P.VERSION:
                    raise RigFault(f"device speaks protocol {ack.proto}, this host {P.VERSION}")
                if (ack.tick_us, ack.samples_per_tick) != (self.cfg.tick_us, self.cfg.samples_per_tick):
                    raise RigFault(f"device took tick {ack.tick_us} us x {ack.samples_per_tick}, not the one asked")
                self.ack = ack
                # the connection starts here (HELLO reset both counters): what came before is not counted
                self.rx.counters = P.ReceiverCounters()
                self.cal = ack.calibration()
                if set(self.cal) != {0, 1, 2}:
                    raise RigFault(f"device reports channels {sorted(self.cal)}, expected 0, 1, 2")
                self._pending.clear()
                return ack
        raise RigFault("no HELLO_ACK from the device after 3 HELLOs (wrong port, or the device is not running)")

    def ping(self, nonce: int) -> float | None:
        """Round trip time (s) of a PING, or None."""
        t0 = time.perf_counter()
        self.send(P.Ping(nonce))
        pong = self.wait_for(P.Pong, 1.0, lambda m: m.nonce == nonce)
        return None if pong is None else time.perf_counter() - t0

    def counters(self, tries: int = 3) -> P.Counters | None:
        """The device's counters (asked again when the request or its answer is lost)."""
        for _ in range(tries):
            self.send(P.CountersReq())
            c = self.wait_for(P.Counters, 0.2)
            if c is not None:
                return c
        return None

    def si(self, s: P.Samples) -> np.ndarray:
        """The samples of a SAMPLES frame in SI, (n, 3)."""
        c = np.asarray(s.counts, dtype=float).reshape(-1, 3)
        g = np.array([self.cal[i][0] for i in range(3)])
        o = np.array([self.cal[i][1] for i in range(3)])
        return c * g + o

    def idle(self, seconds: float) -> list[P.Samples]:
        """Read for ``seconds`` (heartbeats keep the link alive); returns the SAMPLES frames."""
        out = []
        end = self.clock() + seconds
        while self.clock() < end:
            for m in self._take(self.receive(0.01)):
                if isinstance(m, P.Samples):
                    out.append(m)
            if self.clock() - self.last_tx > self.cfg.heartbeat_s:
                self.send(P.Heartbeat())
        return out

    def _take(self, msgs):
        if self._pending:
            msgs = self._pending + msgs
            self._pending = []
        return msgs

    def arm(self) -> None:
        """Check the vented actuator reads zero, then ARM; raises RigFault when the device refuses."""
        rest = self.idle(0.05)
        if not rest:
            raise RigFault("no samples from the device before arming")
        p = np.concatenate([self.si(s)[:, 1] for s in rest])
        if abs(float(np.median(p))) > self.cfg.zero_tolerance_Pa:
            raise RigFault(
                f"the actuator sensor reads {np.median(p) / 1e3:.1f} kPa with the tube vented "
                f"(expected within {self.cfg.zero_tolerance_Pa / 1e3:g} kPa of zero): offset or a blocked vent"
            )
        self.send(P.Arm())
        ev = self.wait_for(P.Event, 0.5, lambda m: m.code in (P.EventCode.ARMED, P.EventCode.ARM_REFUSED))
        if ev is None or ev.code != P.EventCode.ARMED:
            raise RigFault(SAFETY_EVENTS[P.EventCode.ARM_REFUSED] if ev else "no answer to ARM from the device")

    def end(self) -> None:
        """A normal end: HELLO puts the device in its safe state (vented) without an alarm."""
        self.send(self.cfg.hello())
        self.wait_for(P.HelloAck, 0.3)

    def estop(self) -> None:
        self.send(P.Estop())

    # -- the run -------------------------------------------------------------------------------------------
    def run(self, exp: Experiment, log: RunLog, progress=None) -> RunStats:
        """Run ``exp`` (already connected and armed); raises :class:`RigFault` after a safe stop."""
        cfg = self.cfg
        n_ticks = int(round(exp.total_s / cfg.tick_s))
        k0 = None  # device tick commanded as the experiment's tick 0
        next_cmd = None
        end_tick = None
        stuck_run, stuck_val = 0, None
        dev_since = None
        self.last_rx = self.clock()
        if self.camera_link is not None:
            # frames from before the run (the camera ran while the host connected): not this run's
            self.camera_link.read(0.0)
        while True:
            try:
                data = self.link.read(cfg.tick_s)
            except LinkLost as e:
                self._fault(log, f"link lost: {e}", None)
            t_read = time.perf_counter()
            msgs = self._take([m for _, m in self.rx.feed(data)])
            now = self.clock()
            if msgs:
                self.last_rx = now
            elif now - self.last_rx > cfg.silence_s:
                self._fault(
                    log, f"no valid frame from the device for {cfg.silence_s * 1e3:.0f} ms (disconnected?)", None
                )
            # the device's time now: the end of the newest tick it reported (the camera's frames' age)
            self._now_tick = max((m.tick for m in msgs if isinstance(m, P.Samples)), default=self._now_tick)
            self._camera(log)
            for m in msgs:
                if isinstance(m, P.Event):
                    self.events.append(m)
                    text = self._event_text(m)
                    log.event(m.tick, "device", int(m.code), m.value, text)
                    if m.code == P.EventCode.LATE:
                        self.stats.late_events += 1
                    elif m.code == P.EventCode.QUEUE_FULL:
                        self.stats.queue_full += 1
                    elif m.code in SAFETY_EVENTS:
                        self._fault(log, text, m.tick, already_safe=True)
                    continue
                if not isinstance(m, P.Samples):
                    continue
                log.sample_rows(m, self.cal)
                self.last_samples = m
                si = self.si(m)
                self.obs.supply_Pa, self.obs.actuator_Pa, self.obs.load_N = (float(v) for v in si[-1])
                # host checks on the samples
                for c in (r[1] for r in m.counts):
                    if c <= 0 or c >= 1023:
                        self._fault(log, f"actuator sensor at the end of its range ({c} counts): broken wire?", m.tick)
                    stuck_run = stuck_run + 1 if c == stuck_val else 1
                    stuck_val = c
                if stuck_run >= cfg.stuck_samples:
                    self._fault(log, f"actuator sensor stuck at {stuck_val} counts for {stuck_run} samples", m.tick)
                p_hat = exp.record.p_hat_Pa
                if math.isfinite(p_hat) and abs(self.obs.actuator_Pa - p_hat) > cfg.deviation_Pa:
                    dev_since = m.tick if dev_since is None else dev_since
                    if (m.tick - dev_since + 1) * cfg.tick_s >= cfg.deviation_s:
                        self._fault(
                            log,
                            f"actuator reads {self.obs.actuator_Pa / 1e3:.0f} kPa, "
                            f"the law expects {p_hat / 1e3:.0f} kPa "
                            f"for {cfg.deviation_s * 1e3:.0f} ms (sensor offset or leak)",
                            m.tick,
                        )
                else:
                    dev_since = None
                if k0 is None:
                    k0 = m.tick + 1 + cfg.lead
                    next_cmd = k0
                    end_tick = k0 + n_ticks
                self.stats.ticks += 1
                sent = False
                while next_cmd <= m.tick + 1 + cfg.lead and next_cmd < end_tick:
                    j = next_cmd - k0
                    bits = exp.command(j, j * cfg.tick_s, self.obs)
                    self.send(P.Valves(next_cmd, bits))
                    r = exp.record
                    log.ticks.add(
                        (next_cmd, round(j * cfg.tick_s, 6), bits, r.p_ref_Pa, r.p_hat_Pa, r.target_m, self.obs.tip_y_m)
                    )
                    next_cmd += 1
                    sent = True
                if sent:
                    self.stats.latency_s.append(time.perf_counter() - t_read)
                if progress is not None and m.tick % 40 == 0:
                    progress(min(1.0, (m.tick - k0 + 1 + cfg.lead) / max(1, n_ticks)))
                if self.on_samples is not None:
                    self.on_samples(m, si)
                if m.tick >= end_tick - 1 or self.stop_requested:
                    return self._finish(log)
            if self.estop_requested:
                self._fault(log, "emergency stop (operator)", None)
            if self.clock() - self.last_tx > cfg.heartbeat_s:
                self.send(P.Heartbeat())

    def _finish(self, log: RunLog) -> RunStats:
        self.end()
        c = self.counters()
        self.stats.counters_device = asdict(c) if c else {}
        self.stats.counters_host = self.rx.counters.as_dict()
        log.flush()
        return self.stats

    def _camera(self, log: RunLog) -> None:
        if self.camera_link is None:
            return
        data = self.camera_link.read(0.0)
        if not data:
            return
        frames = self.frames.feed(data)
        for k, (head, image) in enumerate(frames):
            if image and k < len(frames) - 1:
                # a backlog (the host was held up): only the newest frame is measured, so that measuring
                # stale frames does not hold the tick loop up further; the others are logged unmeasured
                image = b""
                head = {**head, "tip_y_m": None, "skipped": True}
                self.stats.camera_skipped += 1
            i = int(head.get("i", -1))
            self._frames_seen.add(i)
            self.stats.camera_missing = max(self._frames_seen) - min(self._frames_seen) + 1 - len(self._frames_seen)
            self.stats.camera_dropped = max(self.stats.camera_dropped, int(head.get("dropped", 0)))
            late = int(head.get("late_us", 0)) > 0
            self.stats.camera_late += late
            ty, tx, ang = head.get("tip_y_m"), head.get("tip_x_m"), head.get("angle_rad")
            ok = not head.get("skipped")
            if image:
                ty, meas = self._measure(image, float(head.get("scale", 1.0)))
                ok = ty is not None
                tx, ang = (meas.get("tip_x_mm") or math.nan) * 1e-3, math.radians(meas.get("angle_deg") or math.nan)
                log.latest_frame(head, image, meas)
            if ok and not late:  # a late frame is logged, the laws keep the camera's latency
                self.obs.tip_y_m, self.obs.tip_x_m, self.obs.angle_rad = float(ty), tx, ang
            self.stats.camera_frames += 1
            # the device's clock when the host has the frame: the end of the latest tick it reported
            age = "" if self._now_tick is None else (self._now_tick + 1) * self.cfg.tick_us - int(head["t_us"])
            log.camera.add((head["i"], head["t_us"], tx, ty, ang, int(ok), age))

    def _measure(self, image: bytes, scale: float = 1.0):
        """Measure a rendered frame with the calibration of its camera's resolution (header ``scale``)."""
        if not hasattr(self, "_renderers"):
            self._renderers = {}
        if scale not in self._renderers:
            from rig.frames import Renderer

            self._renderers[scale] = Renderer(scale=scale)
        return self._renderers[scale].measure(image)

    def _event_text(self, ev: P.Event) -> str:
        code = P.EventCode(ev.code) if ev.code in P.EventCode._value2member_map_ else None
        base = SAFETY_EVENTS.get(code, code.name.lower().replace("_", " ") if code else f"event {ev.code}")
        if code == P.EventCode.OVERPRESSURE:
            return f"{base}: {ev.value / 1e3:.0f} kPa > {self.cfg.p_trip_Pa / 1e3:.0f} kPa at tick {ev.tick}"
        if code == P.EventCode.LATE:
            return f"late command for tick {ev.value}"
        return f"{base} at tick {ev.tick}"

    def _fault(self, log: RunLog, message: str, tick, already_safe: bool = False):
        """Stop: ESTOP (unless the device is already safe), wait for its safe status, log, raise."""
        log.event(tick, "host", None, None, message)
        safe_tick = None
        if not already_safe:
            try:
                self.estop()
            except LinkLost:
                pass
        try:
            end = self.clock() + 0.2
            while self.clock() < end and safe_tick is None:
                for m in self.receive(0.01):
                    if isinstance(m, P.Samples):
                        log.sample_rows(m, self.cal)
                        if m.status & P.STATUS_SAFE:
                            safe_tick = m.tick
                    elif isinstance(m, P.Event):
                        log.event(m.tick, "device", int(m.code), m.value, self._event_text(m))
        except LinkLost:
            pass
        self.stats.counters_host = self.rx.counters.as_dict()
        log.flush()
        where = (
            f"; device safe from tick {safe_tick}"
            if safe_tick is not None
            else "; device not heard (its watchdog acts)"
        )
        raise RigFault(message + where)
