"""Vision in the loop: a camera sensor for :func:`control.controllers.position.run_position` that renders the simulated
actuator with :mod:`vision.render` and measures it with :func:`vision.measure.measure`.

Geometry. The design's and the drive's tip is the tip of the inextensible strain-limiting layer (an arc of
length L from the layer's base point, ``actuator_design.kinematics``). The camera sees the tube, whose axis
runs r_o beside the layer on the outside of the bend, so at bending angle theta (layer radius R = L/theta)
the axis is an arc of radius R + r_o and length L + r_o theta, starting r_o below the layer's base. In the
axis-base frame (the clamp, ``rig.base_mm``) the two tips differ by

    axis_tip - layer_tip = r_o (sin theta, 1 - cos theta)                                    (exact)

Under self-weight (and payload) the layer is an elastica, not an arc: :class:`ShapeLibrary` precomputes the
design's equilibrium shapes (``actuator_design.elastica.shapes``) on the design file's pressure grid and
interpolates the one whose tip angle matches the drive's true tip angle; the axis is then the offset curve
``layer + r_o (sin phi, -cos phi)`` (phi the layer's tangent angle), the same relation in general form.

The sensor renders that axis, measures the frame, maps the measured end-face centre from board mm back to
the axis-base frame and returns the layer tip's y with the *measured* angle, so the controller receives
what a real camera would give it, with the vision pipeline's own errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import ModelError


def axis_centreline(angle_rad: float, length_m: float, r_out_m: float, n: int = 121):
    """Tube-axis centreline (x, y) in the axis-base frame (m) for a layer bent to ``angle_rad``."""
    s = np.linspace(0.0, 1.0, int(n))
    th = float(angle_rad)
    if abs(th) < 1e-9:
        return length_m * s, np.zeros_like(s)
    Ra = length_m / th + r_out_m
    phi = th * s
    return Ra * np.sin(phi), Ra * (1.0 - np.cos(phi))


def axis_offset(x, y, phi, r_out_m):
    """Tube-axis curve of a layer curve (x, y, tangent angle phi; layer-base frame), in the axis-base frame.

    The axis lies r_o on the outer side of the bend: ``axis = layer + r_o (sin phi, -cos phi)``, which at
    the base (phi = 0) is (0, -r_o); shifting by +r_o in y puts the clamp at the origin.
    """
    x, y, phi = (np.asarray(v, dtype=float) for v in (x, y, phi))
    return x + r_out_m * np.sin(phi), y - r_out_m * np.cos(phi) + r_out_m


@dataclass
class ShapeLibrary:
    """Layer shapes of one design on a pressure grid, looked up by the tip's tangent angle.

    Built by :meth:`from_design_file`; ``centreline(angle_rad)`` returns the axis curve (axis-base frame).
    The angle rises with pressure over the whole table; the tip's y does not (it peaks where the tube has
    curled about 139 deg, 200 kPa for the FEM-corrected paper tube, and falls beyond), so a lookup by tip
    y would render a shape of the other branch.
    """

    pressure_Pa: np.ndarray
    x: np.ndarray  # (n_p, n_s) layer x (m)
    y: np.ndarray  # (n_p, n_s) layer y (m)
    phi: np.ndarray  # (n_p, n_s) tangent angle (rad)
    r_out_m: float

    def __post_init__(self):
        th = np.asarray(self.phi)[:, -1]
        if len(th) < 2 or np.any(np.diff(th) <= 0):
            raise ModelError(
                f"the design's shapes: expected >= 2 whose tip angle rises with pressure, got {len(th)} "
                f"with tip angles {np.round(np.degrees(th), 2).tolist()} deg"
            )

    @classmethod
    def from_design_file(cls, path, payload_kg: float = 0.0) -> ShapeLibrary:
        from actuator_design.designfile import load_design
        from actuator_design.elastica import shapes

        doc = load_design(path)
        # an absent or empty payload_tables means the unloaded tables alone
        tables = doc.doc.get("payload_tables") or {"0": doc.doc["tables"]}
        key = min(tables, key=lambda k: abs(float(k) - payload_kg))
        table = tables[key]
        p = np.asarray(table["pressure_Pa"], dtype=float)
        gravity = tuple(doc.doc.get("gravity", (0.0, -1.0)))
        sh, ok = shapes(doc.design, p, float(key), gravity=gravity)
        p = p[ok]
        rows = [s for s in sh if s is not None]
        return cls(
            p,
            np.array([r.x for r in rows]),
            np.array([r.y for r in rows]),
            np.array([r.phi for r in rows]),
            float(doc.design.r_out_m),
        )

    def centreline(self, angle_rad: float):
        """Axis curve (x, y) in the axis-base frame for the shape whose layer tip angle is ``angle_rad``
        (linear between the two neighbouring shapes of the grid, held at its ends)."""
        th = self.phi[:, -1]
        j = float(np.interp(angle_rad, th, np.arange(len(th))))
        j0 = int(np.clip(np.floor(j), 0, len(th) - 2))
        w = j - j0
        x = (1 - w) * self.x[j0] + w * self.x[j0 + 1]
        y = (1 - w) * self.y[j0] + w * self.y[j0 + 1]
        phi = (1 - w) * self.phi[j0] + w * self.phi[j0 + 1]
        return axis_offset(x, y, phi, self.r_out_m)


def layer_tip_y_from_axis(axis_tip_y_m: float, angle_rad: float, r_out_m: float) -> float:
    """Layer tip y (m, layer-base frame) from a measured axis tip y (axis-base frame) and angle."""
    return float(axis_tip_y_m - r_out_m * (1.0 - math.cos(angle_rad)))


@dataclass
class VisionSensor:
    """``sensor(t, state) -> tip_y_m | None`` that renders and measures one frame per call.

    Parameters
    ----------
    rig : vision.rig.Rig
        Camera, board pose and actuator placement.
    length_m, r_out_m : float
        The design's length and outer radius (m).
    supersample : int
        Renderer supersampling (2 is the ground-truth quality used in vision's accuracy benchmark).
    noise_dn, blur_px, jpeg_quality : rendering realism (camera noise in grey levels, optics blur, codec).
    seed : int
        Seed of the first frame's noise; each frame uses ``seed + frame index`` (synthetic images).
    keep_frames : int
        How many frames (evenly spread over the run, by call index) keep their image for the report.
    """

    rig: object
    length_m: float
    r_out_m: float
    shapes: ShapeLibrary | None = None
    supersample: int = 2
    noise_dn: float = 2.0
    blur_px: float = 0.8
    jpeg_quality: int = 90
    seed: int = 20261213
    keep_every: int = 60
    on_frame: object = None  # called with no argument after each frame (a progress bar's update)
    records: list = field(default_factory=list)
    kept: list = field(default_factory=list)
    _scene: object = field(default=None, repr=False)
    _model: object = field(default=None, repr=False)
    _last_angle: float = field(default=0.0, repr=False)

    def __post_init__(self):
        from vision.render import Scene

        self._scene = Scene(self.rig.calib, int(self.supersample))

    def __call__(self, t: float, state: dict):
        from hea_core.errors import InputError
        from vision.measure import measure
        from vision.rig import board_to_base, render_centreline

        i = len(self.records)
        angle = float(state["angle_rad"])
        if self.shapes is not None:
            x, y = self.shapes.centreline(angle)
        else:
            x, y = axis_centreline(angle, self.length_m, self.r_out_m)
        t0 = time.perf_counter()
        img, truth = render_centreline(
            self.rig,
            x,
            y,
            scene=self._scene,
            seed=self.seed + i,
            noise_dn=self.noise_dn,
            blur_px=self.blur_px,
            jpeg_quality=self.jpeg_quality,
        )
        t1 = time.perf_counter()
        kw = self.rig.measure_kwargs()
        # the axis is longer than L by r_o * theta; the previous frame's angle is the tracker's prior
        kw["length_mm"] = self._axis_length_mm(self._last_angle)
        try:
            # the colour model is learnt on the first frame and reused: a real camera's "detect once"
            m = measure(img, self.rig.calib, model=self._model, **kw)
            if m.angle_deg is not None and "length_mismatch" in m.flags:
                # the prior is stale when the tube moved far since the last delivered frame (by 60 deg the
                # axis grows 8.4 mm, the check's 5 %): check the length again against this frame's own angle,
                # else the frame and every later one at the new angle would be withheld
                length = self._axis_length_mm(math.radians(m.angle_deg))
                if abs(length - kw["length_mm"]) > 1e-9:
                    kw["length_mm"] = length
                    m = measure(img, self.rig.calib, model=m.model, **kw)
        except InputError as exc:  # no tube found: the frame is lost, the controller gets nothing
            m = None
            flags = f"lost: {exc}"
        t2 = time.perf_counter()
        rec = {
            "frame": i,
            "time_s": float(t),
            "true_tip_y_mm": float(state["tip_y_m"]) * 1e3,
            "true_angle_deg": math.degrees(angle),
            "render_ms": (t1 - t0) * 1e3,
            "measure_ms": (t2 - t1) * 1e3,
            "ok": bool(m is not None and m.ok),
            "flags": flags if m is None else ";".join(m.flags),
        }
        value = None
        if m is not None and self._model is None:
            self._model = m.model
        if m is not None and m.tip_x_mm is not None and m.tip_y_mm is not None and m.angle_deg is not None:
            ax, ay = board_to_base(m.tip_x_mm, m.tip_y_mm, self.rig)
            th = math.radians(m.angle_deg)
            y_layer = layer_tip_y_from_axis(ay, th, self.r_out_m)
            rec.update(
                measured_tip_y_mm=y_layer * 1e3,
                measured_angle_deg=m.angle_deg,
                tip_error_mm=y_layer * 1e3 - rec["true_tip_y_mm"],
                angle_error_deg=m.angle_deg - rec["true_angle_deg"],
            )
            if m.ok:  # a frame the measurement itself flags is not delivered: the controller waits
                value = y_layer
                self._last_angle = th
        rec["delivered"] = value is not None
        self.records.append(rec)
        if self.keep_every and i % self.keep_every == 0:
            self.kept.append((i, img, m))
        if self.on_frame is not None:
            self.on_frame()
        return value

    def _axis_length_mm(self, angle_rad: float) -> float:
        """The tube axis's length (mm) at layer angle ``angle_rad``: ``L + r_o theta`` (module docstring)."""
        return (self.length_m + self.r_out_m * float(angle_rad)) * 1e3

    def frame_table(self):
        """One row per frame (pandas DataFrame)."""
        import pandas as pd

        return pd.DataFrame(self.records)

    def error_stats(self) -> dict:
        """Vision's own error on the frames it delivered (mm, deg), how many it withheld, its timing (ms)."""
        df = self.frame_table()
        if df.empty or "tip_error_mm" not in df or not df["delivered"].any():
            return {"frames": int(len(df)), "frames_measured": 0}
        d = df[df["delivered"]]
        e = d["tip_error_mm"].to_numpy()
        a = d["angle_error_deg"].to_numpy()
        return {
            "frames": int(len(df)),
            "frames_measured": int(e.size),
            "frames_flagged": int((~df["delivered"]).sum()),
            "tip_y_error_mean_mm": float(e.mean()),
            "tip_y_error_rms_mm": float(np.sqrt(np.mean(e**2))),
            "tip_y_error_max_mm": float(np.abs(e).max()),
            "angle_error_rms_deg": float(np.sqrt(np.mean(a**2))),
            "render_ms_median": float(df["render_ms"].median()),
            "measure_ms_median": float(df["measure_ms"].median()),
        }
