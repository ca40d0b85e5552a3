"""Inverse design (issue 20 item 5): speed, the FEM round trip, the extend-then-bend path, the paper's question.

    .venv/bin/python perf/bench_inverse.py [--parts speed,roundtrip,path,paper,cluster] [--n 20] [--mesh coarse]
        [--out perf/out/inverse.json] [--cache DIR]

Parts (each prints its figures and adds them to ``--out``):

speed      one target (90 deg at 300 kPa, force >= 1 N, volume <= 5 ml, the paper's four materials) and one
           trajectory (the path of ``path`` below, 1-3 segments): search and probabilities, CPU time on one
           core (the process pins itself to one CPU before the FEM), wall time beside it.
roundtrip  ``--n`` hidden designs drawn at random (seed 2026: material among PUR/TPE/NR/PDMS, 1-3 segments
           of random kind with a bending one among them, turns 20-300 a segment, wall 2-4 mm, r_in 3.5-6 mm,
           length 100-200 mm); each is run by the FEM and its angles at two pressures (0.1 and 0.25 mu0,
           at most 250/500 kPa) become the targets (2 % each); the inverse design (any material, a uniform
           tube first, then 2-3 segments in series where the uniform one misses by the FEM) is checked by the
           same FEM with up to ``--rounds`` rounds of output space mapping (Broyden-updated, default 4);
           reported: how many meet both angles within 2 % by the FEM, the median and largest FEM error.
path       a hidden two-segment extend-then-bend tube (NR, r_in 5 mm, wall 3.5 mm: 50 mm extending with 60
           turns, 100 mm bending with 150 turns); its FEM tip path at 8 pressures of 50-250 kPa is the target
           (RMS 1 mm); the inverse design (1-3 segments; the best four checked by the FEM, the mapping from the
           one closest by the FEM, up to ``--rounds`` rounds); reported: the FEM's RMS.
paper      the design reaching 90 deg at 500 kPa with the most blocked force, per material (PUR, TPE, NR,
           PDMS, or ``--materials``; Shore-A neo-Hookean, the spread of the three Shore-A relations as its
           uncertainty; length 40-250 mm, r_in 3-7 mm, wall 1.5-4 mm), FEM-checked (free ramp and the straight
           stop) with up to ``--rounds`` rounds of output space mapping.
spread     the paper part's chosen designs under the Shore-A spread (200 samples): 5/50/95 % of the model's
           angle and blocked force at 500 kPa.
loads      segments in series under loads: (1) the speed of a problem with a payload and a contact force
           (NR, 1-2 segments: 60 deg at 200 kPa, lift 10 g to 20 mm at 200 kPa, at least 0.5 N at 300 kPa on a
           load cell met at 30 deg), CPU on one core; (2) the contact balance against the FEM's load cell
           (``blocked_force=theta``) on the paper's tube, extend-then-bend and bend-then-extend halves (NR,
           contact at 0.5 rad): force by model and FEM at each pressure past contact. The FEM has no gravity,
           so the elastica's payload is not FEM-checked here.
cluster    FEM checks of 8 candidates (the speed part's single-target problem) on a Dask LocalCluster of two
           single-threaded workers: wall time.

FEM runs are cached by the hash of their inputs (``--cache``, default a folder under ``perf/out``); the
numbers are model and FEM output, not measurements.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import sys
import time
from dataclasses import replace
from pathlib import Path

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402 - after the thread settings above

MATERIALS = ("PUR", "TPE", "NR", "PDMS")


def _pin():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})


def _unpin():
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, set(range(os.cpu_count() or 1)))


def _hidden_path_design():
    from actuator_design.geometry import Design, Segment

    return Design.from_segments(
        [Segment(0.05, 60, "extending"), Segment(0.10, 150, "bending")], r_out_m=0.0085, r_in_m=0.005, material="NR"
    )


PATH_P = np.linspace(50e3, 250e3, 8)


def _fem_docs(designs, pressures, mesh, cache, executor="dask"):
    from actuator_design.fem import sweep

    tasks = [sweep.make_task(d, [0.0, *p], mesh=mesh) for d, p in zip(designs, pressures)]
    return sweep.run(tasks, executor if len(tasks) > 1 else "serial", cache, progress=False, n_workers=2)


def _path_target(mesh, cache):
    from actuator_design.inverse.targets import PathTarget

    d = _hidden_path_design()
    doc = _fem_docs([d], [PATH_P], mesh, cache, "serial")[0]
    pts = [pt for pt in doc["points"] if pt["pressure_kPa"] > 0]
    return PathTarget(
        [pt["pressure_kPa"] * 1e3 for pt in pts],
        [pt["tip_x_mm"] * 1e-3 for pt in pts],
        [pt["tip_y_mm"] * 1e-3 for pt in pts],
        source="FEM tip path of the hidden extend-then-bend tube",
    )


def _timed_search(targets, space):
    """The search and the candidates' probabilities, timed: ``(candidates, stats, cpu_s, wall_s)``."""
    from actuator_design.inverse import robustness, search

    c0, w0 = time.process_time(), time.perf_counter()
    cands, _, st = search.run(targets, space, seed=1)
    for c in cands:
        c.robustness = robustness.probabilities(c.design, c.option, targets, space)
    return cands, st, time.process_time() - c0, time.perf_counter() - w0


def part_speed(args, out):
    from actuator_design.inverse.request import materials_from, request_from_options
    from actuator_design.inverse.space import Space
    from actuator_design.inverse.targets import Targets

    _pin()
    res = {}
    t, s = request_from_options(target_angle_deg="90", at_kPa="300", min_force_N="1", max_volume_ml="5")
    for label, (targets, space) in {"single": (t, s)}.items():
        cands, st, cpu, wall = _timed_search(targets, space)
        res[label] = {
            "cpu_s": cpu,
            "wall_s": wall,
            "evaluations": st["evaluations"],
            "met": cands[0].score.met,
        }
        print(f"speed {label}: CPU {res[label]['cpu_s']:.1f} s (wall {res[label]['wall_s']:.1f} s), {st}", flush=True)
    _unpin()
    path = _path_target(args.mesh, args.cache)  # the FEM ramp is not part of the timing
    _pin()
    tp = Targets(path=path)
    sp = Space(tuple(materials_from(["NR", "PDMS", "TPE"])), segments=(1, 3))
    cands, st, cpu, wall = _timed_search(tp, sp)
    res["trajectory"] = {
        "cpu_s": cpu,
        "wall_s": wall,
        "evaluations": st["evaluations"],
        "model_rms_mm": float(cands[0].score.errors[0]),
        "segments": [(g.kind, g.length_m * 1e3, g.fiber_turns) for g in cands[0].design.segments],
    }
    print(f"speed trajectory: {res['trajectory']}", flush=True)
    _unpin()
    out["speed"] = res


def _random_hidden(rng):
    from actuator_design.geometry import Design, Segment

    n = int(rng.integers(1, 4))
    kinds = list(rng.choice(["bending", "extending"], n))
    if "bending" not in kinds:
        kinds[int(rng.integers(0, n))] = "bending"
    L = float(rng.uniform(0.10, 0.20))
    w = rng.uniform(0.3, 1.0, n)
    w = w / w.sum()
    segs = [Segment(L * wi, int(rng.integers(20, 301) * wi), k) for wi, k in zip(w, kinds)]
    r_in = float(rng.uniform(3.5e-3, 6e-3))
    wall = float(rng.uniform(2e-3, 4e-3))
    return Design.from_segments(segs, r_out_m=r_in + wall, r_in_m=r_in, material=str(rng.choice(MATERIALS)))


def part_roundtrip(args, out):
    from actuator_design.inverse.answer import design_inverse
    from actuator_design.inverse.request import materials_from
    from actuator_design.inverse.space import Space
    from actuator_design.inverse.targets import AngleTarget, Targets

    rng = np.random.default_rng(2026)
    hidden, ps = [], []
    while len(hidden) < args.n:
        d = _random_hidden(rng)
        if not d.winding_fits:
            continue
        mu = float(d.model().mu0)
        ps.append([min(0.10 * mu, 250e3), min(0.25 * mu, 500e3)])
        hidden.append(d)
    t0 = time.perf_counter()
    docs = _fem_docs(hidden, ps, args.mesh, args.cache, "serial")
    print(f"roundtrip: FEM of {len(hidden)} hidden designs {time.perf_counter() - t0:.0f} s", flush=True)
    space = Space(tuple(materials_from(list(MATERIALS))))
    rows = []
    only = None if not args.only else {int(v) for v in args.only.split(",")}
    for i, (d, p, doc) in enumerate(zip(hidden, ps, docs)):
        if only is not None and i not in only:
            continue
        pts = {round(pt["pressure_kPa"] * 1e3): pt for pt in doc["points"]}
        angles = [pts.get(round(pk), {}).get("angle_deg") for pk in p]
        row = {
            "hidden": {
                "material": d.material,
                "segments": [(s.kind, round(s.length_m * 1e3, 1), s.fiber_turns) for s in d.segments],
                "r_in_mm": d.r_in_m * 1e3,
                "wall_mm": d.wall_thickness_m * 1e3,
                "fem_complete": doc["complete"],
            },
            "pressures_kPa": [pk / 1e3 for pk in p],
            "fem_angles_deg": angles,
        }
        if not doc["complete"] or None in angles or min(angles) <= 0.5:
            row["skipped"] = "the hidden design's FEM ramp did not reach both pressures (or does not bend)"
            rows.append(row)
            print(f"  {i}: skipped ({row['skipped']})", flush=True)
            continue
        targets = Targets(angles=[AngleTarget(pk, math.radians(a)) for pk, a in zip(p, angles)])
        t1 = time.perf_counter()
        tried = []
        # a uniform tube first; where none meets both angles by the FEM, 2-3 segments in series (the uniform
        # ones are then known not to do), the best two checked
        for sp, n_fem in ((space, 1), (replace(space, segments=(2, 3)), 2)):
            res = design_inverse(
                targets,
                sp,
                n_fem=n_fem,
                fem_rounds=args.rounds,
                fem_mesh=args.mesh,
                executor="serial",
                cache_dir=args.cache,
            )
            tried.append(sp.segments[1])
            if (res.chosen.fem or {}).get("met"):
                break
        ch = res.chosen
        fem = ch.fem or {}
        errs = fem.get("errors") or []
        fa = (fem.get("responses") or {}).get("angle_rad") or []
        row.update(
            {
                "inverse": {
                    "material": ch.option.name,
                    "length_mm": ch.design.length_m * 1e3,
                    "r_in_mm": ch.design.r_in_m * 1e3,
                    "wall_mm": ch.design.wall_thickness_m * 1e3,
                    "turns": ch.design.fiber_turns,
                    "segments": [(s.kind, round(s.length_m * 1e3, 1), s.fiber_turns) for s in ch.design.segments],
                    "max_segments_searched": tried,
                },
                "fem_met": bool(fem.get("met")),
                "fem_angle_rel_err": [None if a is None else math.degrees(a) / t - 1.0 for a, t in zip(fa, angles)],
                "fem_errors_of_tolerance": errs,
                "rounds": len(res.rounds) - 1,
                "round_errors": [r.get("fem_errors") for r in res.rounds if r.get("round", 0) > 0],
                "model_error_first": (res.candidates[-1].fem or {}).get("model_error", {}).get("largest_angle_rel")
                if res.candidates
                else None,
                "wall_s": time.perf_counter() - t1,
            }
        )
        rows.append(row)
        print(f"  {i}: {json.dumps(row)}", flush=True)
    done = [r for r in rows if "fem_met" in r]
    rel = [abs(e) for r in done for e in r["fem_angle_rel_err"] if e is not None]
    out["roundtrip"] = {
        "n_hidden": len(rows),
        "n_run": len(done),
        "n_met_2pct": sum(r["fem_met"] for r in done),
        "median_abs_rel_err": float(np.median(rel)) if rel else None,
        "max_abs_rel_err": float(np.max(rel)) if rel else None,
        "rows": rows,
        "mesh": args.mesh,
    }
    print(f"roundtrip: {out['roundtrip']['n_met_2pct']} of {len(done)} met within 2 % by the FEM", flush=True)


def part_path(args, out):
    from actuator_design.inverse.answer import design_inverse
    from actuator_design.inverse.request import materials_from
    from actuator_design.inverse.space import Space
    from actuator_design.inverse.targets import Targets

    path = _path_target(args.mesh, args.cache)
    space = Space(tuple(materials_from(["NR", "PDMS", "TPE"])), segments=(1, 3))
    t0 = time.perf_counter()
    res = design_inverse(
        Targets(path=path),
        space,
        n_fem=4,
        fem_rounds=args.rounds,
        fem_mesh=args.mesh,
        executor="dask",
        cache_dir=args.cache,
    )
    ch = res.chosen
    me = (ch.fem or {}).get("model_error", {})
    err = (ch.fem or {}).get("errors") or [None]
    out["path"] = {
        "fem_rms_mm": None if err[0] is None else err[0] * path.rms_tol_m * 1e3,
        "fem_met": bool((ch.fem or {}).get("met")),
        "model_rms_vs_fem_mm": me.get("path_rms_mm"),
        "chosen": {
            "material": ch.option.name,
            "segments": [(s.kind, round(s.length_m * 1e3, 2), s.fiber_turns) for s in ch.design.segments],
            "r_in_mm": ch.design.r_in_m * 1e3,
            "wall_mm": ch.design.wall_thickness_m * 1e3,
        },
        "rounds": res.rounds,
        "wall_s": time.perf_counter() - t0,
    }
    print(f"path: {json.dumps(out['path'])}", flush=True)


def part_paper(args, out):
    from actuator_design.inverse.answer import design_inverse
    from actuator_design.inverse.request import materials_from
    from actuator_design.inverse.space import Space
    from actuator_design.inverse.targets import AngleTarget, ForceLimit, Targets

    rows = out.get("paper", {})
    for m in args.materials.split(","):
        targets = Targets(
            angles=[AngleTarget(500e3, math.radians(90.0))], force=ForceLimit(0.01, 500e3), objective="max-force"
        )
        space = Space(tuple(materials_from([m])), length_m=(0.04, 0.25))
        t0 = time.perf_counter()
        res = design_inverse(
            targets, space, n_fem=1, fem_rounds=args.rounds, fem_mesh=args.mesh, executor="serial", cache_dir=args.cache
        )
        ch = res.chosen
        d = ch.design
        fem = ch.fem or {}
        rows[m] = {
            "met_by_model": ch.score.met,
            "force_N_model": ch.score.force_N,
            "fem_force_N": (fem.get("responses") or {}).get("force_N"),
            "fem_angle_deg": None
            if not (fem.get("responses") or {}).get("angle_rad")
            else math.degrees(fem["responses"]["angle_rad"][0] or float("nan")),
            "fem_met": fem.get("met"),
            "probability_all": ch.robustness.get("all"),
            "probability_model": ch.robustness.get("model", "reduced model"),
            "mu_range_MPa": [ch.option.mu_low_Pa / 1e6, ch.option.mu_high_Pa / 1e6],
            "design": {
                "length_mm": d.length_m * 1e3,
                "r_in_mm": d.r_in_m * 1e3,
                "wall_mm": d.wall_thickness_m * 1e3,
                "turns": d.fiber_turns,
            },
            "model_error": fem.get("model_error"),
            "rounds": len(res.rounds) - 1,
            "round_angles_deg": [
                [
                    None if a is None else math.degrees(a)
                    for a in ((c.fem or {}).get("responses") or {}).get("angle_rad", [])
                ]
                for c in reversed(res.candidates)
                if c.origin.startswith("output space mapping")
            ],
            "wall_s": time.perf_counter() - t0,
        }
        print(f"paper {m}: {json.dumps(rows[m])}", flush=True)
    out["paper"] = rows


def _load_designs():
    from actuator_design.geometry import Design, Segment

    kw = {"material": "NR"}
    return {
        "uniform": Design(**kw),
        "extend-bend": Design.from_segments([Segment(0.085, 120, "extending"), Segment(0.085, 120)], **kw),
        "bend-extend": Design.from_segments([Segment(0.085, 120), Segment(0.085, 120, "extending")], **kw),
    }


def _uniform_stop(d, p, theta):
    """The uniform tube's point stop met at ``theta`` (the segmented model applied to it): two equal halves."""
    from actuator_design.force import blocked_force
    from actuator_design.geometry import Segment

    h = d.fiber_turns // 2
    two = d.from_segments([Segment(d.length_m / 2, h), Segment(d.length_m / 2, d.fiber_turns - h)], material=d.material)
    return blocked_force(two, p, theta)


def _held_arc(d, p, theta):
    """The held-arc balance about the first bending segment's base (each bending segment keeps its curvature
    at contact, the arm along x in that pose): the model segments had before the point stop."""
    from actuator_design.evaluate import evaluate
    from actuator_design.force import net_moment
    from actuator_design.kinematics import pose_from_segments

    j = next(i for i, s in enumerate(d.segments) if s.bending)
    pg = np.linspace(0.0, float(np.max(p)), 201)
    r = evaluate(d, pg, force=False)
    out = []
    for pk in p:
        if theta > 0:
            if r.tip_theta_rad[-1] < theta:
                out.append(0.0)
                continue
            k = int(np.argmax(r.tip_theta_rad >= theta))
            w = (theta - r.tip_theta_rad[k - 1]) / (r.tip_theta_rad[k] - r.tip_theta_rad[k - 1])
            held = r.segment_angle_rad[:, k - 1] + w * (r.segment_angle_rad[:, k] - r.segment_angle_rad[:, k - 1])
            kap = r.segment_curvature_1_per_m[j, k - 1] + w * (
                r.segment_curvature_1_per_m[j, k] - r.segment_curvature_1_per_m[j, k - 1]
            )
            p_c = pg[k - 1] + w * (pg[k] - pg[k - 1])
        else:
            held, kap, p_c = np.zeros(len(d.segments)), 0.0, 0.0
        lengths = np.array([np.interp(pk, pg, r.segment_length_m[i]) for i in range(len(d.segments))])
        arm = pose_from_segments(lengths[j:], held[j:])[0]
        u = d.replace(segments=(), length_m=d.length_m, fiber_turns=d.fiber_turns)
        n_eq = d.segments[j].fiber_turns * d.length_m / d.segments[j].length_m
        M = float(net_moment(u, pk, kap, fiber_turns=n_eq))
        out.append(max(M, 0.0) / arm if pk > p_c else 0.0)
    return np.array(out)


def part_loads(args, out):
    from actuator_design.elastica import stop_force
    from actuator_design.fem import sweep
    from actuator_design.force import blocked_force
    from actuator_design.inverse.request import materials_from
    from actuator_design.inverse.space import Space
    from actuator_design.inverse.targets import AngleTarget, ForceLimit, PayloadLimit, Targets

    res = {}
    t = Targets(
        angles=[AngleTarget(2e5, math.radians(60))],
        force=ForceLimit(0.5, 3e5, math.radians(30)),
        payload=PayloadLimit(0.01, 0.02, 2e5),
    )
    sp = Space(tuple(materials_from(["NR"])), segments=(1, 2))
    _pin()
    cands, st, cpu, wall = _timed_search(t, sp)
    res["speed"] = {
        "cpu_s": cpu,
        "wall_s": wall,
        "evaluations": st["evaluations"],
        "pop_size": st["pop_size"],
        "n_gen": st["n_gen"],
        "met": cands[0].score.met,
        "chosen": [(g.kind, round(g.length_m * 1e3, 1), g.fiber_turns) for g in cands[0].design.segments],
        "segmented_among_candidates": sum(len(c.design.segments) > 1 for c in cands),
    }
    print(f"loads speed: {res['speed']}", flush=True)
    _unpin()
    theta = 0.5
    p = [0.0, 50e3, 100e3, 150e3, 200e3, 250e3, 300e3]
    designs = _load_designs()
    rows = {}
    for stop in (True, theta):  # the straight stop, then the load cell met at theta
        tasks = [sweep.make_task(d, p, mesh=args.mesh, blocked_force=stop) for d in designs.values()]
        docs = sweep.run(tasks, "dask", args.cache, progress=False, n_workers=2)
        for (name, d), doc in zip(designs.items(), docs):
            pts = doc["points"]
            pk = np.array([pt["pressure_kPa"] * 1e3 for pt in pts])
            fem_f = [pt.get("blocked_force_N") for pt in pts]
            th = 0.0 if stop is True else theta
            model_f = np.asarray(blocked_force(d, pk, th), float)
            # the other model beside it: the point stop on a uniform tube, the held-arc balance on segments
            if d.uniform:
                other = stop_force(d, pk)[0] if th == 0 else _uniform_stop(d, pk, th)
            else:
                other = _held_arc(d, pk, th)
            key = f"{name} {'straight' if th == 0 else f'at {th} rad'}"
            rows[key] = {
                "pressure_kPa": (pk / 1e3).tolist(),
                "fem_N": fem_f,
                "model_N": model_f.tolist(),
                "model_over_fem": [None if not f else m / f for f, m in zip(fem_f, model_f)],
                "other_model": "point stop (elastica)" if d.uniform else "held-arc balance",
                "other_over_fem": [None if not f else o / f for f, o in zip(fem_f, np.asarray(other, float))],
                "contact_kPa": (doc.get("contact") or {}).get("pressure_kPa"),
            }
            print(f"loads {key}: {rows[key]}", flush=True)
    res["stops"] = {"theta_rad": theta, "mesh": args.mesh, "designs": rows}
    out["loads"] = res


def part_cluster(args, out):
    from actuator_design.inverse import search, verify
    from actuator_design.inverse.request import request_from_options

    t, s = request_from_options(target_angle_deg="90", at_kPa="300", min_force_N="1", max_volume_ml="5")
    cands, _, _ = search.run(t, s, seed=1)
    cands = cands[:8]
    load0 = os.getloadavg()
    t0, c0, k0 = time.perf_counter(), time.process_time(), resource.getrusage(resource.RUSAGE_CHILDREN)
    verify.check(cands, t, args.mesh, "dask", False, n_workers=2)
    k1 = resource.getrusage(resource.RUSAGE_CHILDREN)  # the worker processes, reaped when the cluster closes
    out["cluster"] = {
        "n": len(cands),
        "wall_s": time.perf_counter() - t0,
        "cpu_s_this_process": time.process_time() - c0,
        "cpu_s_workers": (k1.ru_utime - k0.ru_utime) + (k1.ru_stime - k0.ru_stime),
        "load_avg_before": load0,
        "load_avg_after": os.getloadavg(),
        "workers": 2,
        "met": [bool(c.fem.get("met")) for c in cands],
        "fem_task_s": [c.fem.get("elapsed_s") for c in cands],
        "mesh": args.mesh,
    }
    print(f"cluster: {json.dumps(out['cluster'])}", flush=True)


def part_spread(args, out):
    """The paper part's chosen designs under the Shore-A spread: 5/50/95 % of the model's angle and force."""
    from actuator_design.geometry import Design
    from actuator_design.inverse.materials import library_option
    from actuator_design.inverse.robustness import probabilities
    from actuator_design.inverse.targets import AngleTarget, ForceLimit, Targets

    t = Targets(angles=[AngleTarget(500e3, math.radians(90.0))], force=ForceLimit(0.01, 500e3))
    for m, row in out.get("paper", {}).items():
        g = row["design"]
        d = Design(
            length_m=g["length_mm"] * 1e-3,
            r_in_m=g["r_in_mm"] * 1e-3,
            r_out_m=(g["r_in_mm"] + g["wall_mm"]) * 1e-3,
            fiber_turns=g["turns"],
            material=m,
        )
        pr = probabilities(d, library_option(m), t, n=200, seed=0)
        row["shore_a_spread"] = {"n": 200, **pr["spread"], "p_angle_within_2pct": pr["targets"][0]["probability"]}
        print(f"spread {m}: {row['shore_a_spread']}", flush=True)


PARTS = {
    "loads": part_loads,
    "spread": part_spread,
    "speed": part_speed,
    "roundtrip": part_roundtrip,
    "path": part_path,
    "paper": part_paper,
    "cluster": part_cluster,
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--parts", default="speed,path,roundtrip,paper,cluster")
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--mesh", default="coarse")
    ap.add_argument("--out", default="perf/out/inverse.json")
    ap.add_argument("--cache", default=None)
    ap.add_argument("--materials", default=",".join(MATERIALS), help="materials of the paper part")
    ap.add_argument("--rounds", type=int, default=4, help="roundtrip and paper: rounds of output space mapping")
    ap.add_argument("--only", default=None, help="roundtrip: only these hidden designs (0-based, comma list)")
    args = ap.parse_args(argv)
    outp = Path(args.out)
    outp.parent.mkdir(parents=True, exist_ok=True)
    args.cache = args.cache or str(outp.parent / "fem-cache")
    out = json.loads(outp.read_text()) if outp.exists() else {}
    for name in args.parts.split(","):
        t0 = time.perf_counter()
        PARTS[name](args, out)
        out.setdefault("meta", {})[name] = {
            "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
            "wall_s": time.perf_counter() - t0,
            "load_avg": os.getloadavg(),
            "mesh": args.mesh,
        }
        outp.write_text(json.dumps(out, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
