"""The search: pymoo's mixed-variable genetic algorithm (NSGA-II survival with two objectives), then a
scipy polish of the continuous variables of the best designs.

1. Global: :class:`pymoo.core.mixed.MixedVariableGA` on :class:`~.problem.InverseProblem` (material,
   segment kinds, turns, wall and radius on their grid, length), with
   :class:`pymoo.operators.survival.rank_and_crowding.RankAndCrowding` (NSGA-II's non-dominated sorting
   and crowding distance, Deb et al. 2002, IEEE TEC 6(2)) when an extra objective is asked. Constraints by
   pymoo's feasibility-first comparison.
2. Candidates: every design the search evaluated (the archive), distinct, ranked: designs meeting every
   target and limit first (by the extra objective, else by mismatch), then the rest by constraint and
   mismatch; one design per (material, segment kinds, turns, wall, radius).
3. Polish: the mismatch of each kept candidate minimised over its continuous variables (length and the
   segment weights; material, turns and grid values fixed) by scipy's bounded Powell method (Powell 1964),
   a penalty ``1e3 max(0, G)^2`` keeping the limits. The elastica's limits (a segmented tube's force, a
   payload) are left out of the inner loop and checked on the polished design: if it breaks a limit the
   candidate held, the candidate is kept unpolished.

The random seed is a parameter (default 1): the same seed gives the same answer.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pymoo.core.mixed import MixedVariableGA
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.optimize import minimize as pymoo_minimize
from scipy.optimize import minimize as scipy_minimize

from actuator_design.inverse.problem import InverseProblem, objectives

#: defaults: population, generations, candidates kept; a path or segments in series take the larger budget
#: (perf/bench_inverse.py: the extend-then-bend path needs about 5000 evaluations to find its kinds)
POP_SIZE = 30
N_GEN = 30
POP_SIZE_LARGE = 60
N_GEN_LARGE = 80
N_CANDIDATES = 8
#: wall seconds an evaluation of the reduced model costs: perf/RESULTS.md (inverse design: 900 evaluations
#: with polish and probabilities in 3.7 s of one core, a path's 4800 in 32 s); for refusals, not a measurement
EVALUATION_SECONDS = 5e-3


def search_seconds(pop_size: float, n_gen: float) -> float:
    """About how long (s) a search of ``pop_size`` x ``n_gen`` evaluations takes (time, not memory, limits
    the search): ``pop_size * n_gen * EVALUATION_SECONDS``."""
    return float(pop_size) * float(n_gen) * EVALUATION_SECONDS


def samples_seconds(samples: float) -> float:
    """About how long (s) the probabilities take: ``samples`` model evaluations for each of the
    :data:`N_CANDIDATES` candidates."""
    return float(samples) * N_CANDIDATES * EVALUATION_SECONDS


def budget(targets, space, pop_size=None, n_gen=None) -> tuple[int, int]:
    """Population and generations: the given ones, else the defaults of the problem's kind."""
    large = targets.path is not None or space.segments[1] > 1
    return (
        pop_size if pop_size is not None else (POP_SIZE_LARGE if large else POP_SIZE),
        n_gen if n_gen is not None else (N_GEN_LARGE if large else N_GEN),
    )


@dataclass
class Candidate:
    """One proposed design with its score (and, later, robustness and FEM check)."""

    x: dict
    design: object
    option: object
    score: object
    objectives: list
    robustness: dict = field(default_factory=dict)
    fem: dict = field(default_factory=dict)
    origin: str = "search"

    @property
    def key(self):
        kinds = tuple(s.kind for s in self.design.segments)
        turns = tuple(s.fiber_turns for s in self.design.segments)
        # turns beyond ~60 change little (data/design/README.md): one candidate per section and kinds
        return (self.option.name, kinds, self.x["wall"], self.x["r_in"], tuple(t >= 60 for t in turns))


def rank_key(c: Candidate, by_probability: bool = False):
    """Sort key: designs meeting every target and limit first (with ``by_probability`` the highest
    probability of meeting them all first), then the extra objective, else the mismatch; the rest by how
    far they break a limit, then by mismatch."""
    sc = c.score
    if sc.met:
        extra = c.objectives[1] if len(c.objectives) > 1 else sc.mismatch
        p = -(c.robustness.get("all") or 0.0) if by_probability else 0.0
        return (0, p, extra, sc.mismatch)
    return (1, max(sc.constraint(), 0.0), sc.mismatch, 0.0)


def _continuous(x: dict) -> list[str]:
    return ["length"] + sorted(k for k in x if k.startswith("w_") and int(k[2:]) < int(x.get("n_seg", 1)))


def polish(problem: InverseProblem, cand: Candidate, maxiter: int = 200) -> Candidate:
    """The candidate with its continuous variables polished by scipy (module docstring, step 3)."""
    if not (problem.targets.angles or problem.targets.tips or problem.targets.path is not None):
        return cand
    if cand.score.met and cand.score.mismatch < 1e-6:
        return cand  # already exact to a millionth of the tolerances
    names = _continuous(cand.x)
    space = problem.space
    bounds = [space.length_m if n == "length" else (0.2, 1.0) for n in names]
    best = {"x": cand.x, "v": np.inf, "r": None}

    def fun(v):
        x = dict(cand.x)
        x.update({n: float(val) for n, val in zip(names, v)})
        design, opt, sc = problem.score_of(x, costly=False)
        if sc is None:
            return 1e12
        val = sc.mismatch + 1e3 * max(sc.constraint(), 0.0) ** 2
        if val < best["v"]:
            best.update(x=x, v=val, r=(design, opt, sc))
        return val

    x0 = [float(cand.x[n]) for n in names]
    fun(x0)
    scipy_minimize(fun, x0, method="Powell", bounds=bounds, options={"maxiter": maxiter, "xtol": 1e-6, "ftol": 1e-10})
    if best["r"] is None:
        return cand
    design, opt, sc = problem.score_of(best["x"])  # with every limit
    if sc is None or sc.constraint() > max(cand.score.constraint(), 0.0):
        return cand
    return Candidate(best["x"], design, opt, sc, objectives(sc, problem.targets))


def run(targets, space, pop_size=None, n_gen=None, n_candidates=N_CANDIDATES, seed=1, initial=None):
    """``(candidates, problem, stats)``: the ranked, polished candidates (module docstring).

    ``initial`` (optional): variable dicts put into the first population (e.g. a design to refine).
    """
    pop_size, n_gen = budget(targets, space, pop_size, n_gen)
    problem = InverseProblem(targets, space)
    survival = RankAndCrowding() if problem.n_obj > 1 else None
    kw = {"survival": survival} if survival is not None else {}
    if initial:
        from pymoo.core.mixed import MixedVariableSampling
        from pymoo.core.population import Population

        extra = MixedVariableSampling()(problem, max(pop_size - len(initial), 0)).get("X").tolist()
        kw["sampling"] = Population.new(X=np.array(list(initial) + extra, dtype=object))
    algo = MixedVariableGA(pop_size=pop_size, **kw)
    res = pymoo_minimize(problem, algo, ("n_gen", n_gen), seed=seed, verbose=False)
    seen = {}
    for x, f, sc in problem.archive:
        design, opt = space.design(x)
        c = Candidate(x, design, opt, sc, f)
        k = c.key
        if k not in seen or rank_key(c) < rank_key(seen[k]):
            seen[k] = c
    ranked = sorted(seen.values(), key=rank_key)
    kept = [polish(problem, c) for c in ranked[: max(n_candidates, 1)]]
    kept.sort(key=rank_key)
    stats = {
        "algorithm": "pymoo MixedVariableGA" + (" with NSGA-II rank-and-crowding survival" if survival else ""),
        "pop_size": pop_size,
        "n_gen": n_gen,
        "evaluations": len(problem.archive),
        "seed": seed,
        "polish": "scipy.optimize.minimize, bounded Powell, over length and segment weights",
        "pymoo_evaluations": int(res.algorithm.evaluator.n_eval),
    }
    return kept, problem, stats
