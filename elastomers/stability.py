"""Drucker stability of an incompressible hyperelastic model over a stretch range.

Drucker's postulate asks that an increment of strain does positive work, ``d sigma : d eps > 0``. For an
incompressible solid the hydrostatic pressure does no work, so with the out-of-plane Cauchy stress
eliminated (plane stress, sigma_3 = 0) and logarithmic principal strains eps_i = ln l_i, the condition is
that the 2x2 tangent ``D_ij = d sigma_i / d eps_j`` (i, j = 1, 2) be positive definite:
``D11 + D22 > 0`` and ``D11 D22 - D12 D21 > 0`` (Abaqus Theory Manual, 4.6.1 "Hyperelastic material
behavior", stability check). For a hyperelastic model D is the Hessian of W in (eps1, eps2), hence
symmetric; it is computed here by central differences of
:meth:`~elastomers.hyperelastic.Hyperelastic.cauchy_stress_biaxial` (step 1e-5 in log stretch; the error
is O(1e-10) relative) and a state fails when the smallest eigenvalue of its symmetric part is below
-1e-7 times the matrix norm (a margin above the rounding of the differences).

The states examined are the three load cases (uniaxial, equibiaxial, planar) at stretches from
``stretch_range[0]`` (compression, < 1) to ``stretch_range[1]`` (tension), spaced evenly in log stretch,
as Abaqus does for its check of fitted coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hea_core.errors import ParameterError

_H = 1e-5


@dataclass
class StabilityReport:
    """Where a model is and is not Drucker-stable.

    Attributes
    ----------
    stable : bool
        True when no examined state fails.
    stretch_range : (float, float)
        The range examined.
    unstable : list of dict
        Contiguous failing intervals: ``{"mode", "stretch_from", "stretch_to"}``.
    outside_domain : list of dict
        Intervals where the model is undefined (e.g. beyond a Gent limit), not counted as unstable.
    """

    stable: bool
    stretch_range: tuple[float, float]
    unstable: list[dict] = field(default_factory=list)
    outside_domain: list[dict] = field(default_factory=list)
    I1_max: float | None = None

    def summary(self) -> str:
        lo, hi = self.stretch_range
        if self.stable:
            s = f"Drucker-stable in uniaxial, equibiaxial and planar tension/compression for stretch {lo:.3g}-{hi:.3g}"
            if self.I1_max is not None:
                s += f" up to I1 = {self.I1_max:.4g}"
        else:
            parts = [f"{u['mode']} stretch {u['stretch_from']:.3g}-{u['stretch_to']:.3g}" for u in self.unstable]
            s = "Drucker-unstable in " + "; ".join(parts)
        if self.outside_domain:
            s += "; model undefined in " + "; ".join(
                f"{u['mode']} stretch {u['stretch_from']:.3g}-{u['stretch_to']:.3g}" for u in self.outside_domain
            )
        return s

    def to_dict(self) -> dict:
        return {
            "stable": self.stable,
            "stretch_range": list(self.stretch_range),
            "unstable": self.unstable,
            "outside_domain": self.outside_domain,
            "I1_max": self.I1_max,
            "summary": self.summary(),
        }


def _mode_l1_l2(lam, mode):
    if mode == "uniaxial":
        return lam, lam**-0.5
    if mode == "equibiaxial":
        return lam, lam
    return lam, np.ones_like(lam)


def _intervals(lam, mask, mode):
    out = []
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return out
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    for a, b in zip(starts, ends):
        out.append({"mode": mode, "stretch_from": float(lam[a]), "stretch_to": float(lam[b])})
    return out


def tangent_log(model, l1, l2):
    """``D_ij = d sigma_i / d ln l_j`` (Pa), shape (..., 2, 2), by central differences."""
    l1 = np.asarray(l1, dtype=float)
    l2 = np.asarray(l2, dtype=float)
    e = np.exp(_H)
    s1p, s2p = model.cauchy_stress_biaxial(l1 * e, l2)
    s1m, s2m = model.cauchy_stress_biaxial(l1 / e, l2)
    t1p, t2p = model.cauchy_stress_biaxial(l1, l2 * e)
    t1m, t2m = model.cauchy_stress_biaxial(l1, l2 / e)
    D = np.empty(l1.shape + (2, 2))
    D[..., 0, 0] = (s1p - s1m) / (2 * _H)
    D[..., 1, 0] = (s2p - s2m) / (2 * _H)
    D[..., 0, 1] = (t1p - t1m) / (2 * _H)
    D[..., 1, 1] = (t2p - t2m) / (2 * _H)
    return D


def drucker_stability(model, stretch_range=(0.1, 10.0), n: int = 400, I1_max: float | None = None) -> StabilityReport:
    """Check Drucker stability of ``model`` in the three load cases over ``stretch_range``.

    Parameters
    ----------
    model : elastomers.hyperelastic.Hyperelastic
    stretch_range : (float, float)
        Lowest (< 1, compression) and highest (> 1, tension) stretch examined.
    n : int
        Number of stretches per load case (log-spaced; 1 is always included).
    I1_max : float, optional
        Examine only states with ``I1 <= I1_max``: a fit is judged over the deformations its data cover
        (measured by I1, which all three load cases share), not at equibiaxial stretches no test reached.

    Returns
    -------
    StabilityReport
    """
    lo, hi = float(stretch_range[0]), float(stretch_range[1])
    if not (0 < lo <= 1 <= hi and np.isfinite(hi)):
        raise ParameterError("stretch_range", stretch_range, "0 < low <= 1 <= high")
    lam = np.unique(np.r_[np.geomspace(lo, hi, max(int(n), 3)), 1.0])
    unstable, outside = [], []
    scale = max(abs(model.mu0), 1e-300)
    for mode in ("uniaxial", "equibiaxial", "planar"):
        l1, l2 = _mode_l1_l2(lam, mode)
        e = np.exp(2 * _H)
        ok = np.ones(lam.shape, dtype=bool)
        for a, b in ((l1 * e, l2 * e), (l1 / e, l2 / e), (l1 * e, l2 / e), (l1 / e, l2 * e)):
            ok &= model.in_domain(a, b, 1.0 / (a * b))
        bad = np.zeros(lam.shape, dtype=bool)
        if I1_max is not None:
            seen = l1**2 + l2**2 + 1.0 / (l1 * l2) ** 2 <= I1_max * (1 + 1e-12)
        else:
            seen = np.ones(lam.shape, dtype=bool)
        ok &= seen
        if ok.any():
            D = tangent_log(model, l1[ok], l2[ok])
            S = 0.5 * (D + np.swapaxes(D, -1, -2))
            tr = S[..., 0, 0] + S[..., 1, 1]
            det = S[..., 0, 0] * S[..., 1, 1] - S[..., 0, 1] * S[..., 1, 0]
            lmin = 0.5 * tr - np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
            # finite differences are accurate to ~1e-10 of the entries; a smallest eigenvalue within
            # 1e-7 of the matrix norm is neutral within rounding, not a failure (Ogden terms with large
            # |alpha| make the entries span many decades)
            norm = np.sqrt(np.sum(S * S, axis=(-1, -2)))
            bad[ok] = lmin < -1e-7 * np.maximum(norm, 1e-12 * scale)
        unstable += _intervals(lam, bad, mode)
        outside += _intervals(lam, ~ok & seen, mode)
    return StabilityReport(
        stable=not unstable,
        stretch_range=(lo, hi),
        unstable=unstable,
        outside_domain=outside,
        I1_max=None if I1_max is None else float(I1_max),
    )
