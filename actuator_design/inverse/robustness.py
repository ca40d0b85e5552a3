"""Robustness: the probability that a design meets each target when its material's modulus is uncertain.

The modulus is sampled as its :class:`~.materials.MaterialOption` states (the bench fit's 95 % interval
as a log-normal, the spread of the Shore-A relations as a log-uniform); each sample scales every modulus of
the nominal model by the factor f (Monte Carlo, ``n`` samples, seeded). The design is scored at each
sample (:func:`.responses.score`), and for every target and limit the fraction of samples that meet it is
its probability; ``all`` is the fraction meeting everything at once. ``spread`` gives the 5 %, 50 % and
95 % points of each angle target's angle and of the blocked force over the samples (what the uncertainty
does to the responses, beside whether they stay in tolerance). With ``n`` samples a probability has
a binomial standard error ``sqrt(P (1 - P) / n)`` (reported). The geometry is taken as exact: only the
material is uncertain here. A sample that misses a target by more than :data:`.responses.LAZY_ERRORS`
tolerances has no force (segmented tubes) or payload margin computed; it counts as not meeting them (it
cannot meet every target either).
"""

from __future__ import annotations

import math

import numpy as np

from actuator_design.inverse.responses import pressures_of, score
from hea_core.errors import HEAError

#: default number of modulus samples
N_SAMPLES = 64


def probabilities(design, option, targets, space=None, n=N_SAMPLES, seed=0) -> dict:
    """Probability of meeting each target and limit under ``option``'s modulus uncertainty."""
    rng = np.random.default_rng(seed)
    factors = option.factors(n, rng)
    labels = targets.labels()
    p = pressures_of(targets)
    met_t = np.zeros((factors.size, len(labels)), bool)
    met_l: dict[str, list[bool]] = {}
    met_all = np.zeros(factors.size, bool)
    angles, forces = [], []
    for i, f in enumerate(factors):
        try:
            sc = score(design, targets, space, option, model=option.sampled_model(f), pressures=p)
        except HEAError:
            for k in met_l:
                met_l[k].append(False)
            continue
        met_t[i] = sc.errors <= 1.0
        angles.append(sc.responses.get("angle_rad", []))
        if sc.force_N is not None:
            forces.append(sc.force_N)
        for k, v in sc.limits.items():
            if v is not None:
                met_l.setdefault(k, [False] * i).append(v <= 0)
            elif k in ("force", "payload"):  # left out for a sample far from a target: counted as not met
                met_l.setdefault(k, [False] * i).append(False)
        met_all[i] = sc.met
    n_s = max(factors.size, 1)
    out_t = [{"target": lab, "probability": float(met_t[:, j].mean())} for j, lab in enumerate(labels)]
    out_l = {k: float(np.mean(v)) for k, v in met_l.items()}
    pa = float(met_all.mean())
    q = (5, 50, 95)
    spread = {}
    if angles and angles[0]:
        a = np.degrees(np.asarray(angles, float))
        spread["angle_deg_p5_p50_p95"] = [np.percentile(a[:, j], q).tolist() for j in range(a.shape[1])]
    if forces:
        spread["force_N_p5_p50_p95"] = np.percentile(forces, q).tolist()
    return {
        "targets": out_t,
        "limits": out_l,
        "all": pa,
        "std_error": math.sqrt(pa * (1.0 - pa) / n_s),
        "spread": spread,
        "n_samples": int(factors.size),
        "seed": seed,
        "modulus_factor_range": [float(factors.min()), float(factors.max())] if factors.size else None,
        "distribution": option.spread,
        "uncertainty_source": option.uncertainty_source,
        "exact_modulus": option.mu_low_Pa is None,
    }
