"""The render camera's own process: frames ray cast beside the emulator's 5 ms device ticks.

Rendering a frame takes several device ticks (perf/RESULTS.md, rig), so in real time the emulator hands
each exposure (frame index, tube angle, noise seed) to this process and takes its JPEG back when done, at
most ``depth`` frames in flight; the tick loop never waits for a frame. The emulator sends a frame not back
by its delivery time when it is back, marked late, and drops (and counts) one it could not hand over because
``depth`` frames were still being rendered (:meth:`rig.emulator.Emulator._camera`).
"""

from __future__ import annotations

import multiprocessing
import time

from hea_core.errors import ModelError

#: frames in flight: the 40 ms latency spans more than one 33 ms frame period
DEPTH = 2


def _serve(conn, length_m: float, r_out_m: float, scale: float) -> None:
    from rig.frames import Renderer

    r = Renderer(length_m, r_out_m, scale)
    r.jpeg(0.0, 0)  # the scene and vision's kernels ready before the first exposure
    conn.send(("ready", 0.0))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        i, angle_rad, seed = msg
        t0 = time.perf_counter()
        img = r.jpeg(angle_rad, seed)
        conn.send((i, img, time.perf_counter() - t0))


class RenderWorker:
    """A process rendering frames of the emulated tube (:class:`rig.frames.Renderer`) on request."""

    def __init__(
        self, length_m: float, r_out_m: float = 0.008, scale: float = 1.0, depth: int = DEPTH, timeout_s=180.0
    ):
        # spawn: a fresh interpreter, not a fork of the emulator with its open ptys and numba state
        ctx = multiprocessing.get_context("spawn")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child, length_m, r_out_m, scale), daemon=True)
        self.proc.start()
        child.close()
        self.depth = depth
        self.in_flight: set[int] = set()
        self.render_s: list[float] = []
        if not self.conn.poll(timeout_s):
            self.close()
            raise ModelError(f"the render camera's process was not ready after {timeout_s:g} s")
        self.conn.recv()

    def submit(self, i: int, angle_rad: float, seed: int) -> bool:
        """Hand frame ``i`` over; False (nothing sent) while ``depth`` frames are still being rendered."""
        if len(self.in_flight) >= self.depth:
            return False
        self.conn.send((int(i), float(angle_rad), int(seed)))
        self.in_flight.add(int(i))
        return True

    def results(self) -> list[tuple[int, bytes]]:
        """The frames finished since the last call, ``(index, JPEG)``, without waiting."""
        out = []
        while self.conn.poll(0):
            i, img, dt = self.conn.recv()
            self.in_flight.discard(i)
            self.render_s.append(dt)
            out.append((i, img))
        return out

    def close(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.proc.join(2)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(2)
        self.conn.close()
