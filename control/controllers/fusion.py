"""Kalman fusion of slow, delayed vision with the fast pressure-model tip estimate.

The model estimate ``y_m(t) = tip_y(p_hat(t))`` (the model-based controller's pressure estimate through
the static tip map) is available every controller tick but is biased (flow-factor errors, hysteresis).
The camera gives the true tip ``z`` of frame time ``t_f`` (plus noise) only after the processing latency
and the CAN delay. The filter's state is the bias ``b = y - y_m``, modelled as a random walk::

    b(t + h) = b(t) + w,   w ~ N(0, q h)                       (q in m^2/s)
    z(t_f)   = y_m(t_f) + b + v,   v ~ N(0, r)                 (r in m^2)

A delayed measurement is compared with the model estimate *at its own frame time* (kept in a short
history), so the delay does not enter the innovation; the fused estimate at any time is
``y_hat(t) = y_m(t) + b``, i.e. at the model's rate. This is the standard scalar Kalman filter on the bias
(the law: :func:`control.laws.kalman.kalman_update`); comparing a delayed measurement with the
model at its own frame time is exact when the bias does not change between frame time and arrival, and
the random-walk variance grows with the time since the last update.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from control.laws.kalman import kalman_update
from hea_core.errors import ParameterError


@dataclass
class BiasKalman:
    """Scalar Kalman filter of the model's tip bias (see the module docstring). State is explicit."""

    q_m2_per_s: float = (2e-3) ** 2
    r_m2: float = (0.3e-3) ** 2
    b: float = 0.0
    P: float = (20e-3) ** 2
    t_last: float = 0.0
    n_updates: int = field(default=0)
    gain: float = field(default=0.0)  # the last update's Kalman gain

    def __post_init__(self):
        for name in ("q_m2_per_s", "r_m2", "P"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "> 0")

    def update(self, t_now: float, z_m: float, y_model_at_frame_m: float) -> float:
        """Fuse a measurement ``z`` (m) of a frame whose model estimate was ``y_model_at_frame`` (m)."""
        self.b, self.P, self.gain = kalman_update(
            self.b, self.P, z_m, y_model_at_frame_m, self.q_m2_per_s, self.r_m2, t_now - self.t_last
        )
        self.t_last = t_now
        self.n_updates += 1
        return self.b

    def estimate(self, y_model_m: float) -> float:
        return y_model_m + self.b
