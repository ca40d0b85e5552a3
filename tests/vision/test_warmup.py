"""vision.warmup.warm_up leaves nothing of vision to compile: after it, measuring, rendering and tracking
add no compiled signature to any kernel (run in a fresh interpreter, so earlier tests do not hide a gap)."""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = r"""
import importlib, json, math, pkgutil, sys, tempfile
from pathlib import Path

import cv2
import numpy as np
from numba.core.dispatcher import Dispatcher

import vision

mods = [importlib.import_module(f"vision.{m.name}") for m in pkgutil.iter_modules(vision.__path__)]
kernels = {
    f"{mod.__name__}.{n}": o
    for mod in mods
    for n, o in vars(mod).items()
    if isinstance(o, Dispatcher) and o.py_func.__module__ == mod.__name__
}


def signatures():
    return {k: sorted(str(s) for s in d.signatures) for k, d in kernels.items()}


from vision.warmup import warm_up

warm_up()
warm = signatures()

# what vision does besides: both renderer qualities, every score mode, tracking, the camera in the loop
from vision import arcfit, centreline
from vision.measure import draw_overlay, measure
from vision.render import Scene, _finish, render_board_view
from vision.rig import make_sensor, render_angle, render_centreline, synthetic_rig
from vision.video import track

rig = synthetic_rig()
kw = rig.measure_kwargs()
scene = Scene(rig.calib, 1)  # the kernels' argument types do not depend on the supersampling
frames = []
for a, jq in ((0.0, None), (45.0, 92), (-40.0, None), (170.0, 92)):
    img, _ = render_angle(rig, math.radians(a), scene, seed=3, jpeg_quality=jq)
    m = measure(img, rig.calib, **kw)
    draw_overlay(img, m, rig.calib, rig.plane_offset_mm)
    measure(img, rig.calib, model=m.model, step_px=2, **kw)
    measure(img, rig.calib, color="0,100,50:25,255,255", **kw)
    frames.append(img)
bg = _finish(np.repeat(scene.bg[:, :, None], 3, axis=2) * 255.0, 0.8, 2.0, None, 99)
measure(frames[1], rig.calib, background=bg, **kw)
x = np.linspace(0.0, 0.15, 50)
render_centreline(rig, x, 0.2 * x**2, scene=scene)
with tempfile.TemporaryDirectory() as d:
    for i, img in enumerate(frames):
        cv2.imwrite(str(Path(d) / f"f{i}.png"), img)
    track(d, rig.calib, progress=False, **kw)
make_sensor(rig, scene)(0.01, {"angle_rad": 0.5})
render_board_view(rig.calib, supersample=1)
t = np.linspace(0.0, 1.0, 30)
for f in (arcfit.kasa_fit, arcfit.hyper_fit, arcfit.geometric_fit):
    f(np.cos(t), np.sin(t))
arcfit.geometric_fit(np.cos(t), np.sin(t), init=arcfit.hyper_fit(np.cos(t), np.sin(t)), iterations=4)
centreline.fit_edge(list(np.linspace(-4, 4, 20)), list(np.linspace(200, 10, 20)))
print(json.dumps({"warm": warm, "after": signatures()}))
"""


def test_nothing_left_to_compile_after_warm_up():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    warm, after = got["warm"], got["after"]
    assert len(warm) >= 30  # every kernel of vision is in the list (the walker found them)
    added = {k: sorted(set(after[k]) - set(warm[k])) for k in after if set(after[k]) - set(warm[k])}
    assert added == {}
    # the kernels called from Python are warm (kernels only called by other kernels are compiled into them)
    assert all(warm[k] for k in ("vision.centreline.march", "vision.plane.end_lines", "vision.render._raycast"))
