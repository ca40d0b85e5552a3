"""The device's logic (docs/rig/protocol.md) in Python, behind a byte interface: the emulator's device.

The same interface wraps the firmware's host build in the conformance tests (``tests/rig/conformance.py``),
so both implementations answer the same cases. The interface, all an implementation needs:

``feed(data: bytes) -> None``
    bytes from the host, any split (frames are handled as they complete, at the current device time);
``tick(counts) -> None``
    end the running tick with its ``samples_per_tick`` rows of raw ADC counts ``(ch0, ch1, ch2)``, taken with
    ``valves`` applied, emit its SAMPLES frame, and start the next tick (watchdog, queued command);
``read() -> bytes``
    every byte the device has sent since the last call;
``valves -> int``
    the valve bits applied during the running tick (bit0 HP, bit1 LP).

Device time: tick ``k`` starts at ``k * tick_us`` (us since power-up, wrapping u32 on the wire); frames
fed between two ticks arrive at the start of the running tick. Sample ``i`` of a tick is taken at
``tick start + i * dt_us`` with ``dt_us = tick_us // samples_per_tick``.

Decisions the spec leaves open (the firmware makes the same):

- Without a queued command for a tick the valves keep their bits (a real driver latches them).
- A second VALVES for a tick already queued replaces the first (the host may resend).
- HELLO disarms: the device answers HELLO_ACK in the safe state (a new tick or limit must not apply to
  a running experiment), without an event; the counters are kept since power-up.
- The watchdog runs only while armed: a safe, unarmed device has nothing to stop. EVENT 1 is sent when it
  trips (once), at the first tick start at least ``watchdog_ms`` after the last valid host frame.
- The overpressure trip checks every actuator sample against ``p_trip_Pa`` as the tick ends; the safe
  bits apply from the next tick start (the firmware's ADC interrupt may act sooner).
- Trip status bits (overpressure, watchdog, estop) stay set until ARM clears them.
"""

from __future__ import annotations

from collections.abc import Sequence

from rig import protocol as P

FW_VERSION = "hea-emu 1.0"
#: the paper's bench (docs/rig/protocol.md): 0-10 bar 0.5-4.5 V transducers and a +-10 N load cell, 10 bit
PAPER_CHANNELS = (
    P.Channel(P.ChannelId.SUPPLY_PA, 5e6 / (4 * 1023), -125000.0),
    P.Channel(P.ChannelId.ACTUATOR_PA, 5e6 / (4 * 1023), -125000.0),
    P.Channel(P.ChannelId.LOAD_N, 20 / 1023, -10.0),
)
QUEUE_DEPTH = 16
U32 = 1 << 32


def _f32(x: float) -> float:
    import struct

    return struct.unpack("<f", struct.pack("<f", x))[0]


class EmulatedDevice:
    """The device's protocol, scheduler and safety (module docstring), with its state explicit.

    Parameters
    ----------
    channels : the channel calibrations it reports (float32 as on the wire) and uses for the trip.
    fw_version : reported in HELLO_ACK.
    """

    def __init__(self, channels: Sequence[P.Channel] = PAPER_CHANNELS, fw_version: str = FW_VERSION):
        self.channels = tuple(P.Channel(c.ch_id, _f32(c.gain), _f32(c.offset)) for c in channels)
        self.fw_version = fw_version
        self.config = P.Hello()
        self.rx = P.Receiver("host")
        self.tx = P.Sender()
        self.out = bytearray()
        self.tick_index = 0
        self.tick_start_us = 0
        self.queue: dict[int, int] = {}
        self.armed = False
        self.status = P.STATUS_SAFE
        self.valves = self.config.safe_bits
        self.last_host_us = 0
        self.last_actuator_Pa = 0.0
        self.late = self.ignored = self.overruns = 0
        self._event(P.EventCode.POWER_UP, 0)

    # -- the byte interface ------------------------------------------------------------------------------
    def feed(self, data: bytes) -> None:
        for _, msg in self.rx.feed(bytes(data)):
            self.last_host_us = self.tick_start_us
            self._handle(msg)

    def read(self) -> bytes:
        out = bytes(self.out)
        self.out.clear()
        return out

    def tick(self, counts: Sequence[Sequence[int]]) -> None:
        cfg = self.config
        rows = tuple((int(a), int(b), int(c)) for a, b, c in counts)
        gain, offset = self._cal(P.ChannelId.ACTUATOR_PA)
        trip_at = None
        for r in rows:
            p = gain * r[1] + offset
            self.last_actuator_Pa = p
            if trip_at is None and p > cfg.p_trip_Pa:
                trip_at = p
        dt_us = cfg.tick_us // cfg.samples_per_tick
        self._send(
            P.Samples(self.tick_index % U32, self.tick_start_us % U32, dt_us, self.valves, self.status & 0xFF, rows)
        )
        if trip_at is not None and (self.armed or not self.status & P.STATUS_OVERPRESSURE):
            self._safe(P.STATUS_OVERPRESSURE, P.EventCode.OVERPRESSURE, int(min(trip_at, 2**31 - 1)))
        self.tick_index += 1
        self.tick_start_us += cfg.tick_us
        if self.armed and self.tick_start_us - self.last_host_us >= cfg.watchdog_ms * 1000:
            self._safe(P.STATUS_WATCHDOG, P.EventCode.WATCHDOG, self.tick_start_us - self.last_host_us)
        if self.armed:
            bits = self.queue.pop(self.tick_index, None)
            if bits is not None:
                self.valves = bits
        for k in [k for k in self.queue if k <= self.tick_index]:
            del self.queue[k]

    def overrun(self) -> None:
        """A tick's work ran past the tick (the emulator's real-time loop reports it)."""
        self.overruns += 1

    # -- internals ---------------------------------------------------------------------------------------
    def _cal(self, ch_id: int) -> tuple[float, float]:
        for c in self.channels:
            if c.ch_id == ch_id:
                return c.gain, c.offset
        return 1.0, 0.0

    def _send(self, msg: P.Message) -> None:
        self.out += self.tx.encode(msg)

    def _event(self, code: int, value: int) -> None:
        self._send(P.Event(int(code), self.tick_index % U32, int(value)))

    def _safe(self, flag: int, code: int | None, value: int = 0) -> None:
        self.armed = False
        self.queue.clear()
        self.valves = self.config.safe_bits
        self.status = (self.status | P.STATUS_SAFE | flag) & ~P.STATUS_ARMED
        if code is not None:
            self._event(code, value)

    def _handle(self, msg: P.Message) -> None:
        if isinstance(msg, P.Hello):
            try:
                cfg = msg.validate()
            except Exception:
                cfg = None
            if cfg is None:
                return  # out of the spec's ranges: not configured (the host sees no HELLO_ACK)
            self.config = cfg
            self.tx.reset()
            self._safe(0, None)
            self._send(
                P.HelloAck(
                    P.VERSION,
                    self.fw_version,
                    cfg.tick_us,
                    cfg.watchdog_ms,
                    cfg.p_trip_Pa,
                    cfg.safe_bits,
                    cfg.samples_per_tick,
                    self.channels,
                )
            )
        elif isinstance(msg, P.Valves):
            if not self.armed:
                self.ignored += 1
            elif msg.tick <= self.tick_index:
                self.late += 1
                self._event(P.EventCode.LATE, msg.tick if msg.tick < 2**31 else -1)
            elif msg.tick not in self.queue and len(self.queue) >= QUEUE_DEPTH:
                self._event(P.EventCode.QUEUE_FULL, msg.tick if msg.tick < 2**31 else -1)
            else:
                self.queue[msg.tick] = msg.bits & (P.HP | P.LP)
        elif isinstance(msg, P.Estop):
            self._safe(P.STATUS_ESTOP, P.EventCode.ESTOP)
        elif isinstance(msg, P.Arm):
            if self.last_actuator_Pa > self.config.p_trip_Pa:
                self._event(P.EventCode.ARM_REFUSED, int(min(self.last_actuator_Pa, 2**31 - 1)))
            else:
                self.armed = True
                self.status = P.STATUS_ARMED
                self._event(P.EventCode.ARMED, 0)
        elif isinstance(msg, P.Ping):
            self._send(P.Pong(msg.nonce, self.tick_start_us % U32))
        elif isinstance(msg, P.CountersReq):
            c = self.rx.counters
            self._send(P.Counters(c.crc, c.malformed, c.lost, c.out_of_order, self.late, self.ignored, self.overruns))
