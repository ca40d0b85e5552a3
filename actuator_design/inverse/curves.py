"""The chosen design's curves for figures: its tip path over the pressure ramp and its layer line.

Both from the reduced model (:func:`actuator_design.evaluate.evaluate`), in the design.json tip frame
(the strain-limiting layer: origin at its base, x along the straight tube, y toward the bending side).
The layer line at pressure p is the piecewise constant-curvature curve of the segments
(:func:`actuator_design.kinematics.pose_from_segments` evaluated on the way along each segment: the
first k segments whole, the (k+1)-th up to the fraction s of its current length and angle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.evaluate import evaluate
from actuator_design.kinematics import pose_from_segments


@dataclass
class LayerShape:
    """The layer line at one pressure: reference arc length ``s`` (m, 0..L), position ``x, y`` (m), tangent
    angle ``phi`` (rad) and curvature ``kappa`` (1/m, 0 on extending segments); the form
    :func:`actuator_design.meshes.bend` takes as ``shape``."""

    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    phi: np.ndarray
    kappa: np.ndarray


def layer_shape(design, pressure_Pa: float, model=None, n_per_segment: int = 24) -> LayerShape:
    """The layer line of ``design`` at ``pressure_Pa`` (module docstring), base to tip."""
    r = evaluate(design, np.array([float(pressure_Pa)]), model=model, force=False)
    lengths, angles = r.segment_length_m[:, 0], r.segment_angle_rad[:, 0]
    s0 = 0.0
    S, X, Y, PHI, K = [0.0], [0.0], [0.0], [0.0], [0.0]
    for k, seg in enumerate(design.segments):
        f = np.linspace(0.0, 1.0, n_per_segment + 1)[1:]
        Ls = np.vstack([np.repeat(lengths[:k, None], f.size, 1), lengths[k] * f[None, :]])
        ts = np.vstack([np.repeat(angles[:k, None], f.size, 1), angles[k] * f[None, :]])
        x, y, th = pose_from_segments(Ls, ts)
        S += list(s0 + seg.length_m * f)
        X += list(np.atleast_1d(x))
        Y += list(np.atleast_1d(y))
        PHI += list(np.atleast_1d(th))
        K += [angles[k] / seg.length_m] * f.size
        s0 += seg.length_m
    K[0] = K[1]
    return LayerShape(*(np.asarray(v, float) for v in (S, X, Y, PHI, K)))


def layer_line(design, pressure_Pa: float, model=None) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` (m) along the layer at ``pressure_Pa``, base to tip."""
    sh = layer_shape(design, pressure_Pa, model)
    return sh.x, sh.y


def tip_path(design, p_max_Pa: float, model=None, n: int = 25) -> dict:
    """The model's tip over ``n`` pressures 0..p_max (units in the keys, for JSON)."""
    p = np.linspace(0.0, float(p_max_Pa), n)
    r = evaluate(design, p, model=model, force=False)
    ok = r.ok
    return {
        "pressure_kPa": (p[ok] / 1e3).tolist(),
        "tip_x_mm": (r.tip_x_m[ok] * 1e3).tolist(),
        "tip_y_mm": (r.tip_y_m[ok] * 1e3).tolist(),
        "angle_deg": np.degrees(r.angle_rad[ok]).tolist(),
    }


def curves(design, p_max_Pa: float, model=None) -> dict:
    """Tip path over 0..p_max and the layer line at p_max (mm)."""
    x, y = layer_line(design, p_max_Pa, model)
    return {
        "tip_path": tip_path(design, p_max_Pa, model),
        "layer_line": {"pressure_kPa": p_max_Pa / 1e3, "x_mm": (x * 1e3).tolist(), "y_mm": (y * 1e3).tolist()},
    }
