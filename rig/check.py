"""``hea rig check``: the rig's self-test.

1. handshake: HELLO -> HELLO_ACK (firmware version, tick, limits, channels);
2. loopback latency: 50 PING -> PONG round trips (p50, p99, max);
3. noise floor: 0.3 s of samples at rest, vented: mean and standard deviation of each channel (SI and ADC
   counts; a channel whose counts never move is reported stuck, a live transducer's noise moves them);
4. valve clicks: armed, each valve is commanded open for ``CLICK_TICKS`` ticks and closed again; the
   device's SAMPLES must report each valve's bit during exactly its commanded ticks (on the real bench each
   makes an audible click), and the actuator reading must rise during the HP click;
then the device is left in its safe state (HELLO).
"""

from __future__ import annotations

import numpy as np

from rig import protocol as P
from rig.runtime import Host, HostConfig, RigFault

CLICK_TICKS = 4
N_PINGS = 50


def self_test(links, config: HostConfig | None = None) -> dict:
    host = Host(links.device, None, config or HostConfig())
    rep: dict = {"port": links.port, "ok": False}
    try:
        ack = host.connect()
    except RigFault as e:
        rep["handshake"] = f"failed: {e}"
        return rep
    rep["handshake"] = "ok"
    rep.update(
        firmware=ack.fw_version,
        tick_us=ack.tick_us,
        samples_per_tick=ack.samples_per_tick,
        watchdog_ms=ack.watchdog_ms,
        p_trip_kPa=ack.p_trip_Pa / 1e3,
        channels={c.ch_id: {"gain": c.gain, "offset": c.offset} for c in ack.channels},
    )
    rtt = [host.ping(i) for i in range(N_PINGS)]
    got = np.array([r for r in rtt if r is not None]) * 1e3
    rep["loopback_ms"] = {
        "n": int(got.size),
        "lost": int(N_PINGS - got.size),
        "p50": float(np.percentile(got, 50)) if got.size else None,
        "p99": float(np.percentile(got, 99)) if got.size else None,
        "max": float(got.max()) if got.size else None,
    }
    rest = host.idle(0.3)
    counts = np.concatenate([np.asarray(s.counts).reshape(-1, 3) for s in rest]) if rest else np.zeros((0, 3))
    si = np.concatenate([host.si(s) for s in rest]) if rest else np.zeros((0, 3))
    names = ("supply_Pa", "actuator_Pa", "load_N")
    rep["noise"] = {
        n: {
            "mean": float(si[:, i].mean()) if len(si) else None,
            "std": float(si[:, i].std()) if len(si) else None,
            "std_counts": float(counts[:, i].std()) if len(counts) else None,
            "stuck": bool(len(counts) > 10 and np.ptp(counts[:, i]) == 0),
        }
        for i, n in enumerate(names)
    }
    rep["clicks"] = _clicks(host)
    host.end()
    pressures_live = not any(rep["noise"][n]["stuck"] for n in ("supply_Pa", "actuator_Pa"))
    rep["ok"] = bool(got.size == N_PINGS and pressures_live and all(v["ok"] for v in rep["clicks"].values()))
    return rep


def _clicks(host: Host) -> dict:
    try:
        host.arm()
    except RigFault as e:
        return {"arm": {"ok": False, "why": str(e)}}
    rest = host.idle(0.02)
    k = rest[-1].tick if rest else 0
    plan = {}
    # a self-test is not a latency test: the clicks start 100 ms ahead, so a slow host still makes them
    start = k + 1 + max(host.cfg.lead, int(0.1 / host.cfg.tick_s))
    for name, bits in (("HP", P.HP), ("LP", P.LP)):
        ticks = list(range(start, start + CLICK_TICKS))
        host.send(*(P.Valves(t, bits) for t in ticks), P.Valves(start + CLICK_TICKS, 0))
        plan[name] = (bits, ticks)
        start += CLICK_TICKS + 2
    frames = host.idle((start - k + 4) * host.cfg.tick_s)
    by_tick = {s.tick: s for s in frames}
    out = {}
    for name, (bits, ticks) in plan.items():
        window = range(ticks[0] - 1, ticks[-1] + 2)
        seen = [t for t, s in by_tick.items() if t in window and s.valves & bits]
        ok = sorted(seen) == ticks
        res = {"ok": ok, "commanded_ticks": [ticks[0], ticks[-1]], "reported_ticks": sorted(seen)[:8]}
        if name == "HP" and ok:
            p0 = host.si(by_tick[ticks[0] - 1])[:, 1].mean() if ticks[0] - 1 in by_tick else np.nan
            p1 = host.si(by_tick[ticks[-1]])[:, 1].mean()
            res["actuator_rise_kPa"] = float((p1 - p0) / 1e3)
            res["ok"] = bool(p1 > p0)
        out[name] = res
    return out
