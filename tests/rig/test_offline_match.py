"""The chirp on the lockstep emulator and control's chirp scenario set up as the rig runs it (vented start,
the rig's 1 s fill and its vented handshake, the rig's 10-bit sensor, the error per 5 ms tick): the same
plant and law on both sides, so the errors agree up to the sensors' independent noise (self-consistency;
perf/bench_rig.py compare gives the statistics over 20 seeds)."""

from __future__ import annotations

import pandas as pd

from control.models.sensors import PressureSensor
from rig.device import PAPER_CHANNELS
from rig.drive import run_scenario
from rig.experiments import Chirp
from rig.physics import PRESSURE_NOISE_PA
from rig.session import lockstep_emulator, open_links, run_experiment


def test_chirp_on_the_emulator_matches_the_offline_scenario(tmp_path):
    dur = 3.0
    emu = lockstep_emulator("chirp", seed=3)
    doc = run_experiment(open_links("lockstep", lockstep=emu), "chirp", tmp_path, duration_s=dur)
    vent_s = int(pd.read_csv(tmp_path / "ticks.csv")["tick"].min()) * emu.tick_s
    ch = PAPER_CHANNELS[1]
    sensor = PressureSensor(PRESSURE_NOISE_PA, ch.gain, seed=3, zero_Pa=ch.offset)
    common = {"duration_s": dur, "sensor": sensor}
    same = run_scenario("chirp", start_kPa=0.0, fill_s=Chirp.settle_s, vent_s=vent_s, **common).metrics
    rig = doc["metrics"]["rms_error_kPa"]
    assert abs(rig - same["sensor_period_rms_error_kPa"]) < 0.15, (rig, same)
    # without the vented time before the first command the accumulator starts lower and the error differs
    # by more than the noise does
    unvented = run_scenario("chirp", start_kPa=0.0, fill_s=Chirp.settle_s, **common).metrics
    assert abs(rig - unvented["sensor_period_rms_error_kPa"]) > 0.2
