"""Valve edge timing of the firmware against its tick (issue 19; goal <= 50 us), where it can be measured here.

    .venv/bin/python perf/bench_firmware.py [--ticks N]

1. The host build on its simulated clock: the logic alone (an edge is due exactly at its boundary).
2. The host build on the real clock (CLOCK_MONOTONIC, busy loop, this machine's load): how late the tick
   "interrupt" and its pin write run behind the scheduled boundary in a Linux process.
3. The AVR image in simavr (Debian's AVR simulator) at 16 MHz: the cycles from timer 1's compare match (the
   boundary, what OC1A shows on the board) to the valve pin write, with the UART and ADC interrupts running
   (host traffic every tick, 5 or 10 sample rows a tick); and the overpressure trip's reaction, from raising
   the actuator input above the limit to the safe state's edge.

And the C receiver under 10^6 frames with injected corruption and loss (all detected, counted, none used).

Every tick the host commands a change (HP, LP, none, both, ...), two ticks ahead, so each boundary has an
edge. The pin-level figure of the real board needs a logic analyser (README, "Running on the real bench");
``--vcd FILE`` computes the same figures from its VCD export.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rig import protocol as P
from tests.firmware import fwhost

PATTERN = (P.HP, P.LP, 0, P.HP | P.LP)
CYCLES_PER_US = 16


def stats(us) -> str:
    a = np.asarray(us, float)
    return f"n={a.size} p50={np.percentile(a, 50):.2f} p99={np.percentile(a, 99):.2f} max={a.max():.2f} us"


def host_simulated(n_ticks: int, tick_us: int) -> list[float]:
    dev = fwhost.FirmwareDevice()
    tx = P.Sender()
    dev.feed(tx.encode(P.Hello(tick_us=tick_us)) + tx.encode(P.Arm()))
    k0 = dev.tick_index
    dev.edges()
    for k in range(n_ticks):
        t = k0 + k + 2
        dev.feed(tx.encode(P.Valves(t, PATTERN[t % 4])) + tx.encode(P.Heartbeat()))
        dev.advance_us(tick_us)
        dev.read()
    return [(t - s) / 1000 for t, s, _ in dev.edges() if s]


def host_realtime(n_ticks: int, tick_us: int) -> list[float]:
    dev = fwhost.FirmwareDevice()
    tx = P.Sender()
    k0 = dev.tick_index
    chunks = [tx.encode(P.Hello(tick_us=tick_us)) + tx.encode(P.Arm())]
    for k in range(1, n_ticks):
        t = k0 + k + 2
        chunks.append(tx.encode(P.Valves(t, PATTERN[t % 4])) + tx.encode(P.Heartbeat()))
    dev.realtime_run(chunks)
    return [(t - s) / 1000 for t, s, _ in dev.edges() if s]


def simavr(n_ticks: int, tick_us: int, spt: int):
    t = time.perf_counter()
    r = fwhost.run_simbench(n_ticks, tick_us, spt)
    wall = time.perf_counter() - t
    bounds = np.asarray(r["boundaries"])
    lat = []
    trip = r["trip"]
    # both pins change in one port write: one figure a write (a cycle), not a pin
    for c in sorted({c for c, _, _ in r["edges"]}):
        i = np.searchsorted(bounds, c, side="right") - 1
        if i >= 0 and (trip is None or c < trip):
            lat.append((c - bounds[i]) / CYCLES_PER_US)
    reaction = None
    if trip is not None:
        after = [c for c, _, _ in r["edges"] if c >= trip]
        reaction = (after[0] - trip) / CYCLES_PER_US if after else None
    simulated_s = (bounds[-1] if len(bounds) else 0) / (CYCLES_PER_US * 1e6)
    late = sum(code == P.EventCode.LATE for code, _ in r["events"])
    return lat, reaction, simulated_s / wall, late


def corruption(n_frames: int, seed: int = 19) -> str:
    """n_frames host frames into the C receiver, 10 % lost, 20 % with 1-3 bytes replaced (seeded): every bad
    frame must be counted, none used. Half are PINGs (an accepted one is answered with its nonce, so a
    corrupted PING used would show as a PONG with a nonce never sent intact), half VALVES (the device is
    not armed: every good one is counted as ignored, and a used corrupted one would be too)."""
    import random

    rng = random.Random(seed)
    dev = fwhost.FirmwareDevice()
    tx, rx = P.Sender(), P.Receiver("device")
    good_pings: set[int] = set()
    n_lost = n_bad = n_good_valves = n_good_pings = 0
    pongs = 0
    bad_pongs = 0
    t = time.perf_counter()
    chunk = bytearray()
    for i in range(n_frames):
        msg = P.Ping(rng.getrandbits(32)) if i % 2 else P.Valves(i, P.HP)
        wire = bytearray(tx.encode(msg))
        r = rng.random()
        if r < 0.1:
            n_lost += 1
            continue
        if r < 0.3:
            for j in rng.sample(range(len(wire) - 1), rng.randint(1, 3)):  # distinct bytes: no hit undoes another
                wire[j] = rng.choice([v for v in range(1, 256) if v != wire[j]])
            n_bad += 1
        elif isinstance(msg, P.Ping):
            good_pings.add(msg.nonce)
            n_good_pings += 1
        else:
            n_good_valves += 1
        chunk += wire
        if len(chunk) > 16384:
            dev.feed(bytes(chunk))
            chunk.clear()
            for _, m in rx.feed(dev.read()):
                if isinstance(m, P.Pong):
                    pongs += 1
                    bad_pongs += m.nonce not in good_pings
    dev.feed(bytes(chunk) + tx.encode(P.CountersReq()))
    c = None
    for _, m in rx.feed(dev.read()):
        if isinstance(m, P.Pong):
            pongs += 1
            bad_pongs += m.nonce not in good_pings
        elif isinstance(m, P.Counters):
            c = m
    dt = time.perf_counter() - t
    ok = (
        c.crc + c.malformed == n_bad
        and c.lost == n_lost + n_bad
        and c.ignored == n_good_valves
        and pongs == n_good_pings
        and bad_pongs == 0
        and dev.edges() == []
    )
    return (
        f"{n_frames} frames ({n_lost} lost, {n_bad} corrupted): device counted crc {c.crc} + malformed "
        f"{c.malformed} = {c.crc + c.malformed}, lost {c.lost}, ignored {c.ignored} of {n_good_valves} good "
        f"VALVES, {pongs} PONGs for {n_good_pings} good PINGs, {bad_pongs} from a bad frame; "
        f"{'100 % detected and counted, none used' if ok else 'MISMATCH'} ({dt:.1f} s, Python side included)"
    )


_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "ps": 1e-12}


def read_vcd(path: Path) -> dict[str, list[tuple[float, int]]]:
    """Value changes of a VCD file (a logic analyser's export, e.g. ``sigrok-cli ... -O vcd``):
    ``{signal name: [(time_s, value), ...]}``."""
    text = path.read_text()
    head, _, body = text.partition("$enddefinitions")
    scale = head.split("$timescale", 1)[1].split("$end", 1)[0].split() if "$timescale" in head else ["1", "ns"]
    num = "".join(c for c in scale[0] if c.isdigit()) or "1"
    unit = scale[-1] if len(scale) > 1 else scale[0].lstrip("0123456789")
    step = float(num) * _UNITS[unit]
    ids = {}
    for decl in head.split("$var")[1:]:
        f = decl.split("$end")[0].split()
        ids[f[2]] = f[3]  # type size id name
    out = {name: [] for name in ids.values()}
    t = 0.0
    for tok in body.split()[1:]:
        if tok.startswith("#"):
            t = int(tok[1:]) * step
        elif tok[0] in "01" and tok[1:] in ids:
            out[ids[tok[1:]]].append((t, int(tok[0])))
    return out


def edges_from_vcd(path: Path, tick: str, valves: list[str]) -> list[float]:
    """Each valve edge's delay (us) behind the tick strobe's last edge (D11 toggles at every boundary)."""
    sig = read_vcd(path)
    for name in (tick, *valves):
        if name not in sig:
            raise SystemExit(f"--vcd {path}: no signal {name!r} (signals: {', '.join(sorted(sig))})")
    bounds = np.array([t for t, _ in sig[tick][1:]])  # the first entry is the initial value
    lat = []
    for ch in valves:
        for t, _ in sig[ch][1:]:
            i = np.searchsorted(bounds, t, side="right") - 1
            if i >= 0:
                lat.append((t - bounds[i]) * 1e6)
    return lat


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=2000, help="ticks per run (default 2000)")
    ap.add_argument("--frames", type=int, default=10**6, help="frames for the corruption run (default 1e6)")
    ap.add_argument("--vcd", type=Path, help="instead: a logic analyser's VCD of the real board (README)")
    ap.add_argument("--tick-signal", default="D11", help="the VCD's signal on the tick strobe (default D11)")
    ap.add_argument("--valve-signals", default="D22,D23", help="the VCD's valve pin signals (default D22,D23)")
    args = ap.parse_args()
    if args.vcd:
        lat = edges_from_vcd(args.vcd, args.tick_signal, args.valve_signals.split(","))
        print(f"real board ({args.vcd}): valve edge - tick strobe edge {stats(lat)}")
        return 0
    n = args.ticks
    print(f"firmware receiver, corruption and loss: {corruption(args.frames)}")
    print(
        f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load average {os.getloadavg()[0]:.1f}, "
        f"{os.cpu_count()} cores"
    )
    for tick_us in (5000, 1000):
        print(f"host build, simulated clock, tick {tick_us} us: edge - boundary {stats(host_simulated(n, tick_us))}")
    for tick_us in (5000, 1000):
        lat = host_realtime(min(n, 2_000_000 // tick_us), tick_us)  # 2 s of a busy loop at most
        print(f"host build, real clock (this machine), tick {tick_us} us: edge - boundary {stats(lat)}")
    for tick_us, spt in ((5000, 5), (2000, 5)):
        lat, reaction, speed, late = simavr(n, tick_us, spt)
        print(
            f"simavr ATmega2560 16 MHz, tick {tick_us} us, {spt} rows a tick: edge - timer compare {stats(lat)}; "
            f"overpressure input -> safe edge {reaction:.0f} us (row period {tick_us // spt} us); "
            f"late commands {late}; "
            f"simulation {speed:.1f}x real time"
        )
    r = fwhost.run_simbench(50, 5000, 5, fault="silence")
    safe_us = (r["edges"][-1][0] - r["quiet"]) / CYCLES_PER_US
    print(f"simavr, host silent after its last byte: safe state's edge after {safe_us:.0f} us (watchdog 50 ms)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
