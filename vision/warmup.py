"""Load, or compile the first time, every compiled kernel of vision, so later calls run at full speed.

The kernels are cached on disk (numba ``cache=True``, in ``__pycache__`` or in ``NUMBA_CACHE_DIR``):
compiling them all takes about a minute on one core, loading them afterwards about a second. A process
that measures video or runs a closed loop may call :func:`warm_up` first so that no frame pays for it;
the test suite does it once per run (``tests/conftest.py``).

What is run: one rendered frame of the synthetic rig (:mod:`vision.render`'s ray caster) measured by
:func:`vision.measure.measure` (the march, edge fits and end crossing of :mod:`vision.centreline`, the
geometry of :mod:`vision.plane`, the circle fits of :mod:`vision.arcfit`), then the public entry points
that are compiled for their own argument types (:func:`vision.centreline.fit_edge`,
:func:`vision.centreline.sample_points`, :func:`vision.arcfit.geometric_fit` from a given start).
``tests/vision/test_warmup.py`` checks that afterwards nothing in vision compiles again.
"""

from __future__ import annotations

import math

import numpy as np

from vision.arcfit import geometric_fit, hyper_fit
from vision.centreline import fit_edge, sample_points
from vision.measure import measure
from vision.render import Scene
from vision.rig import render_angle, synthetic_rig


def warm_up() -> None:
    """Compile (first call in a fresh cache) or load every vision kernel for the types vision uses."""
    rig = synthetic_rig()
    # one ray per pixel: the same kernels as the default 2 x 2, a quarter of the rays to set up
    scene = Scene(rig.calib, 1)
    img, _ = render_angle(rig, math.radians(60.0), scene, seed=0)
    m = measure(img, rig.calib, **rig.measure_kwargs())
    bg = np.zeros((1, 1, 3), np.float32)
    sample_points(img, bg, m.model.mode, np.asarray(m.model.w, float), np.zeros((1, 2)))
    xi = np.linspace(-4.0, 4.0, 33)
    fit_edge(xi, np.where(xi > 0, 20.0, 200.0))
    s = np.linspace(0.0, 1.0, 12)
    x, y = np.sin(s), 1.0 - np.cos(s)
    geometric_fit(x, y, init=hyper_fit(x, y))
