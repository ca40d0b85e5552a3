"""The FEM check of proposed designs, the model's error against it, and the output space mapping.

Each candidate is run by the nonlinear FEM (:mod:`actuator_design.fem`) at every pressure its targets name
(one ramp; the blocked force by the FEM's stop when a force limit is asked: straight, ``True``, or the
load cell at the contact angle), through :func:`actuator_design.fem.sweep.run`: a Dask ``LocalCluster``
(one single-threaded worker a task) or this process, every ramp cached on disk by the hash of its inputs
as the FEM sweeps are. The FEM responses are scored against the same targets (:func:`fem_score`), and the
reduced model's error against the FEM is stated per target (:func:`model_error`): relative for angles,
force and volume, in mm for tips and the path (RMS).

The FEM's blocked force is a point stop on the cap's end-face centre, free to rotate; the reduced model's
is the constant-curvature moment balance (:mod:`actuator_design.force`): they differ by definition (the
FEM's straight stop reads about 1.27 times the model at small pressure, ``data/design/README.md``), which
the stated error includes.

**Output space mapping** (Bandler et al. 2004, "Space mapping: the state of the art", IEEE T-MTT 52(1),
output space mapping): where the FEM misses a target, the model is corrected by the FEM's response at the
candidate, ``c = FEM / model`` (angles, force, volume) or ``d = FEM - model`` (tips, path), and the search
aims the model at the shifted targets (:meth:`~.targets.Targets.scaled`); the new design is checked by the
FEM again. The correction is exact where the model's error does not change between the two designs; each
round's FEM check says how well that held, and from the second round on :mod:`.mapping` updates the map
from the two checks by Broyden's secant formula (:func:`corrections` gives the first round's factors and
the limits' factors).
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.fem import sweep as fem_sweep
from actuator_design.inverse.responses import pressures_of
from actuator_design.inverse.strength import strength_margin

#: load steps of a candidate's FEM check: the ramp to its target pressures (about 8 outputs) and its stop
CHECK_STEPS = 12


def check_seconds(candidates: float, rounds: float = 0, mesh: str = "coarse") -> float:
    """About how long (s) the FEM checks take: ``candidates`` ramps of :data:`CHECK_STEPS` steps of the
    paper's tube on ``mesh``, then one more ramp a round of output space mapping
    (:func:`actuator_design.fem.mesh.fem_seconds`)."""
    from actuator_design.fem.mesh import fem_seconds
    from actuator_design.geometry import Design

    return fem_seconds(Design(), mesh, "linear", CHECK_STEPS) * (float(candidates) + float(rounds))


def fem_pressures(targets) -> list[float]:
    """The FEM ramp's output pressures (Pa): 0 and every pressure a target names (the ramp's own steps
    are chosen by the FEM's stepping)."""
    p = sorted({0.0, *[float(v) for v in targets.pressures_Pa()]})
    return p


def task_of(cand, targets, mesh="coarse") -> dict:
    """The FEM task of a candidate (plain values, hashed for the cache)."""
    bf = False
    if targets.force is not None:
        bf = True if targets.force.angle_rad == 0 else float(targets.force.angle_rad)
    return fem_sweep.make_task(
        cand.design, fem_pressures(targets), mesh=mesh, blocked_force=bf, model=cand.option.model
    )


def _curve(doc, key, scale=1.0):
    pts = doc.get("points") or []
    p = np.array([pt["pressure_kPa"] * 1e3 for pt in pts], float)
    v = np.array([np.nan if pt.get(key) is None else pt[key] * scale for pt in pts], float)
    return p, v


def _at(doc, key, p_Pa, scale=1.0):
    p, v = _curve(doc, key, scale)
    hit = np.flatnonzero(np.isclose(p, p_Pa, rtol=0, atol=1e-6 * max(p_Pa, 1.0)))
    if hit.size == 0:
        return None
    out = float(v[hit[0]])
    return None if not math.isfinite(out) else out


def fem_responses(doc, targets) -> dict:
    """The FEM's responses at the targets' pressures (None where the ramp did not reach them)."""
    out = {"angle_rad": [], "tip_m": [], "path_m": None}
    for t in targets.angles:
        a = _at(doc, "angle_deg", t.pressure_Pa)
        out["angle_rad"].append(None if a is None else math.radians(a))
    for t in targets.tips:
        x, y = _at(doc, "tip_x_mm", t.pressure_Pa, 1e-3), _at(doc, "tip_y_mm", t.pressure_Pa, 1e-3)
        a = _at(doc, "angle_deg", t.pressure_Pa)
        out["tip_m"].append(None if None in (x, y, a) else [x, y, math.radians(a)])
    if targets.path is not None:
        xs = [_at(doc, "tip_x_mm", pk, 1e-3) for pk in targets.path.pressure_Pa]
        ys = [_at(doc, "tip_y_mm", pk, 1e-3) for pk in targets.path.pressure_Pa]
        out["path_m"] = None if None in xs or None in ys else [xs, ys]
    out["force_N"] = None if targets.force is None else _at(doc, "blocked_force_N", targets.force.pressure_Pa)
    out["volume_m3"] = _at(doc, "volume_added_m3", targets.operating_pressure_Pa)
    stretch = [pt.get("wall_stretch_far_side_max") for pt in doc.get("points") or []]
    stretch = [s for s in stretch if s is not None]
    out["max_stretch"] = max(stretch) if stretch else None
    out["complete"] = bool(doc.get("complete"))
    out["stopped_at_kPa"] = doc.get("stopped_at_kPa")
    return out


def fem_score(fr: dict, targets, option) -> dict:
    """The targets' normalised errors and the limits' margins from the FEM's responses; ``met`` when every
    target and limit holds (a response the FEM did not reach counts as not met)."""
    errors = []
    for t, a in zip(targets.angles, fr["angle_rad"]):
        errors.append(None if a is None else float(t.error(a)))
    for t, r in zip(targets.tips, fr["tip_m"]):
        errors.append(None if r is None else float(t.error(*r)))
    if targets.path is not None:
        errors.append(None if fr["path_m"] is None else float(targets.path.error(*fr["path_m"])))
    limits = {}
    if targets.force is not None:
        f = fr["force_N"]
        limits["force"] = None if f is None else 1.0 - f / targets.force.force_N
    if targets.max_volume_m3 is not None:
        v = fr["volume_m3"]
        limits["volume"] = None if v is None else v / targets.max_volume_m3 - 1.0
    if fr["max_stretch"] is not None:
        limits["strength"] = strength_margin(fr["max_stretch"], option, targets.strength_fraction)
    met = (
        fr["complete"]
        and all(e is not None and e <= 1.0 for e in errors)
        and all(v is None or v <= 0 for k, v in limits.items() if k == "strength")
        and all(v is not None and v <= 0 for k, v in limits.items() if k != "strength")
    )
    return {"errors": errors, "limits": limits, "met": bool(met)}


def model_error(score, fr: dict, targets) -> dict:
    """The reduced model against the FEM at the candidate: relative (model/FEM - 1) for angles, force and
    volume; mm for tips (distance) and the path (RMS)."""

    def rel(m, f):
        return None if m is None or f is None or f == 0 else m / f - 1.0

    out = {"angle_rel": [], "tip_mm": [], "path_rms_mm": None}
    for m, f in zip(score.responses.get("angle_rad", []), fr["angle_rad"]):
        out["angle_rel"].append(rel(m, f))
    for m, f in zip(score.responses.get("tip_m", []), fr["tip_m"]):
        out["tip_mm"].append(None if f is None else 1e3 * math.hypot(m[0] - f[0], m[1] - f[1]))
    if targets.path is not None and fr["path_m"] is not None:
        mx, my = (np.asarray(v) for v in score.responses["path_m"])
        fx, fy = (np.asarray(v) for v in fr["path_m"])
        out["path_rms_mm"] = 1e3 * float(np.sqrt(np.mean((mx - fx) ** 2 + (my - fy) ** 2)))
    out["force_rel"] = rel(score.force_N, fr["force_N"]) if targets.force is not None else None
    out["volume_rel"] = rel(score.volume_m3, fr["volume_m3"])
    out["max_stretch_model"] = score.max_stretch
    out["max_stretch_fem"] = fr["max_stretch"]
    vals = [abs(v) for v in out["angle_rel"] if v is not None]
    out["largest_angle_rel"] = max(vals) if vals else None
    return out


def corrections(score, fr: dict, targets) -> dict | None:
    """Output-space-mapping corrections (module docstring); None where the FEM lacks a response."""
    kw = {}
    if targets.angles:
        if any(a is None for a in fr["angle_rad"]):
            return None
        kw["angle_factors"] = [f / m for f, m in zip(fr["angle_rad"], score.responses["angle_rad"])]
    if targets.tips:
        if any(r is None for r in fr["tip_m"]):
            return None
        kw["tip_shift"] = [(f[0] - m[0], f[1] - m[1]) for f, m in zip(fr["tip_m"], score.responses["tip_m"])]
    if targets.path is not None:
        if fr["path_m"] is None:
            return None
        kw["path_shift"] = (
            np.asarray(fr["path_m"][0]) - np.asarray(score.responses["path_m"][0]),
            np.asarray(fr["path_m"][1]) - np.asarray(score.responses["path_m"][1]),
        )
    if targets.force is not None and fr["force_N"] and score.force_N:
        kw["force_factor"] = fr["force_N"] / score.force_N
    if targets.max_volume_m3 is not None and fr["volume_m3"] and score.volume_m3:
        kw["volume_factor"] = fr["volume_m3"] / score.volume_m3
    return kw


def check(cands, targets, mesh="coarse", executor="dask", cache_dir=None, n_workers=None, progress=False):
    """FEM check of ``cands`` (in parallel on ``executor``); fills each candidate's ``fem`` dict and
    returns the FEM documents."""
    tasks = [task_of(c, targets, mesh) for c in cands]
    docs = fem_sweep.run(tasks, executor if len(tasks) > 1 else "serial", cache_dir, progress, n_workers)
    for c, doc in zip(cands, docs):
        fr = fem_responses(doc, targets)
        c.fem = {
            "responses": fr,
            **fem_score(fr, targets, c.option),
            "model_error": model_error(c.score, fr, targets),
            "mesh": doc.get("mesh", {}).get("resolution", mesh),
            "task_key": doc.get("task_key"),
            "elapsed_s": (doc.get("solver") or {}).get("elapsed_s"),
            "centrelines": doc.get("centrelines"),
        }
    return docs


__all__ = ["check", "corrections", "fem_pressures", "fem_responses", "fem_score", "model_error", "pressures_of"]
