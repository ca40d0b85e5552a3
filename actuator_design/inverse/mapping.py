"""Output space mapping with a Broyden-updated response Jacobian: where the model must aim so the FEM meets
the targets.

The targets' responses form one vector ``r`` (SI): every target angle (rad), every target tip's ``x, y``
(m), every path point's ``x_k, y_k`` (m), in that order (:func:`target_vector`, :func:`model_vector`,
:func:`fem_vector` read it from the targets, the model's score and the FEM's responses). At round k the
design x_k has the model's response ``m_k`` and the FEM's ``f_k``. Near x_k the FEM is taken as an affine map
of the model (Bandler et al. 2004, "Space mapping: the state of the art", IEEE T-MTT 52(1) 337-361, output
space mapping; its first-order form is the manifold mapping of Echeverria & Hemker 2005, "Space mapping and
defect correction", CMAM 5(2) 107-136)::

    f(x) ~ f_k + S_k (m(x) - m_k)

so the FEM meets the targets t where the model reaches

    m* = m_k + S_k^-1 (t - f_k)                                                   (the aim)

``S_0`` is diagonal: ``f_0 / m_0`` for an angle (the multiplicative correction ``c = FEM / model``: the first
aim is ``t / c``, the plain output space mapping of earlier rounds) and 1 for a tip or path coordinate (the
additive shift ``d = FEM - model``: the first aim is ``t - d``). After each FEM check the Jacobian is updated
by Broyden's rank-one secant formula (Broyden 1965, Math. Comp. 19(92) 577-593, his "good" update)::

    S_{k+1} = S_k + (df - S_k dm) dm^T / (dm^T dm),     dm = m_{k+1} - m_k,  df = f_{k+1} - f_k

so that ``S_{k+1} dm = df``: with one target this is the secant method on the model's response, which
converges where the model's error changes between designs (a plain multiplicative correction there only
repeats the last error's ratio). An update is skipped when ``dm`` is below :data:`MIN_STEP` of the response
scale (no new information). Limits (force, volume) keep their multiplicative factors (:mod:`.verify`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: smallest model step (relative to the responses' scale) that updates the Jacobian
MIN_STEP = 1e-9


def target_vector(targets) -> np.ndarray:
    """The targets' responses ``t`` (module docstring's order)."""
    out = [t.angle_rad for t in targets.angles]
    for t in targets.tips:
        out += [t.x_m, t.y_m]
    if targets.path is not None:
        out += [*targets.path.x_m, *targets.path.y_m]
    return np.asarray(out, float)


def model_vector(score, targets) -> np.ndarray:
    """The model's responses ``m`` of a :class:`~.responses.Score`."""
    r = score.responses
    out = list(r.get("angle_rad", []))
    for v in r.get("tip_m", []):
        out += [v[0], v[1]]
    if targets.path is not None:
        out += [*r["path_m"][0], *r["path_m"][1]]
    return np.asarray(out, float)


def fem_vector(fr: dict, targets) -> np.ndarray | None:
    """The FEM's responses ``f`` (:func:`.verify.fem_responses`); None where the FEM lacks one."""
    out = list(fr["angle_rad"])
    for v in fr["tip_m"]:
        out += [None, None] if v is None else [v[0], v[1]]
    if targets.path is not None:
        if fr["path_m"] is None:
            return None
        out += [*fr["path_m"][0], *fr["path_m"][1]]
    if any(v is None for v in out):
        return None
    return np.asarray(out, float)


def n_angles(targets) -> int:
    return len(targets.angles)


@dataclass
class Mapping:
    """The affine FEM-of-model map of the module docstring, updated round by round."""

    targets: object
    S: np.ndarray | None = None
    m: np.ndarray | None = None
    f: np.ndarray | None = None
    updates: int = 0

    def observe(self, m: np.ndarray, f: np.ndarray) -> None:
        """Take the model's and the FEM's responses of a newly checked design (the first sets ``S_0``)."""
        m, f = np.asarray(m, float), np.asarray(f, float)
        if self.S is None:
            d = np.ones(m.size)
            k = n_angles(self.targets)
            # a model angle of 0 (no bending) gives no factor: start additive there
            d[:k] = np.where(m[:k] > 0, f[:k] / np.where(m[:k] > 0, m[:k], 1.0), 1.0)
            self.S = np.diag(d)
        elif m.size:
            dm, df = m - self.m, f - self.f
            scale = max(float(np.max(np.abs(self.m))), 1e-12)
            if float(np.linalg.norm(dm)) > MIN_STEP * scale:
                self.S = self.S + np.outer(df - self.S @ dm, dm) / float(dm @ dm)
                self.updates += 1
        self.m, self.f = m, f

    def aim(self) -> np.ndarray:
        """``m* = m_k + S_k^-1 (t - f_k)`` (least squares if S is singular)."""
        t = target_vector(self.targets)
        step = np.linalg.lstsq(self.S, t - self.f, rcond=None)[0]
        return self.m + step

    def scaled_targets(self, limits: dict | None = None):
        """The targets the model must meet: every response target moved to the aim (:meth:`aim`), the
        limits' factors (``force_factor``, ``volume_factor``) applied as given. An angle aim that is not
        positive (a Jacobian gone wrong) falls back to the multiplicative correction's aim ``t m_k / f_k``."""
        t = target_vector(self.targets)
        a = self.aim()
        k = n_angles(self.targets)
        kw = dict(limits or {})
        if k:
            ok = (self.f[:k] > 0) & (self.m[:k] > 0)
            fallback = np.where(ok, t[:k] * self.m[:k] / np.where(ok, self.f[:k], 1.0), t[:k])
            aim_angles = np.where(a[:k] > 0, a[:k], fallback)
            kw["angle_factors"] = (t[:k] / aim_angles).tolist()
        i = k
        if self.targets.tips:
            shifts = []
            for _ in self.targets.tips:
                shifts.append((t[i] - a[i], t[i + 1] - a[i + 1]))
                i += 2
            kw["tip_shift"] = shifts
        if self.targets.path is not None:
            n = self.targets.path.x_m.size
            kw["path_shift"] = (t[i : i + n] - a[i : i + n], t[i + n : i + 2 * n] - a[i + n : i + 2 * n])
        return self.targets.scaled(**kw), kw
