"""Protocol and safety cases every device implementation must pass (docs/rig/protocol.md, rig.device).

An implementation is a factory in :data:`IMPLEMENTATIONS` returning an object with the byte interface of
:mod:`rig.device`: ``feed(bytes)``, ``tick(counts)`` (the ending tick's ``samples_per_tick`` rows of
(ch0, ch1, ch2) counts), ``read() -> bytes`` and the property ``valves``. The firmware's host build is
added here as a second factory (a ctypes wrapper with the same four members); ``test_conformance.py``
runs every case on every implementation.

Each case is a function ``case_<name>(h: Harness)`` that asserts; the harness plays the host.
"""

from __future__ import annotations

from rig import protocol as P
from rig.device import PAPER_CHANNELS, EmulatedDevice
from tests.firmware.fwhost import FirmwareDevice

#: "firmware": the C sources of firmware/ built for the host (tests/firmware/fwhost.py)
IMPLEMENTATIONS = {"python": EmulatedDevice, "firmware": FirmwareDevice}

GAIN, OFFSET = PAPER_CHANNELS[1].gain, PAPER_CHANNELS[1].offset


def counts_for(p_Pa: float) -> int:
    """ADC counts of the actuator channel for a pressure (the paper's transducer)."""
    return max(0, min(1023, round((p_Pa - OFFSET) / GAIN)))


class Harness:
    """The host side of a case: sends frames, runs ticks at a given actuator pressure, collects frames."""

    def __init__(self, factory):
        self.dev = factory()
        self.tx = P.Sender()
        self.rx = P.Receiver("device")
        self.frames: list[P.Message] = []
        self.spt = 5
        self.collect()

    def send(self, *msgs: P.Message) -> None:
        self.dev.feed(b"".join(self.tx.encode(m) for m in msgs))

    def send_raw(self, data: bytes) -> None:
        self.dev.feed(data)

    def collect(self) -> list[P.Message]:
        new = [m for _, m in self.rx.feed(self.dev.read())]
        self.frames += new
        return new

    def tick(self, n: int = 1, p_Pa: float = 0.0, heartbeat: bool = False) -> list[P.Message]:
        row = (512, counts_for(p_Pa), 512)
        out = []
        for _ in range(n):
            if heartbeat:
                self.send(P.Heartbeat())
            self.dev.tick([row] * self.spt)
            out += self.collect()
        return out

    def hello(self, **kw) -> P.HelloAck:
        self.tx.reset()
        cfg = P.Hello(**kw)
        self.spt = cfg.samples_per_tick
        self.send(cfg)
        acks = [m for m in self.collect() if isinstance(m, P.HelloAck)]
        assert len(acks) == 1, self.frames
        return acks[0]

    def arm(self) -> None:
        self.send(P.Arm())
        assert any(isinstance(m, P.Event) and m.code == P.EventCode.ARMED for m in self.collect())

    def samples(self, msgs=None) -> list[P.Samples]:
        return [m for m in (self.frames if msgs is None else msgs) if isinstance(m, P.Samples)]

    def events(self, msgs=None, code=None) -> list[P.Event]:
        return [m for m in (self.frames if msgs is None else msgs) if isinstance(m, P.Event) and code in (None, m.code)]

    def last_tick(self) -> int:
        return self.samples()[-1].tick


def case_power_up_is_safe_and_announced(h: Harness):
    assert [e.code for e in h.events()] == [P.EventCode.POWER_UP]
    s = h.tick()
    assert h.samples(s)[0].status & P.STATUS_SAFE and not h.samples(s)[0].status & P.STATUS_ARMED
    assert h.samples(s)[0].valves == P.LP  # HP closed, LP open: the tube vents


def case_hello_ack_reports_the_configuration_and_channels(h: Harness):
    ack = h.hello(tick_us=2000, watchdog_ms=30, p_trip_Pa=350_000, safe_bits=0, samples_per_tick=2)
    assert (ack.proto, ack.tick_us, ack.watchdog_ms, ack.p_trip_Pa, ack.safe_bits, ack.samples_per_tick) == (
        1,
        2000,
        30,
        350_000,
        0,
        2,
    )
    assert [c.ch_id for c in ack.channels] == [0, 1, 2] and ack.fw_version
    s = h.samples(h.tick())[0]
    assert len(s.counts) == 2 and s.dt_us == 1000 and s.valves == 0


def case_one_samples_frame_per_tick_with_device_time(h: Harness):
    h.hello()
    s = h.samples(h.tick(4))
    assert [x.tick for x in s] == [s[0].tick + i for i in range(4)]
    assert [x.t_us - s[0].t_us for x in s] == [0, 5000, 10000, 15000]
    assert all(len(x.counts) == 5 and x.dt_us == 1000 for x in s)


def case_valves_apply_at_their_tick(h: Harness):
    h.hello()
    h.arm()
    h.tick()
    k = h.last_tick()
    h.send(P.Valves(k + 2, P.HP), P.Valves(k + 3, 0))
    s = h.samples(h.tick(3, heartbeat=True))
    assert [(x.tick - k, x.valves) for x in s] == [(1, P.LP), (2, P.HP), (3, 0)]


def case_late_commands_are_rejected_and_counted(h: Harness):
    h.hello()
    h.arm()
    h.tick()
    k = h.last_tick()
    h.send(P.Valves(k + 1, P.HP))  # the tick now running: late
    h.send(P.Valves(k, P.HP))
    late = h.events(h.collect(), P.EventCode.LATE)
    assert [e.value for e in late] == [k + 1, k]
    assert all(x.valves != P.HP for x in h.samples(h.tick(2, heartbeat=True)))
    h.send(P.CountersReq())
    c = [m for m in h.collect() if isinstance(m, P.Counters)][-1]
    assert c.late == 2


def case_queue_full_at_16(h: Harness):
    h.hello()
    h.arm()
    h.tick()
    k = h.last_tick()
    h.send(*(P.Valves(k + 2 + i, P.HP) for i in range(17)))
    full = h.events(h.collect(), P.EventCode.QUEUE_FULL)
    assert [e.value for e in full] == [k + 18]


def case_watchdog_trips_within_its_time_plus_one_tick(h: Harness):
    h.hello(watchdog_ms=50)
    h.arm()
    h.tick()
    k = h.last_tick()
    h.send(*(P.Valves(k + 2 + i, P.HP) for i in range(15)))  # then silence
    msgs = h.tick(12)
    wd = h.events(msgs, P.EventCode.WATCHDOG)
    assert len(wd) == 1
    # the last host frame arrived at tick k+1's start; 50 ms = 10 ticks later, at tick k+11's start, it trips
    assert wd[0].tick == k + 1 + 10
    after = [x for x in h.samples(msgs) if x.tick > wd[0].tick]
    assert after and all(x.valves == P.LP and x.status & P.STATUS_WATCHDOG for x in after)


def case_heartbeats_keep_the_watchdog_quiet(h: Harness):
    h.hello(watchdog_ms=20)
    h.arm()
    msgs = h.tick(40, heartbeat=True)
    assert h.events(msgs, P.EventCode.WATCHDOG) == []
    assert h.samples(msgs)[-1].status & P.STATUS_ARMED


def case_overpressure_trips_on_the_actuator_reading(h: Harness):
    h.hello(p_trip_Pa=300_000)
    h.arm()
    h.tick(heartbeat=True)
    k = h.last_tick()
    h.send(P.Valves(k + 2, P.HP))
    h.tick(2, p_Pa=200_000, heartbeat=True)
    # 2.5 % above the limit (the ADC's 1.2 kPa steps allow it): a trip 5 % late would miss it
    msgs = h.tick(1, p_Pa=308_000, heartbeat=True) + h.tick(2, p_Pa=308_000, heartbeat=True)
    ev = h.events(msgs, P.EventCode.OVERPRESSURE)
    assert len(ev) == 1 and 300_000 < ev[0].value < 310_000
    s = h.samples(msgs)
    assert s[0].valves == P.HP and all(x.valves == P.LP and x.status & P.STATUS_OVERPRESSURE for x in s[1:])
    # arming is refused while the reading is above the limit
    h.send(P.Arm())
    assert h.events(h.collect(), P.EventCode.ARM_REFUSED)
    h.tick(p_Pa=100_000)
    h.arm()


def case_estop_and_ignored_commands(h: Harness):
    h.hello()
    h.arm()
    h.tick(heartbeat=True)
    h.send(P.Estop())
    assert h.events(h.collect(), P.EventCode.ESTOP)
    k = h.last_tick()
    h.send(P.Valves(k + 2, P.HP))
    s = h.samples(h.tick(3, heartbeat=True))
    assert all(x.valves == P.LP and x.status & P.STATUS_ESTOP for x in s)
    h.send(P.CountersReq())
    c = [m for m in h.collect() if isinstance(m, P.Counters)][-1]
    assert c.ignored == 1


def case_ping_pong(h: Harness):
    h.send(P.Ping(0xABCDEF01))
    assert [m.nonce for m in h.collect() if isinstance(m, P.Pong)] == [0xABCDEF01]


def case_bad_frames_are_counted_and_never_used(h: Harness):
    h.hello()
    h.arm()
    h.tick(heartbeat=True)
    k = h.last_tick()
    good = bytearray(h.tx.encode(P.Valves(k + 2, P.HP)))
    good[3] ^= 0x10  # corrupt: crc (or malformed if it hit a COBS code byte)
    h.send_raw(bytes(good) + b"\x07\x01\x02\x00" + b"\xff" * 300 + b"\x00")
    h.tx.seq = (h.tx.seq + 3) % P.SEQ_MOD  # three frames lost
    h.send(P.CountersReq())
    c = [m for m in h.collect() if isinstance(m, P.Counters)][-1]
    assert c.crc + c.malformed == 3 and c.lost == 4
    assert all(x.valves != P.HP for x in h.samples(h.tick(3, heartbeat=True)))


def case_sequence_numbers_count_from_hello(h: Harness):
    h.tick(3)
    h.hello()
    rx = P.Receiver("device")
    h.send(P.Ping(1))
    raw = h.dev.read()
    seqs = [s for s, _ in rx.feed(raw)]
    assert seqs == [1]  # HELLO_ACK was 0


CASES = {name[5:]: fn for name, fn in dict(globals()).items() if name.startswith("case_")}
