"""Rendered camera frames of the emulated tube and their measurement (:mod:`vision` on the synthetic rig).

The geometry between the drive's layer tip and the tube axis the camera sees is in :mod:`rig.camera`.
Imported only by a ``render`` camera (loading vision's kernels takes seconds).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from rig.camera import axis_of_layer, layer_arc, layer_tip_y
from vision.measure import measure
from vision.render import Scene
from vision.rig import board_to_base, render_centreline, synthetic_rig


class Renderer:
    """Renders the emulated tube on the synthetic rig and measures frames (the host's side)."""

    def __init__(self, length_m: float = 0.17, r_out_m: float = 0.008):
        self.rig = synthetic_rig()
        self.scene = Scene(self.rig.calib, 1)
        self.length_m, self.r_out_m = length_m, r_out_m
        self._model = None

    def jpeg(self, angle_rad: float, seed: int) -> bytes:
        ax, ay = axis_of_layer(*layer_arc(angle_rad, self.length_m), self.r_out_m)
        img, _ = render_centreline(self.rig, ax, ay, self.scene, seed=int(seed) % (2**32))
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 90])
        return buf.tobytes()

    def measure(self, image: bytes):
        """(tip_y_m of the layer or None, measurement dict) of a JPEG frame."""
        img = cv2.imdecode(np.frombuffer(image, np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            return None, {"ok": False, "flags": ["undecodable"]}
        m = measure(img, self.rig.calib, model=self._model, **self.rig.measure_kwargs())
        if self._model is None and m.ok:
            self._model = m.model
        if not m.ok:
            return None, m.to_dict()
        y_axis = board_to_base(m.tip_x_mm, m.tip_y_mm, self.rig)[1]
        return layer_tip_y(y_axis, math.radians(m.angle_deg), self.r_out_m), m.to_dict()
