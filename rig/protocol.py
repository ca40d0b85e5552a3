"""The rig's device protocol, version 1 (``docs/rig/protocol.md``): framing, messages and the receiver.

A frame on the wire is ``COBS(ver u8 | type u8 | seq u16 | len u16 | payload[len] | crc u32) 0x00``,
little-endian, with ``crc = CRC-32/ISO-HDLC`` (``zlib.crc32``) over every byte before it and
``len <= 240``. COBS is Cheshire & Baker (1999), "Consistent overhead byte stuffing", IEEE/ACM Trans.
Networking 7(2), through the ``cobs`` package.

The receiver checks, in this order, and never hands on a failing frame:

1. COBS decode error or a decoded size below 10 bytes -> ``malformed``;
2. CRC mismatch -> ``crc``;
3. ``ver != 1``, a type the receiver's peer does not send, or ``len`` not matching the type -> ``malformed``;
4. sequence: ``d = (seq - expected) mod 65536``; ``d == 0`` ok; ``0 < d < 32768`` -> ``lost += d``, the
   frame is used and ``expected = seq + 1``; ``d >= 32768`` (an older frame) -> ``out_of_order``, dropped.

Three points the spec leaves to the implementation, decided here (the firmware does the same):

- A HELLO (host -> device) or HELLO_ACK (device -> host) frame passes the sequence check and sets
  ``expected = seq + 1`` without counting: HELLO resets both counters at connect, so a reconnect must not be
  mistaken for an old frame.
- Bytes between two delimiters that are empty (``00 00``) are idle fill, not a frame, and are not counted.
- A run of more than :data:`MAX_WIRE` bytes without a delimiter cannot be a frame: it is discarded as it
  arrives (bounded memory) and counted once as ``malformed`` at the next delimiter.
"""

from __future__ import annotations

import enum
import struct
import zlib
from dataclasses import dataclass, field, fields
from typing import ClassVar

from cobs import cobs

from hea_core.errors import ParameterError

VERSION = 1
MAX_PAYLOAD = 240
HEADER = struct.Struct("<BBHH")
CRC = struct.Struct("<I")
MIN_FRAME = HEADER.size + CRC.size  # 10 bytes: an empty payload
#: the longest COBS encoding of a frame (one overhead byte per 254 bytes, plus one), without the delimiter
MAX_WIRE = MIN_FRAME + MAX_PAYLOAD + (MIN_FRAME + MAX_PAYLOAD) // 254 + 1
SEQ_MOD = 1 << 16
N_CHANNELS = 3
FW_VERSION_LEN = 16

# valve bits (VALVES.bits, HELLO.safe_bits, SAMPLES.valves)
HP = 0b01
LP = 0b10

# SAMPLES.status bits
STATUS_SAFE = 0b00001
STATUS_ARMED = 0b00010
STATUS_OVERPRESSURE = 0b00100
STATUS_WATCHDOG = 0b01000
STATUS_ESTOP = 0b10000


class EventCode(enum.IntEnum):
    """EVENT codes (device -> host)."""

    WATCHDOG = 1
    OVERPRESSURE = 2
    ESTOP = 3
    LATE = 4
    QUEUE_FULL = 5
    ARMED = 6
    POWER_UP = 7
    ARM_REFUSED = 8


class ChannelId(enum.IntEnum):
    """Analog channels: SI value = gain * counts + offset."""

    SUPPLY_PA = 0
    ACTUATOR_PA = 1
    LOAD_N = 2


def _check_uint(name: str, value: int, bits: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < (1 << bits):
        raise ParameterError(name, value, f"an integer in 0..{(1 << bits) - 1} (u{bits})")


@dataclass(frozen=True)
class Message:
    """A message: ``TYPE`` and a fixed layout ``LAYOUT`` (struct format over the dataclass fields in order)."""

    TYPE: ClassVar[int]
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<")

    def pack(self) -> bytes:
        return self.LAYOUT.pack(*(getattr(self, f.name) for f in fields(self)))

    @classmethod
    def unpack(cls, payload: bytes) -> Message | None:
        """The message from its payload, or None when the length does not match the type."""
        if len(payload) != cls.LAYOUT.size:
            return None
        return cls(*cls.LAYOUT.unpack(payload))


# -- host -> device -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Hello(Message):
    """Configure the device and reset both sequence counters. ``p_trip_Pa``: actuator overpressure limit
    (gauge, Pa); ``safe_bits``: valve bits of the safe state; sample rate ``samples_per_tick / tick``."""

    TYPE: ClassVar[int] = 0x01
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<HHIBB")
    tick_us: int = 5000
    watchdog_ms: int = 50
    p_trip_Pa: int = 400_000
    safe_bits: int = LP
    samples_per_tick: int = 5

    def validate(self) -> Hello:
        """The ranges the spec allows (raises ParameterError naming the field)."""
        if not 1000 <= self.tick_us <= 10000:
            raise ParameterError("tick_us", self.tick_us, "1000..10000 us")
        _check_uint("watchdog_ms", self.watchdog_ms, 16)
        if self.watchdog_ms < 1:
            raise ParameterError("watchdog_ms", self.watchdog_ms, ">= 1 ms")
        _check_uint("p_trip_Pa", self.p_trip_Pa, 32)
        _check_uint("safe_bits", self.safe_bits, 2)
        _check_uint("samples_per_tick", self.samples_per_tick, 8)
        if self.samples_per_tick < 1 or 13 + 6 * self.samples_per_tick > MAX_PAYLOAD:
            raise ParameterError("samples_per_tick", self.samples_per_tick, "1..37 (a SAMPLES frame fits 240 bytes)")
        return self


@dataclass(frozen=True)
class Heartbeat(Message):
    """Feeds the watchdog (as any valid host frame does)."""

    TYPE: ClassVar[int] = 0x02


@dataclass(frozen=True)
class Valves(Message):
    """Valve ``bits`` (bit0 HP, bit1 LP) to apply at the start of device tick ``tick``."""

    TYPE: ClassVar[int] = 0x03
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<IB")
    tick: int
    bits: int


@dataclass(frozen=True)
class Estop(Message):
    """Emergency stop: the safe state now."""

    TYPE: ClassVar[int] = 0x04


@dataclass(frozen=True)
class Arm(Message):
    """Leave the safe state (refused with EVENT 8 while the actuator reads above p_trip)."""

    TYPE: ClassVar[int] = 0x05


@dataclass(frozen=True)
class Ping(Message):
    TYPE: ClassVar[int] = 0x06
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<I")
    nonce: int


@dataclass(frozen=True)
class CountersReq(Message):
    TYPE: ClassVar[int] = 0x07


# -- device -> host -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Channel:
    """One analog channel's calibration: SI value = ``gain * counts + offset`` (float32 on the wire)."""

    ch_id: int
    gain: float
    offset: float


_CHANNEL = struct.Struct("<Bff")


@dataclass(frozen=True)
class HelloAck(Message):
    """The device's answer to HELLO: firmware version, the configuration in force and the channels."""

    TYPE: ClassVar[int] = 0x81
    HEAD: ClassVar[struct.Struct] = struct.Struct("<B16sHHIBBB")
    proto: int = VERSION
    fw_version: str = ""
    tick_us: int = 5000
    watchdog_ms: int = 50
    p_trip_Pa: int = 400_000
    safe_bits: int = LP
    samples_per_tick: int = 5
    channels: tuple[Channel, ...] = ()

    def pack(self) -> bytes:
        fw = self.fw_version.encode("ascii")
        if len(fw) > FW_VERSION_LEN:
            raise ParameterError("fw_version", self.fw_version, f"at most {FW_VERSION_LEN} ASCII characters")
        head = self.HEAD.pack(
            self.proto,
            fw,
            self.tick_us,
            self.watchdog_ms,
            self.p_trip_Pa,
            self.safe_bits,
            self.samples_per_tick,
            len(self.channels),
        )
        return head + b"".join(_CHANNEL.pack(c.ch_id, c.gain, c.offset) for c in self.channels)

    @classmethod
    def unpack(cls, payload: bytes) -> HelloAck | None:
        if len(payload) < cls.HEAD.size:
            return None
        proto, fw, tick_us, wd, p_trip, safe, spt, n_ch = cls.HEAD.unpack_from(payload)
        if len(payload) != cls.HEAD.size + n_ch * _CHANNEL.size:
            return None
        try:
            fw_text = fw.rstrip(b"\0").decode("ascii")
        except UnicodeDecodeError:
            return None
        chans = tuple(Channel(*_CHANNEL.unpack_from(payload, cls.HEAD.size + i * _CHANNEL.size)) for i in range(n_ch))
        return cls(proto, fw_text, tick_us, wd, p_trip, safe, spt, chans)

    def calibration(self) -> dict[int, tuple[float, float]]:
        """``{ch_id: (gain, offset)}``."""
        return {c.ch_id: (c.gain, c.offset) for c in self.channels}


@dataclass(frozen=True)
class Samples(Message):
    """One tick's samples: ``counts`` is n rows of (ch0, ch1, ch2) raw ADC counts; the k-th row was taken at
    device time ``t_us + k * dt_us`` (wrapping u32 microseconds); ``valves`` are the bits applied during the
    tick and ``status`` the STATUS_* bits."""

    TYPE: ClassVar[int] = 0x82
    HEAD: ClassVar[struct.Struct] = struct.Struct("<IIHBBB")
    tick: int
    t_us: int
    dt_us: int
    valves: int
    status: int
    counts: tuple[tuple[int, int, int], ...] = field(default=())

    def pack(self) -> bytes:
        n = len(self.counts)
        flat = [c for row in self.counts for c in row]
        if len(flat) != 3 * n:
            raise ParameterError("counts", self.counts, "rows of three channel counts")
        return self.HEAD.pack(self.tick, self.t_us, self.dt_us, self.valves, self.status, n) + struct.pack(
            f"<{3 * n}H", *flat
        )

    @classmethod
    def unpack(cls, payload: bytes) -> Samples | None:
        if len(payload) < cls.HEAD.size:
            return None
        tick, t_us, dt_us, valves, status, n = cls.HEAD.unpack_from(payload)
        if len(payload) != cls.HEAD.size + 6 * n:
            return None
        flat = struct.unpack_from(f"<{3 * n}H", payload, cls.HEAD.size)
        return cls(tick, t_us, dt_us, valves, status, tuple(zip(flat[0::3], flat[1::3], flat[2::3])))


@dataclass(frozen=True)
class Event(Message):
    """``code`` (:class:`EventCode`), the device tick it happened in and a value (Pa, a tick, ...)."""

    TYPE: ClassVar[int] = 0x83
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<BIi")
    code: int
    tick: int
    value: int = 0


@dataclass(frozen=True)
class Pong(Message):
    TYPE: ClassVar[int] = 0x84
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<II")
    nonce: int
    t_us: int


@dataclass(frozen=True)
class Counters(Message):
    """The device's receiver and scheduler counters (u32 each, since power-up)."""

    TYPE: ClassVar[int] = 0x85
    LAYOUT: ClassVar[struct.Struct] = struct.Struct("<7I")
    crc: int = 0
    malformed: int = 0
    lost: int = 0
    out_of_order: int = 0
    late: int = 0
    ignored: int = 0
    overruns: int = 0


HOST_TYPES: dict[int, type[Message]] = {m.TYPE: m for m in (Hello, Heartbeat, Valves, Estop, Arm, Ping, CountersReq)}
DEVICE_TYPES: dict[int, type[Message]] = {m.TYPE: m for m in (HelloAck, Samples, Event, Pong, Counters)}
ALL_TYPES = {**HOST_TYPES, **DEVICE_TYPES}
_RESYNC = (Hello.TYPE, HelloAck.TYPE)


class FrameError(Exception):
    """A frame failed a check; ``kind`` is the counter it goes to (``"malformed"`` or ``"crc"``)."""

    def __init__(self, kind: str, why: str):
        super().__init__(f"{kind}: {why}")
        self.kind = kind


def frame_bytes(msg: Message, seq: int) -> bytes:
    """The decoded frame (header, payload, CRC) of ``msg`` with sequence number ``seq``."""
    _check_uint("seq", seq, 16)
    try:
        payload = msg.pack()
    except struct.error as e:
        raise ParameterError(type(msg).__name__, msg, f"fields within their wire types ({e})") from None
    if len(payload) > MAX_PAYLOAD:
        raise ParameterError("payload", len(payload), f"at most {MAX_PAYLOAD} bytes")
    body = HEADER.pack(VERSION, msg.TYPE, seq, len(payload)) + payload
    return body + CRC.pack(zlib.crc32(body))


def encode(msg: Message, seq: int) -> bytes:
    """The wire bytes of ``msg``: COBS-encoded frame and its 0x00 delimiter."""
    return cobs.encode(frame_bytes(msg, seq)) + b"\0"


def decode(data: bytes, types: dict[int, type[Message]] = ALL_TYPES) -> tuple[int, Message]:
    """``(seq, message)`` from one COBS-encoded frame without its delimiter; raises :class:`FrameError`.

    Checks 1-3 of the module docstring; ``types`` are the message types the receiver accepts.
    """
    try:
        raw = cobs.decode(bytes(data))
    except cobs.DecodeError as e:
        raise FrameError("malformed", f"COBS: {e}") from None
    if len(raw) < MIN_FRAME:
        raise FrameError("malformed", f"{len(raw)} bytes, fewer than {MIN_FRAME}")
    (crc,) = CRC.unpack_from(raw, len(raw) - CRC.size)
    if zlib.crc32(raw[: -CRC.size]) != crc:
        raise FrameError("crc", "CRC-32 mismatch")
    ver, typ, seq, n = HEADER.unpack_from(raw)
    if ver != VERSION:
        raise FrameError("malformed", f"version {ver}, expected {VERSION}")
    cls = types.get(typ)
    if cls is None:
        raise FrameError("malformed", f"unknown type 0x{typ:02x}")
    payload = raw[HEADER.size : -CRC.size]
    if n != len(payload) or n > MAX_PAYLOAD:
        raise FrameError("malformed", f"len {n} but {len(payload)} payload bytes")
    msg = cls.unpack(payload)
    if msg is None:
        raise FrameError("malformed", f"{cls.__name__} payload of {n} bytes")
    return seq, msg


@dataclass
class ReceiverCounters:
    crc: int = 0
    malformed: int = 0
    lost: int = 0
    out_of_order: int = 0
    frames: int = 0  # frames used

    def as_dict(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


class Sender:
    """One direction's sequence counter: 0 at connect, +1 per frame, wrapping 65535 -> 0."""

    def __init__(self) -> None:
        self.seq = 0

    def reset(self) -> None:
        self.seq = 0

    def encode(self, msg: Message) -> bytes:
        out = encode(msg, self.seq)
        self.seq = (self.seq + 1) % SEQ_MOD
        return out


class Receiver:
    """Splits a byte stream at 0x00, checks each frame and counts the failures.

    Parameters
    ----------
    sender : {"host", "device"}
        Who sends the frames this receiver reads (a device's receiver reads the host's frames).
    """

    def __init__(self, sender: str) -> None:
        if sender not in ("host", "device"):
            raise ParameterError("sender", sender, "'host' or 'device'")
        self.types = HOST_TYPES if sender == "host" else DEVICE_TYPES
        self.counters = ReceiverCounters()
        self.expected = 0
        self._buf = bytearray()
        self._overflow = False

    def feed(self, data: bytes) -> list[tuple[int, Message]]:
        """Every frame in ``data`` that passes the checks, as ``(seq, message)``, in arrival order."""
        out: list[tuple[int, Message]] = []
        start = 0
        while True:
            end = data.find(b"\0", start)
            if end < 0:
                self._append(data[start:])
                return out
            self._append(data[start:end])
            start = end + 1
            chunk, overflow = bytes(self._buf), self._overflow
            self._buf.clear()
            self._overflow = False
            if overflow:
                self.counters.malformed += 1
            elif chunk:
                got = self._check(chunk)
                if got is not None:
                    out.append(got)

    def _append(self, part: bytes) -> None:
        if self._overflow:
            return
        if len(self._buf) + len(part) > MAX_WIRE:
            self._buf.clear()
            self._overflow = True
        else:
            self._buf += part

    def _check(self, chunk: bytes) -> tuple[int, Message] | None:
        c = self.counters
        try:
            seq, msg = decode(chunk, self.types)
        except FrameError as e:
            setattr(c, e.kind, getattr(c, e.kind) + 1)
            return None
        d = (seq - self.expected) % SEQ_MOD
        if msg.TYPE in _RESYNC:
            d = 0
        elif d >= SEQ_MOD // 2:
            c.out_of_order += 1
            return None
        c.lost += d
        self.expected = (seq + 1) % SEQ_MOD
        c.frames += 1
        return seq, msg
