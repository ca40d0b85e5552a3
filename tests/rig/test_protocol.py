"""The device protocol (docs/rig/protocol.md): frames worked by hand, round trips, every receiver check, and
hypothesis fuzzing (random bytes never crash the parser and never yield a frame that was not sent)."""

from __future__ import annotations

import struct
import zlib

import pytest
from cobs import cobs
from hypothesis import given, settings
from hypothesis import strategies as st

from hea_core.errors import ParameterError
from rig import protocol as P

CHANNELS = (
    P.Channel(0, 5e6 / (4 * 1023), -125000.0),
    P.Channel(1, 5e6 / (4 * 1023), -125000.0),
    P.Channel(2, 20 / 1023, -10.0),
)


def _f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


MESSAGES = [
    P.Hello(),
    P.Hello(tick_us=1000, watchdog_ms=20, p_trip_Pa=350_000, safe_bits=0, samples_per_tick=1),
    P.Heartbeat(),
    P.Valves(tick=123456, bits=P.HP),
    P.Estop(),
    P.Arm(),
    P.Ping(nonce=0xDEADBEEF),
    P.CountersReq(),
    P.HelloAck(
        fw_version="hea-rig 1.0.0",
        channels=tuple(P.Channel(c.ch_id, _f32(c.gain), _f32(c.offset)) for c in CHANNELS),
    ),
    P.Samples(tick=7, t_us=4_294_967_000, dt_us=1000, valves=P.LP, status=P.STATUS_SAFE, counts=((1, 2, 3),) * 5),
    P.Samples(tick=0, t_us=0, dt_us=0, valves=0, status=0, counts=()),
    P.Event(code=P.EventCode.OVERPRESSURE, tick=99, value=-5),
    P.Pong(nonce=1, t_us=2),
    P.Counters(1, 2, 3, 4, 5, 6, 7),
]


def test_a_heartbeat_frame_worked_by_hand():
    """HEARTBEAT, seq 0x0102: header 01 02 02 01 00 00, CRC-32 of those six bytes, COBS, delimiter."""
    body = bytes([1, 2, 2, 1, 0, 0])
    raw = body + struct.pack("<I", zlib.crc32(body))
    assert P.frame_bytes(P.Heartbeat(), 0x0102) == raw
    # COBS by hand: the zeros at positions 4 and 5 split the frame into runs of 4, 0 and the 4 CRC bytes
    crc = raw[6:]
    assert 0 not in crc  # this CRC happens to hold no zero byte, so the last run is the whole CRC
    assert P.encode(P.Heartbeat(), 0x0102) == bytes([5, 1, 2, 2, 1, 1, 5]) + crc + b"\0"


def test_crc_is_iso_hdlc():
    """CRC-32/ISO-HDLC check value: crc('123456789') = 0xCBF43926."""
    assert zlib.crc32(b"123456789") == 0xCBF43926


@pytest.mark.parametrize("msg", MESSAGES, ids=lambda m: type(m).__name__)
def test_round_trip(msg):
    seq, back = P.decode(P.encode(msg, 65535)[:-1])
    assert seq == 65535 and back == msg


def test_payload_lengths_of_the_spec():
    assert len(P.Hello().pack()) == 10
    assert len(P.Valves(1, 1).pack()) == 5
    assert len(P.HelloAck(channels=CHANNELS).pack()) == 1 + 16 + 2 + 2 + 4 + 1 + 1 + 1 + 3 * 9
    assert len(P.Samples(0, 0, 0, 0, 0, ((0, 0, 0),) * 5).pack()) == 13 + 30
    assert len(P.Event(1, 2, 3).pack()) == 9
    assert len(P.Counters().pack()) == 28


def _raw(typ, payload, seq=0, ver=1, n=None):
    body = struct.pack("<BBHH", ver, typ, seq, len(payload) if n is None else n) + payload
    return cobs.encode(body + struct.pack("<I", zlib.crc32(body))) + b"\0"


def test_each_failing_check_goes_to_its_counter_and_no_frame_is_used():
    rx = P.Receiver("host")
    good = P.encode(P.Heartbeat(), 0)
    bad_crc = bytearray(cobs.decode(good[:-1]))
    bad_crc[-1] ^= 0x40
    cases = [
        (b"\x05\x01\x02", "malformed"),  # COBS run longer than the data
        (cobs.encode(b"\x01\x02\x00\x00\x00") + b"\0", "malformed"),  # < 10 bytes
        (cobs.encode(bytes(bad_crc)) + b"\0", "crc"),
        (_raw(0x02, b"", ver=2), "malformed"),
        (_raw(0x7F, b""), "malformed"),  # unknown type
        (_raw(0x81, b""), "malformed"),  # a device type sent to the device
        (_raw(0x03, b"\x00" * 4), "malformed"),  # VALVES needs 5 bytes
        (_raw(0x02, b"", n=3), "malformed"),  # len field disagrees with the bytes
    ]
    for wire, kind in cases:
        before = rx.counters.as_dict()
        assert rx.feed(wire[:-1] + b"\0") == []
        after = rx.counters.as_dict()
        changed = {k for k in after if after[k] != before[k]}
        assert changed == {kind}, (wire, kind, changed)
    assert rx.feed(good) == [(0, P.Heartbeat())]


def test_sequence_lost_and_out_of_order():
    tx = [P.encode(P.Ping(i), i) for i in range(10)]
    rx = P.Receiver("host")
    got = rx.feed(tx[0] + tx[1] + tx[4] + tx[2] + tx[5])
    assert [s for s, _ in got] == [0, 1, 4, 5]  # 2 arrived late: dropped
    assert rx.counters.lost == 2 and rx.counters.out_of_order == 1
    assert rx.expected == 6


def test_sequence_wraps():
    rx = P.Receiver("host")
    rx.expected = 65534
    got = rx.feed(b"".join(P.encode(P.Heartbeat(), s) for s in (65534, 65535, 0, 1)))
    assert [s for s, _ in got] == [65534, 65535, 0, 1] and rx.counters.lost == 0
    # 32767 ahead is a loss, 32768 ahead is an older frame
    rx2 = P.Receiver("host")
    assert rx2.feed(P.encode(P.Heartbeat(), 32767)) and rx2.counters.lost == 32767
    rx3 = P.Receiver("host")
    assert rx3.feed(P.encode(P.Heartbeat(), 32768)) == [] and rx3.counters.out_of_order == 1


def test_hello_resynchronises_without_counting():
    rx = P.Receiver("host")
    rx.expected = 40000
    assert rx.feed(P.encode(P.Hello(), 0)) == [(0, P.Hello())]
    assert rx.counters.lost == 0 and rx.counters.out_of_order == 0 and rx.expected == 1


def test_sender_counts_and_wraps():
    tx = P.Sender()
    tx.seq = 65535
    a, b = tx.encode(P.Heartbeat()), tx.encode(P.Heartbeat())
    assert P.decode(a[:-1])[0] == 65535 and P.decode(b[:-1])[0] == 0


def test_idle_delimiters_and_split_reads():
    rx = P.Receiver("device")
    wire = P.encode(P.Pong(5, 6), 0) + b"\0\0" + P.encode(P.Pong(7, 8), 1)
    got = []
    for i in range(len(wire)):
        got += rx.feed(wire[i : i + 1])
    assert [m for _, m in got] == [P.Pong(5, 6), P.Pong(7, 8)]
    assert rx.counters.malformed == 0


def test_a_long_run_without_delimiter_is_one_malformed_frame_and_memory_stays_bounded():
    rx = P.Receiver("host")
    for _ in range(100):
        rx.feed(b"\x01" * 1000)
    assert len(rx._buf) <= P.MAX_WIRE
    assert rx.feed(b"\0" + P.encode(P.Heartbeat(), 0)) == [(0, P.Heartbeat())]
    assert rx.counters.malformed == 1


def test_the_longest_frame_fits_max_wire():
    n = (P.MAX_PAYLOAD - 13) // 6
    msg = P.Samples(0, 0, 0, 0, 0, ((0xFFFF, 1, 2),) * n)
    assert len(P.encode(msg, 0)) - 1 <= P.MAX_WIRE


def test_bad_values_are_refused_when_encoding():
    with pytest.raises(ParameterError, match="seq"):
        P.encode(P.Heartbeat(), 70000)
    with pytest.raises(ParameterError, match="Valves"):
        P.encode(P.Valves(tick=-1, bits=0), 0)
    with pytest.raises(ParameterError, match="tick_us"):
        P.Hello(tick_us=500).validate()
    with pytest.raises(ParameterError, match="samples_per_tick"):
        P.Hello(samples_per_tick=40).validate()
    with pytest.raises(ParameterError, match="fw_version"):
        P.encode(P.HelloAck(fw_version="x" * 17), 0)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_random_bytes_never_crash_the_parser(data):
    for sender in ("host", "device"):
        rx = P.Receiver(sender)
        for _, msg in rx.feed(data):
            assert type(msg).TYPE in rx.types
        c = rx.counters
        assert c.frames + c.crc + c.malformed + c.out_of_order <= data.count(0) + 1


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.sampled_from(MESSAGES), min_size=1, max_size=8),
    st.lists(st.tuples(st.integers(0, 10_000), st.integers(0, 255)), max_size=4),
)
def test_corruption_is_detected_and_clean_frames_survive(msgs, flips):
    """Flipped bytes anywhere in a stream of valid frames: every frame the receiver hands on is one that
    was sent, unchanged (CRC-32 catches every error burst up to 32 bits; a flip may split or merge frames)."""
    tx = P.Sender()
    wire = bytearray(b"".join(tx.encode(m) for m in msgs))
    for pos, x in flips:
        wire[pos % len(wire)] ^= x or 1
    rx = P.Receiver("host")
    rx2 = P.Receiver("device")
    sent = {(i, m) for i, m in enumerate(msgs)}
    got = rx.feed(bytes(wire)) + rx2.feed(bytes(wire))
    for s, m in got:
        assert (s, m) in sent
    if not flips:
        assert len(got) == len(msgs)
