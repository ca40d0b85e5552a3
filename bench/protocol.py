"""The bench's step protocol: pressure up in equal steps, then down, repeated (the paper's Appendix).

"The pressure from 0.5 to 5 was applied into the actuator in 0.5 steps" (Momeni Kelageri et al.);
:func:`step_sequence` lays that pattern out sample by sample for the reference generator and tests;
:func:`infer_step_pattern` finds it in a log whose metadata does not declare it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from hea_core.errors import ParameterError
from hea_core.units import FACTORS


def step_sequence(
    start_Pa: float,
    stop_Pa: float,
    step_Pa: float,
    repeats: int = 3,
    samples_per_step: int = 1,
    unload: bool = True,
    dt_s: float = 0.1,
) -> pd.DataFrame:
    """Samples of a stepped load/unload protocol.

    Parameters
    ----------
    start_Pa, stop_Pa, step_Pa : float
        The declared pattern (Pa): nominal steps ``start, start + step, ..., stop``.
    repeats : int
        Load/unload cycles.
    samples_per_step : int
        Samples logged on each plateau.
    unload : bool
        Whether each cycle also steps back down (the top step is not repeated on the way down).
    dt_s : float
        Sample interval (s) for the ``time_s`` column.

    Returns
    -------
    DataFrame with ``time_s``, ``nominal_Pa``, ``step`` (0-based), ``direction`` (load/unload), ``repeat``
    (1-based), one row per sample.
    """
    if not (step_Pa > 0 and stop_Pa > start_Pa >= 0):
        raise ParameterError("steps", (start_Pa, stop_Pa, step_Pa), "0 <= start < stop, step > 0")
    if repeats < 1 or samples_per_step < 1:
        raise ParameterError("repeats/samples_per_step", (repeats, samples_per_step), ">= 1")
    n = int(round((stop_Pa - start_Pa) / step_Pa))
    up = list(range(n + 1))
    down = list(range(n - 1, -1, -1)) if unload else []
    rows = []
    for r in range(1, repeats + 1):
        for d, ks in (("load", up), ("unload", down)):
            for k in ks:
                rows += [(start_Pa + k * step_Pa, k, d, r)] * samples_per_step
    df = pd.DataFrame(rows, columns=["nominal_Pa", "step", "direction", "repeat"])
    df.insert(0, "time_s", np.arange(len(df)) * dt_s)
    return df


@dataclass(frozen=True)
class StepPattern:
    """A step pattern found in logged pressures (SI): ``start_Pa + k step_Pa`` for k = 0 .. n_steps, and the
    mean of every plateau level found (``levels_Pa``), in the unit ``unit`` it was rounded in."""

    start_Pa: float
    stop_Pa: float
    step_Pa: float
    unit: str
    levels_Pa: tuple[float, ...]

    @property
    def n_steps(self) -> int:
        return int(round((self.stop_Pa - self.start_Pa) / self.step_Pa))

    def describe(self) -> str:
        f = FACTORS["pressure"][self.unit]
        return f"{self.start_Pa / f:g}:{self.step_Pa / f:g}:{self.stop_Pa / f:g} {self.unit}"


#: a gap between sorted pressures this many times the next smaller gap separates two plateau levels
KNEE_RATIO = 4.0
#: more levels than this is not a stepped protocol (a ramp, or noise without plateaus)
MAX_LEVELS = 200


def infer_step_pattern(pressure_Pa, unit: str = "Pa") -> StepPattern:
    """The step pattern of a stepped load/unload log whose pattern was not declared.

    Method: sort the pressures; the gaps between sorted samples are of two sizes, the step between
    plateau levels and the scatter within one level, so the largest ratio between consecutive gaps
    (sorted by size, at least :data:`KNEE_RATIO`) separates the two, and every gap above it starts a new
    level (where no such ratio exists every distinct value is its own level: one sample a plateau). The
    level means must then lie on one grid ``start + k step`` (k whole, step from the median level spacing,
    within a quarter step, no k missing); start and step are refined by least squares (weighted by the
    samples of each level) and rounded to the coarsest decimal resolution in ``unit`` (1, 0.5, 0.25, 0.2,
    0.1 ... times a power of ten) that moves each by at most max(1 % of a step, t_{0.99995, N-K} times its
    standard error from the scatter within the levels) and no level off its grid point by more than 10 % of
    a step (the default tolerance of a declared pattern), so 49.93 kPa steps read as 50 kPa.

    Parameters
    ----------
    pressure_Pa : array_like
        Logged pressures (Pa); non-finite values are ignored.
    unit : str
        Pressure unit the file was logged in (rounding happens there).

    Returns
    -------
    StepPattern

    Raises
    ------
    InputError
        One level only, no plateaus (more than :data:`MAX_LEVELS` levels), levels not equally spaced or with
        a step missing between them, or a lowest level below zero; the message says what was found.
    """
    from hea_core.errors import InputError

    f = FACTORS["pressure"][unit]
    x = np.asarray(pressure_Pa, dtype=float)
    x = np.sort(x[np.isfinite(x)]) / f
    declare = "declare steps: {start, stop, step, unit} in the header or a sidecar"
    if x.size < 2 or x[-1] == x[0]:
        raise InputError(f"one pressure level only: no step pattern to infer; {declare}")
    gaps = np.diff(x)
    eps = 1e-12 * (x[-1] - x[0])
    desc = np.sort(gaps[gaps > eps])[::-1]
    threshold = eps  # no knee: every distinct value is a level (exact nominal values, one sample a plateau)
    if desc.size >= 2:
        # the knee is sought among the step-sized gaps (at least a fifth of the largest, which may be a
        # skipped step): far down among the scatter gaps two tiny ones can have any ratio
        ratios = desc[:-1] / desc[1:]
        cand = np.flatnonzero(desc[:-1] >= 0.2 * desc[0])
        j = int(cand[np.argmax(ratios[cand])])
        if ratios[j] >= KNEE_RATIO:
            threshold = math.sqrt(desc[j] * desc[j + 1])
    cut = np.flatnonzero(gaps > threshold) + 1
    groups = np.split(x, cut)
    if len(groups) > MAX_LEVELS:
        raise InputError(
            f"no pressure plateaus: {len(groups)} distinct levels (a stepped protocol has at most "
            f"{MAX_LEVELS}); {declare}"
        )
    m = np.array([g.mean() for g in groups])
    # the typical level spacing, then once more from the levels it numbers (a skipped step shows as a gap
    # in k below)
    step0 = float(np.median(np.diff(m)))
    k = np.round((m - m[0]) / step0)
    if k[-1] > 0:
        step0 = float((m[-1] - m[0]) / k[-1])
        k = np.round((m - m[0]) / step0)
    shown = ", ".join(f"{v:.4g}" for v in m[:12]) + (", ..." if m.size > 12 else "")
    if np.max(np.abs(m - (m[0] + k * step0))) > 0.25 * step0:
        raise InputError(f"pressure levels {shown} {unit} are not equally spaced steps; {declare}")
    missing = sorted(set(range(int(k[-1]) + 1)) - set(int(v) for v in k))
    if missing:
        gone = ", ".join(f"{m[0] + i * step0:.4g}" for i in missing[:6]) + (", ..." if len(missing) > 6 else "")
        raise InputError(
            f"pressure levels {shown} {unit} are not consecutive steps of one size (no plateau at {gone} "
            f"{unit}); {declare}"
        )
    # weighted least squares of the level means on k (weights: samples a level), and the standard errors
    # of start and step from the scatter within the levels
    from scipy.stats import t as student_t

    w = np.array([g.size for g in groups], dtype=float)
    kb = float(np.sum(w * k) / w.sum())
    sxx = float(np.sum(w * (k - kb) ** 2))
    step = float(np.sum(w * (k - kb) * m) / sxx)
    start = float(np.sum(w * m) / w.sum()) - step * kb
    dof = x.size - len(groups)
    s2 = sum(float(np.sum((g - g.mean()) ** 2)) for g in groups) / dof if dof > 0 else 0.0
    tq = float(student_t.ppf(0.99995, dof)) if dof > 0 else 0.0
    tol_step = max(0.01 * step, tq * math.sqrt(s2 / sxx))
    tol_start = max(0.01 * step, tq * math.sqrt(s2 * (1.0 / w.sum() + kb**2 / sxx)))
    e = math.floor(math.log10(step))
    for q in [10.0**e * c for c in (1, 0.5, 0.25, 0.2, 0.1, 0.05, 0.025, 0.02, 0.01, 0.001)]:
        bq, aq = round(step / q) * q, round(start / q) * q
        if (
            bq > 0
            and abs(bq - step) <= tol_step
            and abs(aq - start) <= tol_start
            and np.max(np.abs(m - (aq + k * bq))) <= 0.1 * bq
        ):
            start, step = aq, bq
            break
    start = 0.0 if abs(start) < 1e-9 * step else start
    if start < 0:
        raise InputError(
            f"the lowest pressure plateau is at {start:g} {unit}: a step pattern starts at 0 or above; {declare}"
        )
    stop = start + float(k[-1]) * step
    return StepPattern(start * f, stop * f, step * f, unit, tuple(float(v) * f for v in m))
