"""The Vision page's actions: ``hea vision render``, ``calibrate``, ``measure``."""

from __future__ import annotations

import math
import os
import threading
from pathlib import Path

import numpy as np

from hea.app.services.common import noop, strip_prefix
from hea_core.errors import InputError, ParameterError
from vision.calibration import calibrate as find_calibration
from vision.calibration import load_calibration
from vision.measure import draw_overlay, measure
from vision.render import Scene
from vision.rig import Rig, check_bend_angle, synthetic_rig
from vision.video import frames, read_image, track


def rig():
    """The documented synthetic rig (vision.rig): camera, board pose, actuator placement."""
    return synthetic_rig()


_SCENES: dict = {}
_SCENE_LOCK = threading.Lock()


def rig_scene(supersample: int = 3) -> Scene:
    """The rig camera's :class:`vision.render.Scene` (its ray map: seconds to build, then reused; a render
    changes nothing in it)."""
    with _SCENE_LOCK:
        sc = _SCENES.get(int(supersample))
        if sc is None:
            sc = _SCENES[int(supersample)] = Scene(rig().calib, int(supersample))
    return sc


def render_frame(
    angle_deg: float, seed: int = 0, supersample: int = 3, calib=None, placement: dict | None = None
) -> tuple[np.ndarray, dict]:
    """``hea vision render --angle-deg A [--seed S] [--calib CAM] [--base-mm ...] --json``: (BGR image, truth).

    Without ``calib`` the synthetic rig's camera (800x600); with one (an uploaded calibration) its camera,
    as the CLI's ``--calib`` does, so the frame has the size and lens the measurement then assumes.
    ``placement`` (``base_mm``, ``axis_deg``, ``plane_offset_mm``, ``length_mm``, ``radius_mm``) overrides
    the rig's actuator placement, as the CLI's options of those names.
    """
    try:
        a = float(angle_deg)
    except (TypeError, ValueError):
        raise ParameterError("angle_deg", angle_deg, "a number of degrees") from None
    if not math.isfinite(a):
        raise ParameterError("angle_deg", angle_deg, "a finite number of degrees")
    r0 = rig()
    pl = dict(placement or {})
    r = Rig(
        r0.calib if calib is None else calib,
        tuple(pl.get("base_mm", r0.base_mm)),
        float(pl.get("axis_deg", r0.axis_deg)),
        float(pl.get("plane_offset_mm", r0.plane_offset_mm)),
        float(pl.get("length_mm", r0.length_mm)),
        float(pl.get("radius_mm", r0.radius_mm)),
        r0.color_bgr,
    )
    check_bend_angle(np.radians(a), r.length_mm, r.radius_mm, name="angle_deg")
    opts = dict(blur_px=0.8, noise_dn=2.0, jpeg_quality=92, seed=int(seed), color_bgr=r.color_bgr)
    scene = rig_scene(supersample) if calib is None else _scene_of(calib, supersample)
    P, T = r.arc_centreline(np.radians(a))
    img, truth = scene.render(P, r.radius_mm, tangents=T, **opts)
    truth.update(
        {
            "generator": "hea vision render (vision.render, ray-cast)",
            "seed": int(seed),
            "options": {k: v for k, v in opts.items() if k != "color_bgr"},
        }
    )
    return img, truth


def _scene_of(calib, supersample: int) -> Scene:
    """The :class:`Scene` of an uploaded calibration, built once per calibration content."""
    import json

    key = (json.dumps(calib.to_dict(), sort_keys=True, default=str), int(supersample))
    with _SCENE_LOCK:
        sc = _SCENES.get(key)
        if sc is None:
            if len(_SCENES) > 8:  # a few calibrations per session; each holds a ray map
                _SCENES.pop(next(k for k in _SCENES if isinstance(k, tuple)), None)
            sc = _SCENES[key] = Scene(calib, int(supersample))
    return sc


def calibrate(paths, pattern=(9, 6), square_mm=25.0, display_root=None, progress=noop):
    """``hea vision calibrate IMAGES --pattern CxR --square-mm S``: the :class:`vision.calibration.Calibration`."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no chessboard images uploaded", column="images")
    progress(None, f"finding corners in {len(paths)} images and calibrating")
    calib = find_calibration(paths, tuple(int(v) for v in pattern), float(square_mm))
    if display_root is not None:
        prefix = str(Path(display_root)) + os.sep
        calib.views = strip_prefix(calib.views, prefix)
        calib.reference = strip_prefix(calib.reference, prefix)
    return calib


def calibration_from_file(path):
    """A calibration JSON file (``hea vision calibrate --out``), validated."""
    return load_calibration(path)


def _placement(base_mm, axis_deg, plane_offset_mm, length_mm, radius_mm) -> tuple:
    """The actuator's placement and size as the measurement takes them (the CLI's --base-mm ... --radius-mm)."""
    return tuple(base_mm), float(axis_deg), float(plane_offset_mm), float(length_mm), float(radius_mm)


def measure_image(image, calib, base_mm, axis_deg, plane_offset_mm, length_mm=170.0, radius_mm=8.0, where="image"):
    """``hea vision measure IMAGE --json`` for an image (path or BGR array): (Measurement, overlay image)."""
    img = read_image(image) if isinstance(image, (str, Path)) else image
    m = measure(
        img, calib, *_placement(base_mm, axis_deg, plane_offset_mm, length_mm, radius_mm),
        color=None, background=None, where=str(where),
    )  # fmt: skip
    return m, draw_overlay(img, m, calib, float(plane_offset_mm))


def track_video(
    path, calib, base_mm, axis_deg, plane_offset_mm, length_mm=170.0, radius_mm=8.0, fps=30.0, progress=noop
):
    """``hea vision measure VIDEO --json``: (per-frame records as the CLI prints them, track frame, stats,
    overlay of the first frame)."""

    def on_frame(done, total):
        progress(None if not total else done / total, f"frame {done}" + (f" of {total}" if total else ""))

    df, ms, stats = track(
        path,
        calib,
        *_placement(base_mm, axis_deg, plane_offset_mm, length_mm, radius_mm),
        fps=float(fps),
        progress=False,
        on_frame=on_frame,
    )
    doc = [{"frame": int(r.frame), "time_s": float(r.time_s), **m.to_dict()} for r, m in zip(df.itertuples(), ms)]
    overlay = None
    if ms:
        for _, _, img, _ in frames(path, float(fps)):
            if img is not None:
                overlay = draw_overlay(img, ms[0], calib, float(plane_offset_mm))
            break
    return doc, df, stats, overlay


def parse_pair(text, name) -> tuple[float, float]:
    """``"70,50"`` -> (70.0, 50.0), as the CLI's ``--base-mm``."""
    try:
        a, b = (float(v) for v in str(text).replace("x", ",").split(","))
    except ValueError:
        raise ParameterError(name, text, "two numbers, e.g. 9x6 or 70,50") from None
    return a, b
