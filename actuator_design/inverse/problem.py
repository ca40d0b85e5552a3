"""The inverse problem as a pymoo mixed-variable problem.

Variables (:mod:`.space`): ``material`` (Choice), ``wall`` and ``r_in`` (Integer, 0.1 mm grid), ``length``
(Real), and with more than one segment allowed ``n_seg`` (Integer) and per segment ``kind_i`` (Choice:
bending / extending), ``turns_i`` (Integer) and ``w_i`` (Real, length weight); a uniform tube has
``turns_0`` only.

Objectives (minimised): the targets' mismatch ``sum(e_i^2)`` (:mod:`.responses`), plus, when asked, the
negative blocked force (``max-force``) or the fill volume (``min-volume``); several objectives make it the
NSGA-II problem (rank and crowding survival on mixed variables), one the plain mixed-variable GA.
Constraint (``G <= 0``): the largest limit margin of :class:`~.responses.Score`.

Every evaluation is kept in the problem's ``archive`` list (variables, objectives, score), so the answer
can rank all designs the search has seen, not only its last population.
"""

from __future__ import annotations

from pymoo.core.problem import ElementwiseProblem
from pymoo.core.variable import Choice, Integer, Real

from actuator_design.geometry import SEGMENT_KINDS
from actuator_design.inverse.responses import pressures_of, score
from hea_core.errors import HEAError

#: objective value of a design the model cannot evaluate (kept finite: pymoo ranks it last)
BAD = 1e12


def variables(space) -> dict:
    """The pymoo variables of ``space``."""
    v = {
        "material": Choice(options=[m.name for m in space.materials]),
        "wall": Integer(bounds=space.grid(space.wall_m)),
        "r_in": Integer(bounds=space.grid(space.r_in_m)),
        "length": Real(bounds=space.length_m),
    }
    lo, hi = space.segments
    if hi > 1:
        if hi > lo:
            v["n_seg"] = Integer(bounds=(lo, hi))
        for i in range(hi):
            v[f"kind_{i}"] = Choice(options=list(SEGMENT_KINDS))
            v[f"turns_{i}"] = Integer(bounds=space.turns)
            v[f"w_{i}"] = Real(bounds=(0.2, 1.0))
    else:
        v["turns_0"] = Integer(bounds=space.turns)
    return v


def objectives(sc, targets) -> list[float]:
    """The objective vector of a score (module docstring)."""
    f = [sc.mismatch]
    if targets.objective == "max-force":
        f.append(-(sc.force_N or 0.0))
    elif targets.objective == "min-volume":
        f.append(sc.volume_m3 * 1e6)
    return f


class InverseProblem(ElementwiseProblem):
    """pymoo problem of ``targets`` over ``space`` (module docstring)."""

    def __init__(self, targets, space, **kw):
        self.targets = targets
        self.space = space
        self.pressures = pressures_of(targets)
        self.archive = []
        n_obj = 1 if targets.objective == "none" else 2
        super().__init__(vars=variables(space), n_obj=n_obj, n_ieq_constr=1, **kw)

    def score_of(self, x: dict, costly: bool = True):
        """``(design, option, score)`` of one variable dict; score None where the model cannot say.
        ``costly=False`` leaves the elastica's limits out (:func:`~.responses.score`)."""
        try:
            design, opt = self.space.design(x)
            sc = score(design, self.targets, self.space, opt, pressures=self.pressures, costly=costly)
        except HEAError:
            return None, None, None
        return design, opt, sc

    def _evaluate(self, x, out, *args, **kwargs):
        design, opt, sc = self.score_of(x)
        if sc is None:
            out["F"] = [BAD] * self.n_obj
            out["G"] = [BAD]
            return
        f = objectives(sc, self.targets)
        out["F"] = f
        out["G"] = [sc.constraint()]
        self.archive.append((dict(x), f, sc))
