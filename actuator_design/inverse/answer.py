"""The inverse design, end to end: search, robustness, FEM check, choice, and the answer document.

:func:`design_inverse` runs the steps and says what it did in the answer:

1. the search (:mod:`.search`: pymoo, then the scipy polish) proposes up to ``n_candidates`` designs;
2. each is scored under its material's modulus uncertainty (:mod:`.robustness`);
3. ranking: designs the model says meet every target and limit first, among them the **highest
   probability of meeting them all** first (the rule stated in the answer), then the extra objective
   (most force / least volume) or the smallest mismatch; then the designs that miss, by how far;
4. the first ``n_fem`` are checked by the FEM in parallel (:mod:`.verify`); the chosen design is the first
   in that order the FEM confirms; if none is confirmed, the checked design closest to the targets by the
   FEM is corrected by output space mapping
   (:mod:`.mapping`: the first round the FEM-over-model factors and shifts, later rounds a Broyden-updated
   map) for up to ``fem_rounds`` rounds, each checked by the FEM again (also when the model alone could not
   meet every target: the FEM's error is what the correction removes); a mapping that stalls (a round not
   bringing the FEM's worst error below 0.97 of its best: the continuous variables cannot reach the aim)
   restarts from the next checked design; if no round meets the targets, the checked design closest to them
   by the FEM is the answer;
5. the answer states, for the chosen design, its targets' errors by the model and by the FEM, the model's
   error against the FEM, the probabilities and the strength margin (or "unknown").

``n_fem=0`` skips the FEM (the answer then says the design is unchecked).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from actuator_design.inverse import robustness, search, verify
from actuator_design.inverse.mapping import Mapping, fem_vector, model_vector
from actuator_design.inverse.space import variables_of
from actuator_design.inverse.strength import strength_report

RULE = (
    "designs the reduced model says meet every target and limit, ranked by the probability of meeting them "
    "all under the material's modulus uncertainty (highest first), then by {tie}; the chosen design is the "
    "first of them the FEM confirms"
)


@dataclass
class InverseResult:
    """What :func:`design_inverse` found (``to_dict`` is the CLI's ``--json``)."""

    targets: object
    space: object
    candidates: list
    chosen: object
    rounds: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)
    fem_checked: bool = False

    @property
    def rule(self) -> str:
        tie = {"max-force": "the largest blocked force", "min-volume": "the smallest fill volume"}.get(
            self.targets.objective, "the smallest mismatch"
        )
        return RULE.format(tie=tie)

    def candidate_dict(self, c) -> dict:
        d = c.design
        sc = c.score
        out = {
            "origin": c.origin,
            "material": c.option.name,
            "design": d.to_dict(),
            "segments": [
                {"kind": s.kind, "length_mm": s.length_m * 1e3, "fiber_turns": s.fiber_turns} for s in d.segments
            ],
            "length_mm": d.length_m * 1e3,
            "wall_mm": d.wall_thickness_m * 1e3,
            "r_in_mm": d.r_in_m * 1e3,
            "r_out_mm": d.r_out_m * 1e3,
            "fiber_turns": d.fiber_turns,
            "model": {
                "target_errors": [float(e) for e in sc.errors],
                "limits": sc.limits,
                "met": sc.met,
                "mismatch": sc.mismatch,
                "force_N": sc.force_N,
                "volume_ml": sc.volume_m3 * 1e6,
                "responses": _responses_out(sc.responses),
            },
            "strength": strength_report(sc.max_stretch, c.option, self.targets.strength_fraction),
            # the FEM's largest far-side stretch of the checked design, against the same criterion
            "strength_fem": None
            if not c.fem or (c.fem.get("responses") or {}).get("max_stretch") is None
            else strength_report(c.fem["responses"]["max_stretch"], c.option, self.targets.strength_fraction),
            "probabilities": c.robustness,
            "fem": None if not c.fem else {k: v for k, v in c.fem.items() if k != "centrelines"},
        }
        return out

    def to_dict(self) -> dict:
        ch = self.chosen
        fem_ok = bool(ch.fem.get("met")) if ch.fem else None
        return {
            "targets": self.targets.to_dict(),
            "target_labels": self.targets.labels(),
            "limit_labels": self.targets.limit_labels(),
            "space": self.space.to_dict(),
            "materials": [m.to_dict() for m in self.space.materials],
            "rule": self.rule,
            "chosen": self.candidate_dict(ch),
            "chosen_fem_confirmed": fem_ok,
            "verdict": _verdict(ch, fem_ok, self.fem_checked, sum(1 for r in self.rounds if r.get("round", 0) > 0)),
            "candidates": [self.candidate_dict(c) for c in self.candidates],
            "fem_rounds": self.rounds,
            "search": self.stats,
        }

    def choice(self) -> dict:
        """The ``choice`` entry of design.json: the rule, the targets and the checks."""
        d = self.to_dict()
        return {
            "rule": "inverse",
            "rule_text": self.rule,
            "targets": d["targets"],
            "probabilities": d["chosen"]["probabilities"],
            "fem_check": d["chosen"]["fem"],
            "strength": d["chosen"]["strength"],
            "verdict": d["verdict"],
        }


def _responses_out(r: dict) -> dict:
    out = {}
    if "angle_rad" in r:
        out["angle_deg"] = [math.degrees(a) for a in r["angle_rad"]]
    if "tip_m" in r:
        out["tip_mm"] = [[v[0] * 1e3, v[1] * 1e3, math.degrees(v[2])] for v in r["tip_m"]]
    if "path_m" in r:
        out["path_mm"] = [[v * 1e3 for v in r["path_m"][0]], [v * 1e3 for v in r["path_m"][1]]]
    for k in ("force_N", "max_stretch", "payload_tip_y_m"):
        if k in r:
            out[k] = r[k]
    out["volume_ml"] = r["volume_m3"] * 1e6
    return out


def _verdict(c, fem_ok, checked, mapped=0) -> str:
    p = c.robustness.get("all") if c.robustness else None
    prob = "" if p is None else f"; probability of meeting every target under the modulus uncertainty {p:.2f}"
    if checked and fem_ok:
        how = (
            "in the reduced model and by the FEM"
            if c.score.met
            else f"by the FEM, the model aimed at targets corrected by output space mapping ({mapped} round(s))"
        )
        return f"meets every target and limit {how}" + prob
    if not c.score.met:
        return "no design found that meets every target and limit; the closest is shown" + prob
    if not checked:
        return "meets every target and limit in the reduced model; not checked by the FEM" + prob
    return "meets every target and limit in the reduced model, but the FEM does not confirm it" + prob


def design_inverse(
    targets,
    space,
    *,
    pop_size=None,
    n_gen=None,
    n_candidates=search.N_CANDIDATES,
    seed=1,
    n_samples=robustness.N_SAMPLES,
    n_fem=3,
    fem_rounds=4,
    fem_mesh="coarse",
    executor="dask",
    cache_dir=None,
    n_workers=None,
    progress=None,
) -> InverseResult:
    """Inverse design of ``targets`` over ``space`` (module docstring). ``progress(fraction, text)``."""
    say = progress or (lambda f, t: None)
    t0 = time.perf_counter()
    say(0.0, "searching")
    cands, problem, stats = search.run(targets, space, pop_size, n_gen, n_candidates, seed)
    stats["search_s"] = time.perf_counter() - t0
    say(0.4, "modulus uncertainty")
    for c in cands:
        c.robustness = robustness.probabilities(c.design, c.option, targets, space, n_samples, seed)
    cands = sorted(cands, key=lambda c: search.rank_key(c, by_probability=True))
    stats["robustness_s"] = time.perf_counter() - t0 - stats["search_s"]
    chosen, rounds = cands[0], []
    checked = n_fem > 0
    if checked:
        say(0.5, f"FEM check of {min(n_fem, len(cands))} design(s)")
        t1 = time.perf_counter()
        verify.check(cands[:n_fem], targets, fem_mesh, executor, cache_dir, n_workers)
        confirmed = [c for c in cands[:n_fem] if c.fem.get("met")]
        rounds.append({"round": 0, "checked": min(n_fem, len(cands)), "confirmed": len(confirmed)})
        if confirmed:
            chosen = confirmed[0]
        else:
            # the mapping starts from the checked design the FEM puts closest to the targets, the others
            # wait in that order for a mapping that stalls
            queue = sorted(cands[:n_fem], key=_fem_worst)
            ctx = (targets, space, problem, fem_mesh, cache_dir, n_workers, seed, n_samples)
            mapped = _map(
                queue,
                ctx,
                fem_rounds,
                rounds,
                lambda k: say(0.5 + 0.4 * k / (fem_rounds + 1), f"output space mapping, round {k}"),
            )
            for c in reversed(mapped):
                cands.insert(0, c)
            met = [c for c in mapped if c.fem.get("met")]
            # none met: the checked design closest to the targets by the FEM
            seen = [c for c in cands if c.fem and c.fem.get("errors")]
            chosen = met[0] if met else min(seen, key=_fem_worst)
        stats["fem_s"] = time.perf_counter() - t1
    stats["total_s"] = time.perf_counter() - t0
    say(1.0, "done")
    return InverseResult(targets, space, cands, chosen, rounds, stats, checked)


#: a mapping round whose worst FEM error is above this share of its start's best has stalled
STALL = 0.97


def _start(c, targets):
    """A new mapping at checked candidate ``c`` (None where the FEM did not reach a target pressure)."""
    f0 = fem_vector(c.fem["responses"], targets)
    if f0 is None or verify.corrections(c.score, c.fem["responses"], targets) is None:
        return None
    mp = Mapping(targets)
    mp.observe(model_vector(c.score, targets), f0)
    return mp


def _map(queue, ctx, fem_rounds, rounds, say) -> list:
    """Up to ``fem_rounds`` rounds of output space mapping from the first of ``queue`` (checked candidates,
    closest by the FEM first); where a round does not bring the worst FEM error below :data:`STALL` times the
    best so far from that start (the model cannot reach the aim with the continuous variables alone), the
    next candidate of the queue starts a new mapping. Returns the new designs, the latest first."""
    targets, space, problem, fem_mesh, cache_dir, n_workers, seed, n_samples = ctx
    out, queue = [], list(queue)
    base = mapping = None
    best = math.inf
    for k in range(1, fem_rounds + 1):
        while mapping is None and queue:
            base = queue.pop(0)
            mapping, best = _start(base, targets), _fem_worst(base)
        if mapping is None:
            rounds.append({"round": k, "stopped": "the FEM did not reach every target pressure"})
            break
        say(k)
        kw = verify.corrections(base.score, base.fem["responses"], targets)
        limits = {key: kw[key] for key in ("force_factor", "volume_factor") if key in (kw or {})}
        shifted, kw = mapping.scaled_targets(limits) if mapping.m.size else (targets.scaled(**limits), limits)
        new = _refine(shifted, space, variables_of(base.design, base.option.name), seed, base)
        # the corrected model (the model mapped onto the FEM) is what the shifted targets encode
        new.robustness = robustness.probabilities(new.design, new.option, shifted, space, n_samples, seed)
        new.robustness["model"] = "the reduced model corrected by the FEM (output space mapping)"
        # the refined design is scored against the original targets for the report
        new.score = problem.score_of(new.x)[2]
        verify.check([new], targets, fem_mesh, "serial", cache_dir, n_workers)
        new.origin = f"output space mapping, round {k}"
        out.insert(0, new)
        worst = _fem_worst(new)
        row = {
            "round": k,
            "corrections": {
                key: (v.tolist() if hasattr(v, "tolist") else v) for key, v in kw.items() if key != "path_shift"
            },
            "jacobian_updates": mapping.updates,
            "fem_met": bool(new.fem.get("met")),
            "fem_errors": new.fem.get("errors"),
            "model_error": new.fem.get("model_error"),
        }
        rounds.append(row)
        if new.fem.get("met"):
            break
        f_new = fem_vector(new.fem["responses"], targets)
        if f_new is None or (worst > STALL * best and queue):
            row["next"] = "stalled: the next checked design starts a new mapping"
            mapping = None
            continue
        mapping.observe(model_vector(new.score, targets), f_new)
        base, best = new, min(best, worst)
    return out


def _fem_worst(c) -> float:
    """The largest FEM error of a checked candidate (a target the FEM did not reach counts as infinite)."""
    return max((math.inf if e is None else e for e in c.fem["errors"]), default=math.inf)


def _refine(shifted, space, start: dict, seed, base):
    """The base design re-aimed at the shifted targets: its material, kinds and turns fixed, the
    continuous variables polished against the shifted targets, the grid values kept."""
    from actuator_design.inverse.problem import InverseProblem, objectives

    prob = InverseProblem(shifted, space)
    design, opt, sc = prob.score_of(start)
    c = search.Candidate(start, design, opt, sc, objectives(sc, shifted))
    out = search.polish(prob, c, maxiter=400)
    return search.Candidate(out.x, out.design, out.option, out.score, out.objectives)
