"""Fit the actuator models to bench data: one effective shear modulus per material, turns and test kind.

Models (``actuator_design``, Polygerinos et al. 2015, IEEE T-RO 31(3), adapted to the circular tube):

- bending tests: ``theta(p; mu) = actuator_design.bending.bending_angle(design, p, NeoHookean(mu))``;
- force tests: ``F(p; mu) = actuator_design.force.blocked_force(design, p, theta_c, NeoHookean(mu))``,
  with the contact angle ``theta_c`` of the test's metadata (the tube's angle where its tip meets the
  load cell; 0 = held straight, where the model's force ``p Q / L`` does not depend on the material and
  the modulus is not identifiable: the fit says so instead of returning a number).

Data fitted: the loading branch's plateau means (one value per repeat and step, at the plateau's mean
measured pressure), so the many samples of one plateau do not pose as independent evidence. Loading
only, as hyperelastic parameters are fitted to loading curves: the unloading branch carries the
viscoelastic and frictional loss (the hysteresis loop of :mod:`bench.analysis`) that an elastic model
does not have, and fitting it too biases the modulus low. Least squares in
``x = ln mu`` (a 7-point grid over a factor 10 either side of the Shore-A estimate, then a bounded Brent search
around the best grid point), then

    J_i = d f_i / d x (central difference),  r_i = f_i - y_i,  S_g = sum_{i in repeat g} J_i r_i
    se(x) = sqrt(G / (G - 1) sum_g S_g^2) / sum_i J_i^2          (G repeats over the group's tests)
    95 % CI of mu: exp(x +- t_{0.975, G-1} se(x))

the cluster-robust ("sandwich") variance with repeats as clusters (Liang & Zeger 1986, Biometrika 73(1);
Cameron & Miller 2015, J. Human Resources 50(2)), because a repeat's gain scatter moves all its steps
together, so plateaus are not independent. With one repeat it falls back to ``s^2 / sum J^2``
(``s^2 = SSR / (n - 1)``) and says so.

With only a few repeats (the paper's protocol, and the reference set's three) the interval is wide:
t_{0.975, 2} = 4.30. Compared with the Shore-A estimate of ``elastomers.hardness`` (Gent 1958, mu = E/3).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from actuator_design.bending import NO_BENDING, OK, layer_compliance_in_range, solve
from actuator_design.force import blocked_force
from actuator_design.geometry import Design
from elastomers.hardness import default_model
from elastomers.hyperelastic import NeoHookean
from elastomers.library import get_material
from hea_core.errors import HEAWarning, InputError, ModelError

#: search range of mu around the starting estimate (factor either side)
SEARCH_FACTOR = 10.0
#: points of the coarse grid in ln(mu) before the local search (spacing: a factor 100**(1/6) = 2.15)
GRID = 7
#: tolerance of the search in ln(mu): 0.3 %, well inside every interval the bench data give
XATOL = 3e-3
#: half-width of the 95 % interval of ln(mu) beyond which the modulus counts as not identified: the search's
#: own range (a factor SEARCH_FACTOR either side of the Shore-A estimate); data that do not bound mu more
#: tightly than the prior guess does say nothing about it
MAX_LN_HALF_WIDTH = math.log(SEARCH_FACTOR)


@dataclass
class GroupFit:
    """Fit of one (material, fiber_turns, kind) group; arrays for residual plots."""

    material: str
    fiber_turns: int
    kind: str
    test_ids: list[str]
    mu_Pa: float | None
    ci_Pa: tuple[float, float] | None
    rel_se: float | None
    rmse: float | None
    shore_mu_Pa: float | None
    true_mu_Pa: float | None
    pressure_Pa: np.ndarray = field(repr=False, default=None)
    observed: np.ndarray = field(repr=False, default=None)
    predicted: np.ndarray = field(repr=False, default=None)
    n_excluded: int = 0
    notes: list[str] = field(default_factory=list)

    def row(self) -> dict:
        return {
            "material": self.material,
            "fiber_turns": self.fiber_turns,
            "kind": self.kind,
            "n_tests": len(self.test_ids),
            "n_values": int(len(self.observed)),
            "mu_Pa": self.mu_Pa,
            "mu_ci_low_Pa": None if self.ci_Pa is None else self.ci_Pa[0],
            "mu_ci_high_Pa": None if self.ci_Pa is None else self.ci_Pa[1],
            "rel_std_error": self.rel_se,
            "rmse": self.rmse,
            "unit": "N" if self.kind == "force" else "rad",
            "shore_mu_Pa": self.shore_mu_Pa,
            "fit_over_shore": None if self.mu_Pa is None or not self.shore_mu_Pa else self.mu_Pa / self.shore_mu_Pa,
            "true_mu_Pa": self.true_mu_Pa,
            "n_excluded": self.n_excluded,
            "notes": "; ".join(self.notes),
        }


def shore_mu(material: str) -> float | None:
    """Shore-A neo-Hookean shear modulus of a library material (Gent 1958), None if not in the library."""
    from hea_core.errors import InputError

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", HEAWarning)
            return float(default_model(material).mu0)
    except InputError:
        return None


def _design(material, turns, geom):

    return Design(
        material=material,
        fiber_turns=int(turns),
        length_m=float(geom["length_m"]),
        r_out_m=float(geom["r_out_m"]),
        r_in_m=float(geom["r_in_m"]),
    )


def _predict(design, kind, p, theta_c, mu):
    """Model values at pressures ``p`` and a mask of points inside the model's range."""

    model = NeoHookean(mu)
    if not layer_compliance_in_range(design, model):  # a modulus so stiff the yarn no longer limits strain
        return np.full(len(p), np.nan), np.zeros(len(p), bool)
    sol = solve(design, p, model=model)
    ok = (sol.status == OK) | (sol.status == NO_BENDING)
    if kind == "bending":
        return np.asarray(sol.angle_rad, float), ok
    return np.asarray(blocked_force(design, p, angle_rad=theta_c, model=model), float), ok


def fit_group(points: pd.DataFrame, kind: str, true_mu: float | None = None) -> GroupFit:
    """Fit mu to the points of one (material, fiber_turns, kind) group (see the module docstring)."""
    from scipy.optimize import minimize_scalar
    from scipy.stats import t as student_t

    col = "force_N" if kind == "force" else "angle_rad"
    material = str(points["material"].iloc[0])
    turns = int(points["fiber_turns"].iloc[0])
    geom = points[["length_m", "r_out_m", "r_in_m"]].drop_duplicates()
    notes = []
    if len(geom) > 1:
        raise ModelError(f"{material}, {turns} turns: tests of different geometry in one group")
    thc = points["contact_angle_rad"].drop_duplicates()
    if len(thc) > 1:
        raise ModelError(f"{material}, {turns} turns: force tests with different contact angles in one group")
    theta_c = float(thc.iloc[0] or 0.0)
    design = _design(material, turns, geom.iloc[0])
    loading = points[points["direction"] == "load"]
    pm = loading.groupby(["test_id", "repeat", "step"], as_index=False).agg(p=("pressure_Pa", "mean"), y=(col, "mean"))
    p, y = pm["p"].to_numpy(), pm["y"].to_numpy()
    mu_s = shore_mu(material)
    start = mu_s or 1e6
    lo, hi = math.log(start / SEARCH_FACTOR), math.log(start * SEARCH_FACTOR)

    def ssr(x):
        f, ok = _predict(design, kind, p, theta_c, math.exp(x))
        return float(np.sum(np.where(ok, (f - y) ** 2, 0.0)) + (~ok).sum() * float(np.var(y) + 1.0))

    # a coarse grid first: where the model stops responding (no bending, or a stiff tube that never
    # reaches the load cell) the sum of squares is flat, and a local search started there stays there
    grid = np.linspace(lo, hi, GRID)
    i = int(np.argmin([ssr(g) for g in grid]))
    res = minimize_scalar(
        ssr, bounds=(grid[max(i - 1, 0)], grid[min(i + 1, GRID - 1)]), method="bounded", options={"xatol": XATOL}
    )
    x = float(res.x)
    f, ok = _predict(design, kind, p, theta_c, math.exp(x))
    n_excl = int((~ok).sum())
    if n_excl:
        notes.append(f"{n_excl} plateau(s) outside the model's range at the fitted modulus were left out")
    h = 1e-3
    fp, _ = _predict(design, kind, p, theta_c, math.exp(x + h))
    fm, _ = _predict(design, kind, p, theta_c, math.exp(x - h))
    J = ((fp - fm) / (2 * h))[ok]
    r = (f - y)[ok]
    n = int(ok.sum())
    rmse = float(math.sqrt(np.mean(r**2))) if n else None  # no point inside the model: undefined, not NaN
    jj = float(np.sum(J**2))
    scale = float(np.max(np.abs(y))) if len(y) else 1.0
    mu, ci, rel = math.exp(x), None, None
    at_bound = min(x - lo, hi - x) < 1e-3
    if n < 2 or jj <= (1e-6 * max(scale, 1e-12)) ** 2 * n or at_bound:
        notes.append(
            "modulus not identifiable from these data (the model barely depends on it"
            + (", e.g. a force test held straight" if kind == "force" and theta_c == 0 else "")
            + (", or the fit ran to its search bound" if at_bound else "")
            + ")"
        )
        mu = None
    else:
        clusters = (pm["test_id"].astype(str) + "#" + pm["repeat"].astype(str)).to_numpy()[ok]
        names = np.unique(clusters)
        if len(names) >= 2:
            # cluster-robust (sandwich) variance over repeats: a repeat's scatter moves all its steps
            score = np.array([np.sum((J * r)[clusters == c]) for c in names])
            G = len(names)
            se = math.sqrt(G / (G - 1) * float(np.sum(score**2))) / jj
            dof = G - 1
        else:
            se = math.sqrt(float(np.sum(r**2)) / (n - 1) / jj)
            dof = n - 1
            notes.append("one repeat only: interval from the plateau scatter, assuming independent plateaus")
        tq = float(student_t.ppf(0.975, dof))
        if not tq * se < MAX_LN_HALF_WIDTH:
            # an interval wider than the search range says the data do not bound the modulus (a force test
            # whose model barely moves with mu, or a model that cannot follow the data)
            notes.append(
                f"modulus not identifiable from these data (95 % interval of ln mu +- {tq * se:.3g}"
                + (", a force test held straight" if kind == "force" and theta_c == 0 else "")
                + ")"
            )
            mu = None
        else:
            ci = (math.exp(x - tq * se), math.exp(x + tq * se))
            rel = se  # se of ln mu is the relative standard error of mu
    return GroupFit(
        material,
        turns,
        kind,
        sorted(points["test_id"].unique()),
        mu,
        ci,
        rel,
        rmse,
        mu_s,
        true_mu,
        p,
        y,
        f,
        n_excl,
        notes,
    )


#: bump when the fitting method changes, so results cached in a store are recomputed
FIT_VERSION = (
    "bench.fit/5 loading-plateaus grid7+brent xatol3e-3 cluster-robust-ci max-ln-half-width-ln10 nh-wall-closed-form"
    " yarn-delta<=0.5"
)


def _fingerprint(g: pd.DataFrame) -> str:
    import hashlib
    import json

    parts = [FIT_VERSION] + sorted(f"{t}:{s}" for t, s in zip(g["test_id"], g["sha256"]))
    return hashlib.sha256(json.dumps(parts).encode()).hexdigest()


def _to_json(f: GroupFit) -> dict:
    d = {
        k: getattr(f, k)
        for k in (
            "material",
            "fiber_turns",
            "kind",
            "test_ids",
            "mu_Pa",
            "ci_Pa",
            "rel_se",
            "rmse",
            "shore_mu_Pa",
            "true_mu_Pa",
            "n_excluded",
            "notes",
        )
    }
    for k in ("pressure_Pa", "observed", "predicted"):
        d[k] = np.asarray(getattr(f, k), float).tolist()
    return d


def _from_json(d: dict) -> GroupFit:
    d = dict(d)
    for k in ("pressure_Pa", "observed", "predicted"):
        d[k] = np.asarray(d[k], float)
    d["ci_Pa"] = None if d["ci_Pa"] is None else tuple(d["ci_Pa"])
    return GroupFit(**d)


def known_material(tests: pd.DataFrame, material: str, where="the store") -> str:
    """``material`` as stored (library spelling, so ``pdms`` finds ``PDMS``); an :class:`InputError`
    listing the materials with actuator tests when ``tests`` has none of it."""

    stored = sorted(tests["material"].unique())
    name = material
    if material not in stored:
        try:
            name = get_material(material).name
        except InputError:
            name = material
    if name not in stored:
        lib = ""
        try:
            get_material(material)
        except InputError:
            lib = " (nor is it a library material: hea materials list)"
        raise InputError(
            f"no actuator tests of material {material!r} in {where}{lib}; materials with actuator tests: "
            + (", ".join(stored) if stored else "none (hea bench ingest FILES first)")
        )
    return name


def fit_groups(store, material: str | None = None, use_cache: bool = True) -> list[GroupFit]:
    """Fits of every (material, fiber_turns, kind) group of actuator tests in the store.

    An unknown ``material`` (none of its actuator tests in the store) is an :class:`InputError` listing
    the stored ones. Results are kept in the store's ``fit_cache`` under a fingerprint of the group's test ids, their
    source files' sha256 and :data:`FIT_VERSION`, so ``hea bench fit`` and the report fit once; any new
    or different test in a group changes the fingerprint and refits it.
    """
    tests = store.tests()
    tests = tests[tests["kind"].isin(["force", "bending"])]
    if material is not None:
        tests = tests[tests["material"] == known_material(tests, material, store.path)]
    out = []
    for (mat, turns, kind), g in tests.groupby(["material", "fiber_turns", "kind"], sort=True):
        key, fp = f"{mat}|{int(turns)}|{kind}", _fingerprint(g)
        hit = store.cached(key, fp) if use_cache else None
        if hit is not None:
            out.append(_from_json(hit))
            continue
        pts = pd.concat([store.points(test_id=t) for t in g["test_id"]], ignore_index=True)
        trues = g["true_mu_Pa"].dropna().unique()
        res = fit_group(pts, kind, float(trues[0]) if len(trues) == 1 else None)
        if use_cache:
            store.save_cached(key, fp, _to_json(res))
        out.append(res)
    return out


def fit_all(store, material: str | None = None, use_cache: bool = True) -> pd.DataFrame:
    """One row per (material, fiber_turns, kind): fitted mu with 95 % CI, Shore-A mu, ratio, rmse."""
    rows = [g.row() for g in fit_groups(store, material, use_cache)]
    cols = [
        "material",
        "fiber_turns",
        "kind",
        "n_tests",
        "n_values",
        "mu_Pa",
        "mu_ci_low_Pa",
        "mu_ci_high_Pa",
        "rel_std_error",
        "rmse",
        "unit",
        "shore_mu_Pa",
        "fit_over_shore",
        "true_mu_Pa",
        "n_excluded",
        "notes",
    ]
    return pd.DataFrame(rows, columns=cols)
