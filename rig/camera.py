"""The camera side channel: frames of the tube with their device capture time, emulated and read.

Wire format (a second byte stream beside the device's, a named pipe in the emulator)::

    b"HEAC" | header_len u32 | header (JSON, UTF-8) | image_len u32 | image (JPEG, may be empty)

The header holds ``i`` (frame index), ``t_us`` (device time of the exposure, us, not wrapped) and, from an
``ideal`` camera, ``tip_y_m``: the true tip y plus Gaussian noise (``noise_m`` RMS; 0.1 mm assumed as
control's ideal camera assumes). A ``render`` camera sends the JPEG of the tube rendered by
:mod:`vision.render` on the documented synthetic rig (:func:`vision.rig.synthetic_rig`), its camera at
``scale`` of 800x600 (header ``scale``), and the host measures it (:func:`vision.measure.measure`). A frame
the emulator renders too slowly for its latency is sent when it is done, marked ``late_us`` (how late; the
host logs it but does not control on it), one it could not start rendering is dropped: the header's
``dropped`` counts those before it, and the index ``i`` skips them.

Geometry of a rendered frame (the relation :mod:`hea.vision_loop` states): the drive's tip is the
strain-limiting layer's, an arc of length L and angle theta; the camera sees the tube's axis, r_o on the
outside of the bend: ``axis = layer + r_o (sin phi, -cos phi) + (0, r_o)`` (phi the tangent angle, clamp at
the origin), so a measured axis tip maps back by ``y_layer = y_axis - r_o (1 - cos theta)``.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass

import numpy as np

from hea_core.errors import ParameterError

MAGIC = b"HEAC"
_U32 = struct.Struct("<I")
MODES = ("ideal", "render", "off")
MAX_HEADER = 4096
MAX_IMAGE = 8 << 20
#: the emulator's render camera: 400x300 px, one ray a pixel (a quarter of the 800x600 frame's rays), the
#: largest that renders within the 33 ms frame period here; the host measures its tip y to 0.9 mm (95th
#: percentile, against 0.2 mm at 800x600; perf/RESULTS.md, rig)
RENDER_SCALE = 0.5
#: the synthetic rig's camera (vision.rig.synthetic_camera), which ``scale`` resamples
FULL_SIZE_PX = (800, 600)


@dataclass(frozen=True)
class CameraSpec:
    """Rate (frames/s), latency from exposure to delivery (s), mode, the ideal camera's noise (m RMS) and
    the render camera's resolution (a fraction of 800x600 giving whole pixels)."""

    mode: str = "ideal"
    fps: float = 30.0
    latency_s: float = 0.040
    noise_m: float = 0.1e-3
    seed: int = 0
    scale: float = RENDER_SCALE

    def validate(self) -> CameraSpec:
        if self.mode not in MODES:
            raise ParameterError("camera", self.mode, f"one of {', '.join(MODES)}")
        if not (math.isfinite(self.fps) and 0 < self.fps <= 200):
            raise ParameterError("camera_fps", self.fps, "in (0, 200] frames/s")
        for n in ("latency_s", "noise_m"):
            v = getattr(self, n)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(n, v, ">= 0")
        s, (w, h) = self.scale, FULL_SIZE_PX
        if not (
            math.isfinite(s) and 0.1 <= s <= 1 and abs(w * s - round(w * s)) < 1e-9 and abs(h * s - round(h * s)) < 1e-9
        ):
            raise ParameterError("camera_scale", s, f"in [0.1, 1], giving whole pixels of {w}x{h} (e.g. 0.5, 0.625, 1)")
        return self


def encode_frame(header: dict, image: bytes = b"") -> bytes:
    h = json.dumps(header, separators=(",", ":")).encode()
    return MAGIC + _U32.pack(len(h)) + h + _U32.pack(len(image)) + image


class FrameReader:
    """Splits the side channel's stream into ``(header, image)``; skips to the next magic after bad bytes."""

    def __init__(self) -> None:
        self._buf = bytearray()
        self.bad = 0

    def feed(self, data: bytes) -> list[tuple[dict, bytes]]:
        self._buf += data
        out = []
        while True:
            i = self._buf.find(MAGIC)
            if i < 0:
                del self._buf[: max(0, len(self._buf) - 3)]
                return out
            if i:
                self.bad += 1
                del self._buf[:i]
            if len(self._buf) < 8:
                return out
            (hl,) = _U32.unpack_from(self._buf, 4)
            if hl > MAX_HEADER:
                self.bad += 1
                del self._buf[:4]
                continue
            if len(self._buf) < 8 + hl + 4:
                return out
            (il,) = _U32.unpack_from(self._buf, 8 + hl)
            if il > MAX_IMAGE:
                self.bad += 1
                del self._buf[:4]
                continue
            end = 12 + hl + il
            if len(self._buf) < end:
                return out
            try:
                header = json.loads(bytes(self._buf[8 : 8 + hl]))
            except ValueError:
                header = None
            image = bytes(self._buf[12 + hl : end])
            del self._buf[:end]
            if isinstance(header, dict) and isinstance(header.get("t_us"), int):
                out.append((header, image))
            else:
                self.bad += 1


def layer_arc(angle_rad: float, length_m: float, n: int = 61):
    """Constant-curvature layer (x, y, phi) from the clamp, base frame (m, rad)."""
    s = np.linspace(0.0, length_m, n)
    k = angle_rad / length_m
    x = s * np.sinc(k * s / np.pi)
    y = s * np.sin(k * s / 2) * np.sinc(k * s / (2 * np.pi))
    return x, y, k * s


def axis_of_layer(x, y, phi, r_out_m: float):
    """The tube axis beside the layer (module docstring)."""
    return x + r_out_m * np.sin(phi), y - r_out_m * np.cos(phi) + r_out_m


def layer_tip_y(axis_tip_y_m: float, angle_rad: float, r_out_m: float) -> float:
    return float(axis_tip_y_m - r_out_m * (1.0 - math.cos(angle_rad)))
