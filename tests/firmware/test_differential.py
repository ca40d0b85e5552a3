"""The firmware (C, host build) and the emulator's device (rig.device, Python) driven by the same random host:
both must answer alike, tick by tick (a differential test: two implementations of docs/rig/protocol.md
written apart, each the other's check).

Compared: every SAMPLES frame's tick, valve bits and status, the EVENTs (code, tick, value) and the
COUNTERS. Left out where the two may differ by design (rig/device.py and firmware/src/device.c state it):
the order of an EVENT against the SAMPLES of its tick (the firmware sends an event from the interrupt's
moment, the emulator at the tick's end), an event's value in Pa by up to 1 Pa (rounding), the firmware
version string, and the valve and status bits of a tick in which the safe state was entered: the firmware
reports the bits applied at the tick's start and is safe from the sample or frame on; the emulator trips on
pressure at the tick's end, and reports an ESTOP's safe bits for the tick the ESTOP arrived in. The watchdog is long
(1 s) so that it never trips: its timing is sampled differently on purpose (every row against every tick).
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from rig import protocol as P
from rig.device import EmulatedDevice
from tests.firmware.fwhost import FirmwareDevice

P_TRIP = 300_000
LOW, HIGH = 200, 360  # actuator counts: 119 kPa, 315 kPa (above the trip)

action = st.one_of(
    st.tuples(st.just("valves"), st.integers(-3, 20), st.integers(0, 3)),
    st.tuples(st.just("msg"), st.sampled_from(["arm", "estop", "ping", "counters", "heartbeat"])),
    st.tuples(st.just("tick"), st.sampled_from([LOW, LOW, LOW, HIGH]), st.integers(1, 3)),
)


class Side:
    def __init__(self, dev):
        self.dev = dev
        self.tx = P.Sender()
        self.rx = P.Receiver("device")
        self.out: list[P.Message] = []
        self.tick_index = 0

    def send(self, msg):
        self.dev.feed(self.tx.encode(msg))
        self.collect()

    def collect(self):
        for _, m in self.rx.feed(self.dev.read()):
            self.out.append(m)
            if isinstance(m, P.Samples):
                self.tick_index = m.tick + 1


def run(dev, actions) -> Side:
    s = Side(dev)
    s.collect()
    s.send(P.Hello(watchdog_ms=1000, p_trip_Pa=P_TRIP))
    for a in actions:
        if a[0] == "valves":
            s.send(P.Valves(max(0, s.tick_index + a[1]), a[2]))
        elif a[0] == "msg":
            s.send(
                {
                    "arm": P.Arm(),
                    "estop": P.Estop(),
                    "ping": P.Ping(1234),
                    "counters": P.CountersReq(),
                    "heartbeat": P.Heartbeat(),
                }[a[1]]
            )
        else:
            for _ in range(a[2]):
                s.dev.tick([(512, a[1], 512)] * 5)
                s.collect()
    s.send(P.CountersReq())
    return s


SAFE_ENTRIES = (P.EventCode.OVERPRESSURE, P.EventCode.ESTOP, P.EventCode.WATCHDOG)


def summary(side: Side):
    safe = {m.tick for m in side.out if isinstance(m, P.Event) and m.code in SAFE_ENTRIES}
    samples = [
        (m.tick, m.counts) + ((None, None) if m.tick in safe else (m.valves, m.status))
        for m in side.out
        if isinstance(m, P.Samples)
    ]
    events = sorted((m.code, m.tick, m.value) for m in side.out if isinstance(m, P.Event))
    others = [
        (type(m).__name__, m.nonce) if isinstance(m, P.Pong) else m
        for m in side.out
        if isinstance(m, (P.Counters, P.Pong))
    ]
    return samples, events, others


@settings(max_examples=60)
@given(st.lists(action, max_size=30))
def test_firmware_and_emulator_answer_alike(actions):
    fw, emu = run(FirmwareDevice(), actions), run(EmulatedDevice(), actions)
    f, e = summary(fw), summary(emu)
    assert f[0] == e[0], "SAMPLES differ"
    # values in Pa within 1 Pa: the firmware rounds the exact scale, the emulator truncates float32 gain * counts
    assert [x[:2] for x in f[1]] == [x[:2] for x in e[1]], "EVENTs differ"
    assert all(abs(a[2] - b[2]) <= 1 for a, b in zip(f[1], e[1])), "EVENT values differ"
    assert f[2] == e[2], "COUNTERS or PONGs differ"
