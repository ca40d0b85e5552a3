"""The firmware core on its host build, beyond the shared conformance cases (tests/rig/conformance.py):
what the simulated clock can see exactly (edge times, the overpressure trip inside a tick, the watchdog's
delay), the receiver under random corruption, and the device's own limits (transmit queue, sequence wrap).

Time here is the host build's simulated clock (firmware/src/hal_host.c): interrupts run at their scheduled
microsecond, so the timing asserted is the logic's, not this machine's speed (perf/bench_firmware.py
measures that)."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from rig import protocol as P
from tests.firmware.fwhost import FirmwareDevice

TICK = 5000


class Host:
    def __init__(self, **hello):
        self.dev = FirmwareDevice()
        self.tx = P.Sender()
        self.rx = P.Receiver("device")
        self.frames = []
        self.collect()
        self.send(P.Hello(**hello))

    def send(self, *msgs):
        self.dev.feed(b"".join(self.tx.encode(m) for m in msgs))

    def collect(self):
        new = [m for _, m in self.rx.feed(self.dev.read())]
        self.frames += new
        return new

    def of(self, cls, msgs=None):
        return [m for m in (self.frames if msgs is None else msgs) if isinstance(m, cls)]

    def events(self, code, msgs=None):
        return [e for e in self.of(P.Event, msgs) if e.code == code]

    def arm(self):
        self.send(P.Arm())
        assert self.events(P.EventCode.ARMED, self.collect())


def test_valve_edges_fall_on_their_tick_boundaries():
    h = Host()
    h.arm()
    t0 = h.dev.now_us  # tick k (the one running) started here
    k = h.dev.tick_index
    pattern = [P.HP, P.LP, 0, P.HP | P.LP, P.HP, 0]
    h.dev.edges()
    for i, bits in enumerate(pattern):
        h.send(P.Valves(k + 2 + i, bits))
    for _ in range(len(pattern) + 2):
        h.dev.advance_us(TICK)
        h.send(P.Heartbeat())
    edges = h.dev.edges()
    # the LP bits of the safe state are on until tick k+2 takes HP only, then one edge a tick
    assert [(t // 1000 - t0, b) for t, _, b in edges] == [((2 + i) * TICK, b) for i, b in enumerate(pattern)]
    assert all(t == s for t, s, _ in edges)  # written by the tick interrupt at its boundary
    samples = {s.tick: s.valves for s in h.of(P.Samples, h.collect())}
    assert [samples[k + 2 + i] for i in range(len(pattern))] == pattern


def test_overpressure_acts_at_the_sample_not_the_tick():
    h = Host(p_trip_Pa=300_000)
    h.arm()
    k = h.dev.tick_index
    h.send(P.Valves(k + 2, P.HP))
    h.dev.advance_us(2 * TICK)
    h.send(P.Heartbeat())
    h.dev.edges()
    # the spec's transducer, p = (c/1023*5 V - 0.5 V)/4 V * 1 MPa: count 347 reads 298 998 Pa, 348 300 220 Pa
    assert (347 / 1023 * 5 - 0.5) / 4 * 1e6 <= 300_000 < (348 / 1023 * 5 - 0.5) / 4 * 1e6
    t_tick = h.dev.now_us
    h.dev.queue_rows([(512, 347, 512)] * 3 + [(512, 348, 512)] * 2)
    h.dev.advance_us(TICK)
    (edge,) = h.dev.edges()
    assert edge[0] // 1000 == t_tick + 3 * 1000 and edge[2] == P.LP and edge[1] == 0
    (ev,) = h.events(P.EventCode.OVERPRESSURE, h.collect())
    assert ev.value == round(348 * 1250000 / 1023) - 125000 == 300_220


def test_watchdog_trips_after_its_time_within_one_sample():
    h = Host(watchdog_ms=20)
    h.arm()
    h.send(P.Valves(h.dev.tick_index + 1, P.HP))  # the last frame
    t_last = h.dev.now_us
    h.dev.edges()
    h.dev.advance_us(100_000)
    opened, edge = h.dev.edges()
    assert opened[2] == P.HP and edge[2] == P.LP
    delay_us = edge[0] // 1000 - t_last
    assert 20_000 <= delay_us <= 20_000 + 1000  # the main loop looks at every row (1 ms here)
    (ev,) = h.events(P.EventCode.WATCHDOG, h.collect())
    assert ev.value == delay_us and h.dev.status & P.STATUS_WATCHDOG and h.dev.valves == P.LP


def test_random_corruption_is_counted_and_never_used():
    """2000 frames (VALVES that would open HP, and PINGs), each corrupted, dropped or passed with a fixed
    seed; the device must count every loss and never act on a bad frame (an accepted PING is answered with
    its nonce, so a PONG with a wrong nonce would show a corrupted frame used)."""
    rng = random.Random(19)
    h = Host()
    h.dev.edges()
    sent_ok, corrupt, lost, pings = 0, 0, 0, {}
    for i in range(2000):
        msg = P.Ping(rng.getrandbits(32)) if i % 2 else P.Valves(10**6 + i, P.HP)  # ignored: not armed
        wire = bytearray(h.tx.encode(msg))
        r = rng.random()
        if r < 0.1:  # lost on the way
            lost += 1
            continue
        if r < 0.3:  # one to three bytes hit, the delimiter kept
            for j in rng.sample(range(len(wire) - 1), rng.randint(1, 3)):  # distinct bytes: no hit undoes another
                wire[j] = rng.choice([b for b in range(1, 256) if b != wire[j]])
            corrupt += 1
        else:
            sent_ok += 1
            if isinstance(msg, P.Ping):
                pings[msg.nonce] = True
        h.dev.feed(bytes(wire))
    h.send(P.CountersReq())
    msgs = h.collect()
    (c,) = h.of(P.Counters, msgs)
    pongs = h.of(P.Pong, msgs)
    assert all(p.nonce in pings for p in pongs) and len(pongs) == len(pings)
    assert c.crc + c.malformed == corrupt
    assert c.lost == lost + corrupt and c.out_of_order == 0  # the last frame, COUNTERS_REQ, is good
    assert c.ignored == sent_ok - len(pings)  # the good VALVES, not armed
    assert h.dev.edges() == [] and h.dev.valves == P.LP


@settings(max_examples=60)
@given(st.binary(max_size=2000))
def test_random_bytes_never_act(data):
    h = Host()
    h.arm()
    h.dev.edges()
    h.dev.feed(data)
    h.send(P.Heartbeat())
    h.dev.advance_us(3 * TICK)
    assert h.dev.edges() == [] and h.dev.status & P.STATUS_ARMED
    h.send(P.CountersReq())
    (c,) = h.of(P.Counters, h.collect())
    assert c.late == c.ignored == c.overruns == 0


def test_hello_outside_the_ranges_is_ignored():
    h = Host()
    h.collect()
    for bad in (P.Hello(tick_us=999), P.Hello(samples_per_tick=0), P.Hello(samples_per_tick=38), P.Hello(safe_bits=4)):
        h.send(bad)
    assert h.of(P.HelloAck, h.collect()) == []
    h.dev.advance_us(TICK)
    s = h.of(P.Samples, h.collect())
    assert s and len(s[-1].counts) == 5 and s[-1].dt_us == 1000  # the default configuration still runs


def test_a_full_transmit_queue_drops_frames_that_the_host_then_counts_lost():
    h = Host()
    h.collect()
    h.dev.set_tx_capacity(0)
    h.dev.advance_us(3 * TICK)  # three SAMPLES, none fits
    h.dev.set_tx_capacity(1 << 16)
    h.dev.advance_us(TICK)
    assert len(h.of(P.Samples, h.collect())) == 1 and h.rx.counters.lost == 3


def test_sequence_wrap_loses_nothing():
    h = Host()
    h.arm()
    skipped = 0
    for seq in (30_000, 60_000, 65_534):  # jumps the receiver takes as losses (each under half the range)
        skipped += seq - h.tx.seq
        h.tx.seq = seq
        h.send(P.Heartbeat())
    h.send(P.Heartbeat(), P.Heartbeat(), P.CountersReq())  # 65535, 0, 1
    (c,) = h.of(P.Counters, h.collect())
    assert c.lost == skipped and c.out_of_order == 0
    h.send(P.Ping(5))
    assert [p.nonce for p in h.of(P.Pong, h.collect())] == [5]


def test_a_resent_command_replaces_the_queued_one():
    h = Host()
    h.arm()
    k = h.dev.tick_index
    h.send(P.Valves(k + 5, P.HP), P.Valves(k + 5, P.LP | P.HP), P.Valves(k + 1, P.HP), P.Valves(k + 1, 0))
    assert h.dev.queue_depth == 2
    h.dev.advance_us(6 * TICK)
    h.send(P.Heartbeat())
    got = {s.tick: s.valves for s in h.of(P.Samples, h.collect())}
    assert got[k + 1] == 0 and got[k + 5] == P.LP | P.HP


def test_an_older_frame_is_out_of_order_and_dropped():
    h = Host()
    h.arm()
    k = h.dev.tick_index
    h.send(P.Heartbeat(), P.Heartbeat())
    old = h.tx.seq - 2
    replay = P.encode(P.Valves(k + 2, P.HP), old) + P.encode(P.Ping(7), (old - 30_000) % P.SEQ_MOD)
    h.dev.feed(replay)  # d = (old - expected) mod 65536 >= 32768 for both: older frames
    h.send(P.CountersReq())
    msgs = h.collect()
    (c,) = h.of(P.Counters, msgs)
    assert c.out_of_order == 2 and c.lost == 0 and h.of(P.Pong, msgs) == []
    h.dev.advance_us(3 * TICK)
    assert h.dev.valves == P.LP and h.dev.queue_depth == 0


def test_a_stalled_main_loop_counts_overruns_and_applies_its_command_late():
    h = Host()
    h.arm()
    k = h.dev.tick_index
    h.send(P.Valves(k + 2, P.HP))  # still queued: the main loop moves it to the pins' next bits in tick k+1
    h.dev.stall_us(3 * TICK)  # boundaries k+1, k+2, k+3 pass with only the interrupts running
    assert h.dev.valves == P.LP
    h.dev.advance_us(TICK)  # the main loop runs again: the overdue command goes out at the next boundary
    assert h.dev.valves == P.HP
    h.send(P.CountersReq())
    (c,) = h.of(P.Counters, h.collect())
    assert c.overruns == 2  # the SAMPLES of ticks k and k+1 were replaced before they were sent
    assert sorted(s.tick for s in h.of(P.Samples))[-2:] == [k + 2, k + 3]


def test_every_late_command_of_a_burst_gets_its_event():
    h = Host()
    h.dev.advance_us(25 * TICK)
    h.arm()
    k = h.dev.tick_index
    h.send(*(P.Valves(k - i, P.HP) for i in range(20)))  # one write: 20 late commands
    late = h.events(P.EventCode.LATE, h.collect())
    assert [e.value for e in late] == [k - i for i in range(20)]
