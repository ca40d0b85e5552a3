"""Prandtl-Ishlinskii hysteresis of tip position against pressure.

The paper's Fig. "System Hysteresis" shows that the tip position is not a function of the tube pressure
alone. We model this as a rate-independent Prandtl-Ishlinskii (PI) operator on the pressure, giving an
*effective* pressure that drives the design's static tip map (Brokate & Sprekels 1996, *Hysteresis and
Phase Transitions*, ch. 2; Kuhnen 2003 for its use in actuator compensation)::

    p_eff(t) = w0 p(t) + sum_i w_i F_{r_i}[p](t)
    F_r[p](t) = max(p(t) - r, min(p(t) + r, F_r[p](t-)))           play (backlash) operator, F_r(0) = 0

with thresholds ``r_i`` (Pa) and weights ``w_i >= 0``. With ``w0 + sum w_i = 1`` a large monotone stroke
has unit slope, so the loop sits beside the design's curve and its width is ``2 sum w_i r_i`` in pressure.
The output is linear in the weights, so they are identified from a measured (pressure, position) record by
non-negative least squares (:func:`fit_pi`).

Defaults (:func:`default_pi`) are assumed, not measured: thresholds 5, 10, 20, 40 kPa with weights
0.08 each and ``w0 = 0.68`` (loop width 2 * 0.08 * 75 kPa = 12 kPa of pressure); a measured loop can
replace them through :func:`fit_pi`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.optimize import nnls

from hea_core.errors import InputError, ParameterError


@njit(cache=True, inline="always")
def play_step(p, r, state):
    """The play operators after input ``p`` (Pa): ``state[i] <- max(p - r_i, min(p + r_i, state[i]))``."""
    for i in range(r.shape[0]):
        y = state[i]
        lo = p - r[i]
        hi = p + r[i]
        if y < lo:
            y = lo
        elif y > hi:
            y = hi
        state[i] = y


@njit(cache=True, inline="always")
def effective_pressure(p, w0, r, w, state):
    """``p_eff = w0 p + sum_i w_i F_ri[p]`` after input ``p`` (Pa); updates the play outputs ``state``."""
    play_step(p, r, state)
    out = w0 * p
    for i in range(r.shape[0]):
        out += w[i] * state[i]
    return out


@njit(cache=True)
def effective_run(p, w0, r, w, state, out):
    """:func:`effective_pressure` over the sequence ``p`` into ``out``."""
    for k in range(p.shape[0]):
        out[k] = effective_pressure(p[k], w0, r, w, state)


@njit(cache=True)
def play_run(p, r, state, out):
    """Play operators of thresholds ``r`` over the sequence ``p``; ``state`` is updated in place and
    ``out[k, i]`` receives operator i's output after sample k."""
    for k in range(p.shape[0]):
        play_step(p[k], r, state)
        for i in range(r.shape[0]):
            out[k, i] = state[i]


@dataclass(frozen=True)
class PIHysteresis:
    """A Prandtl-Ishlinskii operator: ``w0`` (-), thresholds ``r_Pa`` (Pa) and weights ``w`` (-)."""

    w0: float
    r_Pa: tuple
    w: tuple

    def __post_init__(self):
        r = np.asarray(self.r_Pa, dtype=float)
        w = np.asarray(self.w, dtype=float)
        if r.shape != w.shape or r.ndim != 1:
            raise ParameterError("r_Pa/w", (len(r), len(w)), "equal-length 1-D sequences")
        if np.any(~np.isfinite(r)) or np.any(r <= 0):
            raise ParameterError("r_Pa", r.tolist(), "finite and > 0")
        if np.any(~np.isfinite(w)) or np.any(w < 0) or not (np.isfinite(self.w0) and self.w0 >= 0):
            raise ParameterError("w", [self.w0] + w.tolist(), "finite and >= 0")
        object.__setattr__(self, "_r", np.ascontiguousarray(r))
        object.__setattr__(self, "_w", np.ascontiguousarray(w))

    @property
    def thresholds(self) -> np.ndarray:
        return np.asarray(self.r_Pa, dtype=float)

    @property
    def weights(self) -> np.ndarray:
        return np.asarray(self.w, dtype=float)

    def initial_state(self) -> np.ndarray:
        """Play-operator outputs of a virgin (never pressurised) tube: all zero."""
        return np.zeros(len(self.r_Pa))

    def advance(self, p_Pa: np.ndarray, state: np.ndarray) -> np.ndarray:
        """Effective pressure for the next samples ``p_Pa`` (contiguous float array, Pa), updating the play
        outputs ``state`` in place: :meth:`apply` without its checks and copies, for the control loop."""
        out = np.empty(p_Pa.shape[0])
        effective_run(p_Pa, float(self.w0), self._r, self._w, state, out)
        return out

    def apply(self, p_Pa, state=None):
        """Effective pressure (Pa) for a pressure sequence (Pa); returns ``(p_eff, final_state)``.

        ``state`` (the play outputs, Pa) is copied, not modified; ``None`` is the virgin state.
        """
        p = _as_sequence(p_Pa)
        st = self.initial_state() if state is None else np.array(state, dtype=float)
        return self.advance(p, st), st

    def to_dict(self) -> dict:
        return {"model": "prandtl-ishlinskii", "w0": self.w0, "r_Pa": list(self.r_Pa), "w": list(self.w)}


def default_pi() -> PIHysteresis:
    """The assumed default operator (see the module docstring)."""
    return PIHysteresis(0.68, (5e3, 10e3, 20e3, 40e3), (0.08, 0.08, 0.08, 0.08))


def no_hysteresis() -> PIHysteresis:
    """The identity: ``p_eff = p``."""
    return PIHysteresis(1.0, (1.0,), (0.0,))


def _as_sequence(p):
    p = np.ascontiguousarray(p, dtype=float)
    if p.ndim != 1 or p.size == 0 or not np.all(np.isfinite(p)):
        raise InputError("pressure sequence must be 1-D, non-empty and finite", column="pressure_Pa")
    return p


def fit_pi(p_Pa, p_eff_Pa, r_Pa=(5e3, 10e3, 20e3, 40e3)) -> PIHysteresis:
    """Identify the PI weights from a record of pressure and effective pressure (both Pa), virgin start.

    The effective pressure of a measured loop is the tip reading mapped back through the static tip map
    (for instance ``angle_rad`` -> pressure by the design's table). Weights by non-negative least squares
    on ``[p, F_r1[p], ...]``; thresholds are fixed by the caller.
    """
    p = _as_sequence(p_Pa)
    y = _as_sequence(p_eff_Pa)
    if y.shape != p.shape:
        raise InputError(f"p_eff has {y.size} samples, pressure has {p.size}", column="p_eff_Pa")
    r = np.asarray(r_Pa, dtype=float)
    plays = np.empty((p.size, r.size))
    play_run(p, r, np.zeros(r.size), plays)
    A = np.column_stack([p, plays])
    x, _ = nnls(A, y)
    return PIHysteresis(float(x[0]), tuple(r.tolist()), tuple(float(v) for v in x[1:]))
