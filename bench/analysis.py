"""Analysis of stepped bench tests: repeat statistics, hysteresis, noise floor and saturation.

All functions take the points of one test (a frame as :meth:`bench.store.Store.points` returns, SI) and
the measured column (``force_N`` or ``angle_rad``).

Definitions
-----------
plateau mean
    mean of the samples of one (repeat, direction, step): the value a repeat gives at a step.
repeat statistics
    over repeats, per (direction, step): mean, sample standard deviation (ddof = 1) and count ``n``.
    With one repeat the standard deviation is undefined and is NaN in the frame (``None`` in JSON);
    ``n`` says so.
hysteresis
    from the repeat means of loading ``y_L(p)`` and unloading ``y_U(p)`` over the steps both visit:
    loop area ``A = integral (y_U - y_L) dp`` (trapezoidal; units of the value times Pa, positive when
    unloading lies above loading, the usual viscoelastic/frictional loop) and the largest gap
    ``max |y_U - y_L|`` with its pressure.
noise floor
    pooled within-plateau standard deviation ``sqrt(sum (y - plateau mean)^2 / (N - M))`` over N samples
    in M plateaus; undefined (None) when every plateau holds one sample.
saturation
    the lowest loading step ``p_s`` from which the loading mean stays within a band
    ``tol = max(0.05 * rise, 2 * median repeat std)`` up to the top step, with at least three steps
    in the band; ``rise`` is the loading curve's maximum minus its first value. None if it never
    saturates. (The paper: PDMS force "stays constant above 2".)
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: minimum number of steps in a saturated band
SATURATION_MIN_STEPS = 3
SATURATION_REL_TOL = 0.05


def value_column(points: pd.DataFrame) -> str:
    """``force_N`` for force tests, ``angle_rad`` for bending tests."""
    kind = points["kind"].iloc[0] if "kind" in points and len(points) else None
    if kind == "force" or (kind is None and points["force_N"].notna().any()):
        return "force_N"
    return "angle_rad"


def plateau_means(points: pd.DataFrame, col: str) -> pd.DataFrame:
    """Mean of the samples of each (repeat, direction, step)."""
    return points.groupby(["repeat", "direction", "step"], as_index=False).agg(
        nominal_Pa=("nominal_Pa", "first"), value=(col, "mean"), n_samples=(col, "size")
    )


def repeat_stats(points: pd.DataFrame, col: str) -> pd.DataFrame:
    """Mean, standard deviation and count over repeats per (direction, step); sorted by direction, step."""
    pm = plateau_means(points, col)
    g = pm.groupby(["direction", "step"], as_index=False).agg(
        nominal_Pa=("nominal_Pa", "first"), mean=("value", "mean"), std=("value", "std"), n=("value", "size")
    )
    g.loc[g["n"] < 2, "std"] = np.nan
    return g.sort_values(["direction", "step"]).reset_index(drop=True)


def hysteresis(points: pd.DataFrame, col: str, stats: pd.DataFrame | None = None) -> dict:
    """Loop area and largest gap between the unloading and loading repeat means (see module doc).

    ``stats``: the :func:`repeat_stats` of ``points``, when the caller has them already.
    """
    st = repeat_stats(points, col) if stats is None else stats
    load = st[st["direction"] == "load"].set_index("step")
    unload = st[st["direction"] == "unload"].set_index("step")
    common = load.index.intersection(unload.index).sort_values()
    if len(common) < 2:
        return {"loop_area": None, "max_gap": None, "max_gap_pressure_Pa": None, "n_steps": int(len(common))}
    p = load.loc[common, "nominal_Pa"].to_numpy()
    d = unload.loc[common, "mean"].to_numpy() - load.loc[common, "mean"].to_numpy()
    i = int(np.argmax(np.abs(d)))
    return {
        "loop_area": float(np.trapezoid(d, p)),
        "max_gap": float(abs(d[i])),
        "max_gap_pressure_Pa": float(p[i]),
        "n_steps": int(len(common)),
    }


def noise_floor(points: pd.DataFrame, col: str) -> float | None:
    """Pooled within-plateau standard deviation (see module doc); None if it is undefined."""
    g = points.groupby(["repeat", "direction", "step"])[col]
    resid = points[col] - g.transform("mean")
    dof = len(points) - g.ngroups
    if dof <= 0:
        return None
    return float(math.sqrt(float((resid**2).sum()) / dof))


def saturation(points: pd.DataFrame, col: str, stats: pd.DataFrame | None = None) -> dict:
    """Saturation pressure of the loading curve (see module doc)."""
    st = repeat_stats(points, col) if stats is None else stats
    load = st[st["direction"] == "load"].sort_values("step")
    y = load["mean"].to_numpy()
    p = load["nominal_Pa"].to_numpy()
    out = {"saturation_pressure_Pa": None, "plateau_value": None, "tolerance": None}
    if len(y) < SATURATION_MIN_STEPS + 1:
        return out
    rise = float(np.max(y) - y[0])
    if rise <= 0:
        return out
    stds = load["std"].dropna().to_numpy()
    tol = max(SATURATION_REL_TOL * rise, 2.0 * float(np.median(stds)) if len(stds) else 0.0)
    out["tolerance"] = tol
    for k in range(len(y) - SATURATION_MIN_STEPS + 1):
        band = y[k:]
        if band.max() - band.min() <= tol:
            # a band that starts at the very first step is no saturation: the curve never rose
            if k == 0:
                return out
            out["saturation_pressure_Pa"] = float(p[k])
            out["plateau_value"] = float(band.mean())
            return out
    return out


def summarize_test(points: pd.DataFrame, rec: dict | None = None) -> tuple[dict, pd.DataFrame]:
    """Summary numbers and the per-step repeat statistics of one test (used by ``hea bench show``)."""
    col = value_column(points)
    st = repeat_stats(points, col)
    load = st[st["direction"] == "load"]
    top = load.loc[load["step"].idxmax()] if len(load) else None
    summary = {
        "value_column": col,
        "n_points": int(len(points)),
        "n_repeats": int(points["repeat"].nunique()),
        "top_pressure_Pa": None if top is None else float(top["nominal_Pa"]),
        "top_mean": None if top is None else float(top["mean"]),
        "top_std": None if top is None or not np.isfinite(top["std"]) else float(top["std"]),
        "noise_floor": noise_floor(points, col),
    }
    summary.update({f"hysteresis_{k}": v for k, v in hysteresis(points, col, st).items()})
    summary.update(saturation(points, col, st))
    return summary, st


def test_table(store, with_stats: bool = False):
    """One row per actuator test: material, turns, kind, top-step mean/std, hysteresis, noise, saturation.

    With ``with_stats`` also returns ``{test_id: repeat_stats frame}``.
    """
    tests = store.tests()
    tests = tests[tests["kind"].isin(["force", "bending"])]
    rows, stats = [], {}
    for rec in tests.to_dict(orient="records"):
        pts = store.points(test_id=rec["test_id"])
        s, st = summarize_test(pts, rec)
        stats[rec["test_id"]] = st
        rows.append(
            {
                "test_id": rec["test_id"],
                "kind": rec["kind"],
                "material": rec["material"],
                "fiber_turns": int(rec["fiber_turns"]),
                "synthetic": rec["synthetic"],
                **s,
            }
        )
    df = pd.DataFrame(rows)
    return (df, stats) if with_stats else df
