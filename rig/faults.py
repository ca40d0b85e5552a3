"""Faults the emulator injects (``hea rig emulate --corrupt ... --leak ...``).

Link faults act on whole frames of either direction (split at the 0x00 delimiter): ``corrupt`` flips one
random bit of a frame with that probability, ``loss`` drops a frame with that probability; ``silence``
drops every host frame for a while (the host stalls), ``disconnect`` stops the link both ways for good (the
cable is pulled). Bench faults: the actuator sensor ``stuck`` at its reading or with an ``offset``, a
``leak`` out of the tube, an ``overpressure`` (the tube is squeezed to 1.25 x the trip limit from outside
the valves). Times are seconds after the device was first armed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hea_core.errors import ParameterError

LINK_FAULTS = ("corrupt", "loss")
TIMED_FAULTS = ("silence", "stuck", "offset", "disconnect", "leak", "overpressure")


@dataclass(frozen=True)
class FaultPlan:
    """Rates (0..1 per frame) and times (s after the first ARM); None: not injected.

    ``silence_s``: (start, duration); ``offset``: (start, Pa); ``leak``: (start, m^3/s at 100 kPa).
    """

    corrupt: float = 0.0
    loss: float = 0.0
    silence_s: tuple[float, float] | None = None
    stuck_s: float | None = None
    offset: tuple[float, float] | None = None
    disconnect_s: float | None = None
    leak: tuple[float, float] | None = None
    overpressure_s: float | None = None
    seed: int = 0

    def validate(self) -> FaultPlan:
        for name in LINK_FAULTS:
            v = getattr(self, name)
            if not (math.isfinite(v) and 0.0 <= v <= 1.0):
                raise ParameterError(name, v, "a probability per frame in [0, 1]")
        for name in ("stuck_s", "disconnect_s", "overpressure_s"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v >= 0):
                raise ParameterError(name, v, ">= 0 s after arming")
        for name in ("silence_s", "offset", "leak"):
            v = getattr(self, name)
            if v is not None and not (len(v) == 2 and all(math.isfinite(x) for x in v) and v[0] >= 0):
                raise ParameterError(name, v, "START:VALUE with START >= 0 s after arming")
        return self

    def to_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v not in (None, 0.0)}

    @property
    def any(self) -> bool:
        return bool(self.to_dict().keys() - {"seed"})


class FrameFilter:
    """Applies the link faults to one direction of a byte stream, frame by frame; counts what it did."""

    def __init__(self, corrupt: float, loss: float, rng: np.random.Generator):
        self.corrupt, self.loss, self.rng = corrupt, loss, rng
        self._buf = bytearray()
        self.corrupted = self.dropped = self.passed = 0

    def __call__(self, data: bytes, drop_all: bool = False) -> bytes:
        if not (self.corrupt or self.loss or drop_all):
            return data
        self._buf += data
        out = bytearray()
        while True:
            end = self._buf.find(b"\0")
            if end < 0:
                return bytes(out)
            frame = bytearray(self._buf[: end + 1])
            del self._buf[: end + 1]
            if drop_all or (self.loss and self.rng.random() < self.loss):
                self.dropped += 1
                continue
            if self.corrupt and self.rng.random() < self.corrupt:
                i = int(self.rng.integers(0, len(frame)))
                frame[i] ^= 1 << int(self.rng.integers(0, 8))
                self.corrupted += 1
            else:
                self.passed += 1
            out += frame


def parse_pair(text: str, flag: str, unit: str) -> tuple[float, float]:
    """``START:VALUE`` (seconds, then ``unit``) of a timed fault option."""
    parts = str(text).split(":")
    try:
        a, b = (float(x) for x in parts)
    except ValueError:
        raise ParameterError(flag, text, f"START_s:VALUE_{unit}, e.g. 1.0:20") from None
    return a, b
