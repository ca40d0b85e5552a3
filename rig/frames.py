"""Rendered camera frames of the emulated tube and their measurement (:mod:`vision` on the synthetic rig).

The geometry between the drive's layer tip and the tube axis the camera sees is in :mod:`rig.camera`.
Imported only by a ``render`` camera (loading vision's kernels takes seconds).
"""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np

from rig.camera import axis_of_layer, layer_arc, layer_tip_y
from vision.measure import measure
from vision.render import Scene
from vision.rig import board_to_base, render_centreline, synthetic_rig


def scaled_rig(scale: float = 1.0):
    """The synthetic rig (:func:`vision.rig.synthetic_rig`) with its camera at ``scale`` of 800x600."""
    rig = synthetic_rig()
    return rig if scale == 1.0 else dataclasses.replace(rig, calib=rig.calib.scaled(scale))


class Renderer:
    """Renders the emulated tube on the synthetic rig and measures frames (the host's side).

    ``scale``: the camera's resolution as a fraction of the rig's 800x600 (the emulator's real-time camera:
    :data:`rig.camera.RENDER_SCALE`). One ray a pixel, the image JPEG-encoded once (quality 90)."""

    def __init__(self, length_m: float = 0.17, r_out_m: float = 0.008, scale: float = 1.0):
        self.rig = scaled_rig(scale)
        self.scale = scale
        self._scene = None
        self.length_m, self.r_out_m = length_m, r_out_m
        self._model = None

    @property
    def scene(self) -> Scene:
        # built on first render only: the host, which only measures, needs the calibration alone
        if self._scene is None:
            self._scene = Scene(self.rig.calib, 1)
        return self._scene

    def image(self, angle_rad: float, seed: int) -> np.ndarray:
        """The BGR frame of the tube at layer angle ``angle_rad`` (before JPEG)."""
        ax, ay = axis_of_layer(*layer_arc(angle_rad, self.length_m), self.r_out_m)
        img, _ = render_centreline(self.rig, ax, ay, self.scene, seed=int(seed) % (2**32), jpeg_quality=None)
        return img

    def jpeg(self, angle_rad: float, seed: int) -> bytes:
        ok, buf = cv2.imencode(".jpg", self.image(angle_rad, seed), [cv2.IMWRITE_JPEG_QUALITY, 90])
        return buf.tobytes()

    def measure(self, image: bytes):
        """(tip_y_m of the layer or None, measurement dict) of a JPEG frame; the dict adds the measured
        centreline and tip in the image's pixels (``centreline_px``, ``tip_px``) when it found them."""
        img = cv2.imdecode(np.frombuffer(image, np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            return None, {"ok": False, "flags": ["undecodable"]}
        m = measure(img, self.rig.calib, model=self._model, **self.rig.measure_kwargs())
        if self._model is None and m.ok:
            self._model = m.model
        d = m.to_dict()
        if m.centreline_px is not None:
            d["centreline_px"] = np.round(np.asarray(m.centreline_px, float), 2).tolist()
        if m.tip_px is not None:
            d["tip_px"] = [round(float(v), 2) for v in m.tip_px]
        if not m.ok:
            return None, d
        y_axis = board_to_base(m.tip_x_mm, m.tip_y_mm, self.rig)[1]
        return layer_tip_y(y_axis, math.radians(m.angle_deg), self.r_out_m), d
