"""The emulator in real time behind a pty, the host on the pty through pyserial: the self-test, and a host
killed with ``kill -9`` mid-run (at most 100 ms of samples lost, the run left marked aborted, the store
consistent, the device safe by its watchdog)."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import threading
import time

import pandas as pd
import pytest

from bench.store import Store
from rig.check import self_test
from rig.emulator import Emulator, open_pty, serve
from rig.link import SerialLink
from rig.runlog import FLUSH_S
from rig.runtime import HostConfig
from rig.session import Links, run_experiment

CFG = HostConfig()
#: the killed run's watchdog: 200 ms, so a loaded machine's stalls do not end the run before the kill
KILL_CFG = HostConfig(watchdog_ms=200, silence_s=0.2)


@pytest.fixture
def emulator():
    emu = Emulator(seed=1)
    fd, slave, path = open_pty()
    stop = threading.Event()
    th = threading.Thread(target=serve, args=(emu, fd, None), kwargs={"stop": stop.is_set}, daemon=True)
    th.start()
    yield emu, path
    stop.set()
    th.join(5)
    os.close(fd)
    os.close(slave)


def test_self_test_over_the_pty(emulator):
    emu, path = emulator
    links = Links(SerialLink(path), port=path)
    try:
        rep = self_test(links)
    finally:
        links.close()
    assert rep["ok"], rep
    assert rep["firmware"].startswith("hea-emu") and rep["loopback_ms"]["lost"] == 0
    # the noise floor the emulator adds: 2 kPa RMS on each pressure (1.6 counts), within sampling scatter
    assert 1.5e3 < rep["noise"]["actuator_Pa"]["std"] < 2.6e3
    assert rep["clicks"]["HP"]["actuator_rise_kPa"] > 5


def test_kill_9_loses_at_most_100_ms_and_the_device_goes_safe(emulator, tmp_path):
    emu, path = emulator
    out, db = tmp_path / "run", tmp_path / "hea.db"
    pid = os.fork()
    if pid == 0:  # the host, killed below
        try:
            links = Links(SerialLink(path), port=path)
            run_experiment(links, "staircase", out, db=db, duration_s=20.0, config=KILL_CFG)
        finally:
            os._exit(0)
    try:
        end = time.monotonic() + 30
        while time.monotonic() < end:
            f = out / "samples.csv"
            if f.exists() and f.stat().st_size > 60_000:  # about 1 s of samples on the disk
                break
            time.sleep(0.05)
        # the host logs a tick's samples when it commands tick + 1 + lead: the newest command queued on the
        # device tells how far the host had read (a loaded machine leaves the rest unread in the pty)
        kill_tick = emu.dev.tick_index
        read_tick = max(emu.dev.queue, default=kill_tick) - 1 - CFG.lead
        os.kill(pid, signal.SIGKILL)
    finally:
        os.waitpid(pid, 0)
    time.sleep(0.3)
    s = pd.read_csv(out / "samples.csv", on_bad_lines="skip").dropna()
    lost_s = (min(read_tick, kill_tick) - int(s["tick"].max())) * CFG.tick_s
    # flushes every 100 ms of device time, plus the tick in flight
    assert lost_s <= FLUSH_S + 2 * CFG.tick_s, lost_s
    rec = json.loads((out / "run.json").read_text())
    assert rec["status"] == "aborted"
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT status FROM rig_runs").fetchall() == [("aborted",)]
    assert Store(db).integrity() == "ok"
    wd = next(t for t in emu.log.transitions if "watchdog" in t.what)
    assert 0 < wd.tick - kill_tick <= KILL_CFG.watchdog_ms * 1000 // KILL_CFG.tick_us + 1
