"""The firmware's host build (``firmware/src`` with ``hal_host.c``) compiled by the tests and driven with ctypes.

:class:`FirmwareDevice` has the byte interface of ``rig.device`` (``feed``, ``tick``, ``read``, ``valves``),
so the conformance cases of ``tests/rig/conformance.py`` run on the C code, plus the host build's own
handles: the simulated clock (``advance_us``), constant ADC inputs, the valve edges with their times.

The library keeps one device in its globals: creating a :class:`FirmwareDevice` powers that device up
again, and an older instance refuses to be used afterwards.
"""

from __future__ import annotations

import atexit
import ctypes as C
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIRMWARE = ROOT / "firmware"
_built: dict[str, Path] = {}


def build(target: str) -> Path:
    """Builds ``make -C firmware <target>`` once per process into a temporary folder; returns the folder.

    ``target``: ``host`` (``libhea_fw_host.so``, needs gcc), ``avr`` (``hea-fw.elf``/``.hex``, needs avr-gcc)
    or ``simbench`` (the simavr harness, needs libsimavr-dev).
    """
    if target not in _built:
        tool = {"host": "gcc", "avr": "avr-gcc", "simbench": "gcc"}[target]
        for exe in ("make", tool):
            if shutil.which(exe) is None:
                pytest.skip(f"{exe} not installed: the firmware's {target} build needs it (.ci/run installs it)")
        out = Path(tempfile.mkdtemp(prefix=f"hea-fw-{target}-"))
        atexit.register(shutil.rmtree, out, True)
        r = subprocess.run(["make", "-s", "-C", str(FIRMWARE), f"BUILD={out}", target], capture_output=True, text=True)
        if r.returncode:
            raise RuntimeError(f"make -C firmware {target} failed (exit {r.returncode}):\n{r.stderr[-3000:]}")
        _built[target] = out
    return _built[target]


_lib = None
_owner = None


def library() -> C.CDLL:
    """The host build, loaded (built first if needed)."""
    global _lib
    if _lib is None:
        lib = C.CDLL(str(build("host") / "libhea_fw_host.so"))
        u8p, u16p, u32p, u64p = (C.POINTER(t) for t in (C.c_uint8, C.c_uint16, C.c_uint32, C.c_uint64))
        sig = {
            "fw_power_up": (None, []),
            "fw_set_adc": (None, [C.c_uint8, C.c_uint16]),
            "fw_queue_rows": (None, [u16p, C.c_uint32]),
            "fw_write": (None, [C.c_char_p, C.c_uint32]),
            "fw_read": (C.c_uint32, [u8p, C.c_uint32]),
            "fw_set_tx_capacity": (None, [C.c_uint32]),
            "fw_advance_us": (None, [C.c_uint64]),
            "fw_stall_us": (None, [C.c_uint64]),
            "fw_now_us": (C.c_uint64, []),
            "fw_next_boundary_us": (C.c_uint64, []),
            "fw_valves": (C.c_uint8, []),
            "fw_status": (C.c_uint8, []),
            "fw_tick": (C.c_uint32, []),
            "fw_tick_us": (C.c_uint16, []),
            "fw_samples_per_tick": (C.c_uint8, []),
            "fw_queue_depth": (C.c_uint8, []),
            "fw_counters": (None, [u32p]),
            "fw_version": (C.c_char_p, []),
            "fw_edges": (C.c_uint32, [u64p, u64p, u8p, C.c_uint32]),
            "fw_realtime_run": (None, [C.c_uint32, C.c_char_p, u32p]),
            "fw_crc32": (C.c_uint32, [C.c_char_p, C.c_uint32]),
            "fw_cobs_encode": (C.c_uint32, [C.c_char_p, C.c_uint32, u8p]),
            "fw_cobs_decode": (C.c_int, [C.c_char_p, C.c_uint32, u8p]),
        }
        for name, (res, args) in sig.items():
            f = getattr(lib, name)
            f.restype, f.argtypes = res, args
        _lib = lib
    return _lib


COUNTER_NAMES = ("crc", "malformed", "lost", "out_of_order", "late", "ignored", "overruns")


class FirmwareDevice:
    """The C device core on the simulated clock (see the module docstring)."""

    def __init__(self) -> None:
        global _owner
        self.lib = library()
        self.lib.fw_power_up()
        _owner = self

    def _l(self) -> C.CDLL:
        if _owner is not self:
            raise RuntimeError("the firmware library was powered up again by a newer FirmwareDevice")
        return self.lib

    # -- the byte interface of rig.device ------------------------------------------------------------------
    def feed(self, data: bytes) -> None:
        data = bytes(data)
        self._l().fw_write(data, len(data))

    def tick(self, counts) -> None:
        """Ends the running tick: its rows are ``counts`` (rows of three raw counts), taken at their times."""
        self.queue_rows(counts)
        self.advance_us(self._l().fw_next_boundary_us() - self.lib.fw_now_us())

    def read(self) -> bytes:
        out = bytearray()
        buf = (C.c_uint8 * 65536)()
        while n := self._l().fw_read(buf, len(buf)):
            out += bytes(buf[:n])
        return bytes(out)

    @property
    def valves(self) -> int:
        return self._l().fw_valves()

    # -- the host build's own handles ----------------------------------------------------------------------
    def queue_rows(self, counts) -> None:
        flat = [int(c) for row in counts for c in row]
        arr = (C.c_uint16 * max(1, len(flat)))(*flat)
        self._l().fw_queue_rows(arr, len(flat) // 3)

    def advance_us(self, dt_us: int) -> None:
        self._l().fw_advance_us(int(dt_us))

    def stall_us(self, dt_us: int) -> None:
        """Moves the clock on with the main loop stalled: only the interrupts run."""
        self._l().fw_stall_us(int(dt_us))

    def set_adc(self, ch: int, counts: int) -> None:
        self._l().fw_set_adc(ch, counts)

    def set_tx_capacity(self, n: int) -> None:
        self._l().fw_set_tx_capacity(n)

    @property
    def now_us(self) -> int:
        return self._l().fw_now_us()

    @property
    def status(self) -> int:
        return self._l().fw_status()

    @property
    def tick_index(self) -> int:
        return self._l().fw_tick()

    @property
    def queue_depth(self) -> int:
        return self._l().fw_queue_depth()

    def counters(self) -> dict[str, int]:
        out = (C.c_uint32 * 7)()
        self._l().fw_counters(out)
        return dict(zip(COUNTER_NAMES, out))

    def edges(self) -> list[tuple[int, int, int]]:
        """Valve edges since the last call: ``(t_ns, boundary_ns or 0, bits)``."""
        n_max = 16384
        t, s, b = (C.c_uint64 * n_max)(), (C.c_uint64 * n_max)(), (C.c_uint8 * n_max)()
        n = self._l().fw_edges(t, s, b, n_max)
        return [(t[i], s[i], b[i]) for i in range(n)]

    def realtime_run(self, chunks: list[bytes]) -> None:
        """Real clock: ``chunks[0]`` written at the start, ``chunks[k]`` right after tick boundary k."""
        offsets = [0]
        for c in chunks:
            offsets.append(offsets[-1] + len(c))
        arr = (C.c_uint32 * len(offsets))(*offsets)
        self._l().fw_realtime_run(len(chunks), b"".join(chunks), arr)


def crc32(data: bytes) -> int:
    return library().fw_crc32(data, len(data))


def cobs_encode(data: bytes) -> bytes:
    out = (C.c_uint8 * (len(data) + len(data) // 254 + 1))()
    n = library().fw_cobs_encode(data, len(data), out)
    return bytes(out[:n])


def cobs_decode(data: bytes) -> bytes | None:
    """The decoded bytes, or None where the C decoder reports an invalid encoding."""
    out = (C.c_uint8 * max(1, len(data)))()
    n = library().fw_cobs_decode(data, len(data), out)
    return None if n < 0 else bytes(out[:n])


def run_simbench(n_ticks: int, tick_us: int = 5000, samples_per_tick: int = 5, fault: str = "pressure") -> dict:
    """The AVR image in simavr, driven as the host would (``firmware/sim/simbench.c``): tick boundaries
    (timer-1 compare cycles), valve pin edges ``(cycle, pin, value)`` (pin 0 HP, 1 LP), the device's EVENT
    frames ``(code, cycle)``, the SAMPLES frames ``(tick, rows, ch0, ch1, ch2 of the first row)``, the cycle
    at which the actuator input was raised above the trip limit (``fault="pressure"``) or the host's last byte
    (``"silence"``: the watchdog's case). 16 cycles a microsecond."""
    elf = build("avr") / "hea-fw.elf"
    exe = build("simbench") / "simbench"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "events.txt"
        subprocess.run(
            [str(exe), str(elf), str(out), str(n_ticks), str(tick_us), str(samples_per_tick), fault],
            check=True,
            capture_output=True,
            timeout=600,
        )
        lines = out.read_text().split("\n")
    res = {"boundaries": [], "edges": [], "events": [], "samples": [], "trip": None, "quiet": None, "ack": None}
    res["done"] = False
    for line in lines:
        f = line.split()
        if not f:
            continue
        if f[0] == "boundary":
            res["boundaries"].append(int(f[1]))
        elif f[0] == "edge":
            res["edges"].append((int(f[1]), int(f[2]), int(f[3])))
        elif f[0] == "samples":
            res["samples"].append(tuple(int(x) for x in f[1:]))
        elif f[0] == "event":
            res["events"].append((int(f[1]), int(f[2])))
        elif f[0] == "quiet":
            res["quiet"] = int(f[1])
        elif f[0] == "trip":
            res["trip"] = int(f[1])
        elif f[0] == "ack":
            res["ack"] = len(res["boundaries"])
        elif f[0] == "done":
            res["done"] = True
    return res
