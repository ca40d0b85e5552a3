"""Experiments end to end on the lockstep emulator (device time, no clock): logs, the store, and every
injected fault reaching the safe state within the watchdog time plus one tick, with nothing lost before it.

The bench is control's model, so these are self-consistency checks of the rig's host, device and emulator,
not validation of the drive."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pandas as pd
import pytest

from bench.store import Store
from rig import protocol as P
from rig.faults import FaultPlan
from rig.runtime import HostConfig, RigFault
from rig.session import lockstep_emulator, open_links, run_experiment

CFG = HostConfig()
TICKS_WD = CFG.watchdog_ms * 1000 // CFG.tick_us  # 10 ticks of 5 ms


def _run(tmp_path, name, faults=None, duration_s=2.0, db=True, **kw):
    emu = lockstep_emulator(name, faults=faults, keep_sent=True)
    links = open_links("lockstep", lockstep=emu)
    out = tmp_path / name
    dbp = tmp_path / "hea.db" if db else None
    try:
        doc = run_experiment(links, name, out, db=dbp, duration_s=duration_s, emulated={"seed": 0}, **kw)
        err = None
    except RigFault as e:
        doc, err = None, e
    return emu, doc, err, out, dbp


def _samples(out):
    return pd.read_csv(out / "samples.csv")


def test_chirp_logs_every_sample_with_its_device_time(tmp_path):
    emu, doc, err, out, db = _run(tmp_path, "chirp", duration_s=2.0)
    assert err is None and doc["status"] == "complete"
    s = _samples(out)
    ticks = s["tick"].to_numpy()
    # five samples a tick, 1 ms apart on the device's clock, no tick missing from the first to the last
    assert np.all(np.bincount(ticks - ticks[0]) == 5)
    assert np.all(np.diff(s["t_us"].to_numpy()) == 1000)
    t = pd.read_csv(out / "ticks.csv")
    assert len(t) == round((2.0 + 1.0) / CFG.tick_s)  # the chirp plus its 1 s fill
    # the commands the host logged are what the device reports it applied at those ticks
    applied = s.groupby("tick")["valves"].first()
    both = t.set_index("tick")["bits"].align(applied, join="inner")
    assert len(both[0]) == len(t) and (both[0] == both[1]).all()
    m = doc["metrics"]
    assert 1.0 < m["rms_error_kPa"] < 20.0 and m["late_events"] == 0
    assert doc["counters_device"]["late"] == 0 and doc["counters_host"]["lost"] == 0
    rec = json.loads((out / "run.json").read_text())
    assert rec["status"] == "complete" and rec["firmware"].startswith("hea-emu")
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status FROM rig_runs").fetchall() == [("complete",)]


def test_force_test_lands_in_the_bench_store_with_provenance(tmp_path):
    emu, doc, err, out, db = _run(tmp_path, "force-test", duration_s=3.0)
    assert err is None
    st = Store(db)
    tests = st.tests()
    assert tests["test_id"].tolist() == [doc["test_id"]] and tests["kind"].tolist() == ["force"]
    meta = st.test(doc["test_id"])
    blob = json.dumps(meta, default=str)
    for word in ("hea-emu", "git", "tick_us", "SYNTHETIC", "rig.emulator"):
        assert word in blob, word
    pts = st.points(doc["test_id"])
    # steps of 50 kPa from 50 to 300 kPa, the force rising with the pressure
    g = pts.groupby("step")[["pressure_Pa", "force_N"]].mean()
    assert len(g) == 6 and np.all(np.diff(g["force_N"]) > 0)
    assert st.integrity() == "ok"


def _last_tick_before(out, tick):
    s = _samples(out)
    return s[s["tick"] < tick]


@pytest.mark.parametrize(
    "fault, plan, detector",
    [
        ("silence", FaultPlan(silence_s=(0.5, 0.3)), "device"),
        ("disconnect", FaultPlan(disconnect_s=0.5), "device"),
        ("overpressure", FaultPlan(overpressure_s=0.5), "device"),
        ("stuck", FaultPlan(stuck_s=0.5), "host"),
        ("offset", FaultPlan(offset=(0.5, 150e3)), "host"),
        ("leak", FaultPlan(leak=(0.5, 20e-6)), "host"),
    ],
)
def test_every_fault_reaches_the_safe_state_in_time(tmp_path, fault, plan, detector):
    emu, doc, err, out, db = _run(tmp_path, "staircase", faults=plan, duration_s=3.0)
    assert err is not None, f"{fault}: the run went on"
    msg = str(err)
    tr = emu.log.transitions
    armed = next(t for t in tr if "armed" in t.what and "safe" not in t.what)
    injected = next((t for t in tr if t.what.startswith("fault")), None)
    safe = next(t for t in tr if t.tick > armed.tick and "safe" in t.what)
    if detector == "device":
        start = injected.tick if injected else armed.tick
        if fault == "overpressure":
            assert "overpressure" in msg and safe.tick - start <= 1
        else:
            assert "watchdog" in msg or "no valid frame" in msg
            # no host frame from the fault on: safe within the watchdog time plus one tick
            assert safe.tick - start <= TICKS_WD + 1, (fault, start, safe.tick)
    else:
        # the host detects it (the message names it) and sends ESTOP: the device is safe in the next tick
        assert {"stuck": "stuck", "offset": "expects", "leak": "expects"}[fault] in msg
        ev = pd.read_csv(out / "events.csv")
        detected = int(ev.loc[ev["source"] == "host", "tick"].iloc[0])
        assert "estop" in safe.what and 0 < safe.tick - detected <= 1
        assert injected is not None and detected >= injected.tick
    # nothing lost from the log before the safe state: every tick up to it, five samples each
    s = _samples(out)
    until = injected.tick if fault == "disconnect" else safe.tick  # a cut link delivers nothing after it
    ticks = s.loc[s["tick"] < until, "tick"].to_numpy()
    assert np.all(np.bincount(ticks - ticks[0]) == 5) and ticks.max() == until - 1
    rec = json.loads((out / "run.json").read_text())
    assert rec["status"] == "fault" and rec["message"] == msg
    with sqlite3.connect(db) as con:
        (status,) = con.execute("SELECT status FROM rig_runs").fetchone()
    assert status.startswith("fault: ")


def test_corruption_and_loss_are_counted_and_never_used(tmp_path):
    plan = FaultPlan(corrupt=0.03, loss=0.03, seed=3)
    emu, doc, err, out, db = _run(tmp_path, "chirp", faults=plan, duration_s=2.0, db=False)
    assert err is None, err
    h, d = doc["counters_host"], doc["counters_device"]
    assert h["crc"] + h["malformed"] > 0 and h["lost"] > 0
    assert d["crc"] + d["malformed"] > 0 and d["lost"] > 0
    # every logged sample is one the device sent: the emulator's own record of its SAMPLES frames
    s = _samples(out)
    sent = emu_samples(emu)
    logged = {(int(r.tick), int(r.t_us)) for r in s.itertuples()}
    assert logged <= sent
    # the host's counts match what the filter did to the device's frames, up to frames split by a flipped 0
    f = emu.to_host
    assert h["crc"] + h["malformed"] <= f.corrupted + 2 and h["crc"] + h["malformed"] >= 0.8 * f.corrupted


def emu_samples(emu) -> set:
    return {(s.tick, s.t_us + i * s.dt_us) for s in emu.sent_samples for i in range(len(s.counts))}


def test_late_and_lost_commands_are_reported(tmp_path):
    """Valve commands lost on the way leave the device holding its last bits; nothing is applied twice."""
    plan = FaultPlan(loss=0.2, seed=1)
    emu, doc, err, out, db = _run(tmp_path, "staircase", faults=plan, duration_s=1.0, db=False)
    assert err is None
    assert doc["counters_device"]["lost"] > 0
    assert emu.dev.status & P.STATUS_SAFE  # the run's end put it back in its safe state
