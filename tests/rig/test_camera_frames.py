"""The emulator's render camera: frames at the camera's rate and latency or dropped and counted (never sent
late), the host's count of the frames it never got, and rendered frames measured by the host on the
lockstep emulator with the latest frame kept for the app (self-consistency: the renderer and the
measurement are vision's, the tube is control's model)."""

from __future__ import annotations

import json

import pandas as pd

from rig.camera import CameraSpec, FrameReader
from rig.session import lockstep_emulator, open_links, run_experiment


class SlowWorker:
    """A render process stand-in: frame i comes back ``delay[i]`` ticks after it was handed over."""

    def __init__(self, delays, depth=2):
        self.delays, self.depth = delays, depth
        self.in_flight: dict[int, int] = {}
        self.tick = 0
        self.render_s: list = []

    def submit(self, i, angle_rad, seed):
        if len(self.in_flight) >= self.depth:
            return False
        self.in_flight[i] = self.tick + self.delays.get(i, 1)
        return True

    def results(self):
        self.tick += 1
        done = [i for i, t in self.in_flight.items() if t <= self.tick]
        for i in done:
            del self.in_flight[i]
        return [(i, b"jpeg%d" % i) for i in done]

    def close(self):
        pass


def test_late_frames_are_marked_and_busy_ones_dropped_and_counted():
    # 30 frames/s, 40 ms latency, 5 ms ticks: frame i exposed at round(i * 33.3) ms, due 40 ms later
    emu = lockstep_emulator("position", camera=CameraSpec(mode="render", scale=0.5))
    # one frame in flight; frame 1 takes 12 ticks (60 ms: 20 ms late, and frame 2 at 67 ms cannot be handed
    # over), frame 3 20 ticks (60 ms late; frames 4 and 5 cannot be handed over)
    emu.worker = SlowWorker({1: 12, 3: 20}, depth=1)
    reader, got = FrameReader(), []
    for _ in range(60):  # 300 ms
        got += [(h, img, emu.dev.tick_start_us) for h, img in reader.feed(emu._camera())]
        emu.dev.tick(emu.bench.tick(emu.dev.valves, emu.tick_s, emu.dev.config.samples_per_tick))
    st = emu.camera_stats
    idx = [h["i"] for h, _, _ in got]
    late = {h["i"]: h["late_us"] for h, _, _ in got if "late_us" in h}
    assert set(late) == {1, 3} and st["delivered_late"] == 2
    assert {2, 4, 5}.isdisjoint(idx) and st["dropped_busy"] >= 3
    assert st["captured"] == st["delivered"] + st["dropped_busy"] + len(emu._cam_pending) + len(emu._cam_waiting)
    for h, img, sent_us in got:
        due = h["t_us"] + 40_000
        assert img == b"jpeg%d" % h["i"] and h["scale"] == 0.5
        # on time: at the first tick start at or after its due time; late: marked with how late it went out
        assert sent_us - due == late.get(h["i"], sent_us - due) and (h["i"] in late or 0 <= sent_us - due < 5000)
    # the header's count of dropped frames only grows, and the last one counts every index never sent
    counts = [h["dropped"] for h, _, _ in got]
    assert counts == sorted(counts) and counts[-1] == sum(j not in idx for j in range(max(idx)))


def test_rendered_frames_are_measured_by_the_host_and_the_latest_is_kept(tmp_path):
    emu = lockstep_emulator("position", camera=CameraSpec(mode="render", scale=0.5, seed=2))
    doc = run_experiment(open_links("lockstep", lockstep=emu), "position", tmp_path, duration_s=1.2)
    cam = pd.read_csv(tmp_path / "camera.csv")
    # 30 frames/s over the run, every one measured (the switching law on the measured tip, up to about 15 deg)
    assert len(cam) >= 30 and cam["ok"].all() and doc["metrics"]["camera_missing"] == 0
    # the age the host logs: the 40 ms latency rounded up to the device's 5 ms tick (the frames from before
    # the run, while the host connected and armed, are not the run's)
    assert cam["age_us"].between(40_000, 45_000).all() and cam["i"].min() > 0
    frame = json.loads((tmp_path / "frame.json").read_text())
    assert frame["ok"] and len(frame["centreline_px"]) > 10 and frame["jpeg_base64"].startswith("/9j/")
    u, v = zip(*frame["centreline_px"])
    assert 0 <= min(u) and max(u) < 400 and 0 <= min(v) and max(v) < 300
