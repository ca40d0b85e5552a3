"""Fitting hyperelastic models to nominal stress-stretch data.

Least squares over every selected load case at once (a joint fit), with bounds, residuals relative
(default) or absolute, several starts for Ogden (its objective has many local minima), parameter
standard errors from the Jacobian at the optimum, per-mode R^2 and mean relative error, and a Drucker
stability verdict.

Residual of point k in mode m (P nominal stress, Pa)::

    relative:  r_k = (P_model - P_k) / max(|P_k|, 0.01 max_m |P|)
    absolute:  r_k = (P_model - P_k) / max_all |P|

The floor of 1 % of the mode's largest stress keeps points near the unloaded state (P -> 0) from
dominating a relative fit; the absolute residual is scaled only for conditioning (same optimum).

Standard errors (Bates & Watts 1988, *Nonlinear Regression Analysis*, ch. 2): with J the Jacobian of
the residuals at the optimum, ``cov = s^2 (J^T J)^-1`` and ``s^2 = sum r^2 / (n - p)``. The condition
number of J with unit-normed columns measures how well the data determine the parameters; above 1e8 the
fit is flagged ill-conditioned and its standard errors are meaningless (reported, but warned).

Bounds: neo-Hookean mu > 0, Yeoh C10 > 0 (bounded linear least squares), Gent mu > 0 and Jm above the
largest I1 - 3 of the data (the model must be defined at every point), Arruda-Boyce mu > 0 and
1 < lambda_m <= 1000; Mooney-Rivlin is unbounded so that an unphysical C10 + C01 < 0 shows and is warned;
Ogden exponents are searched unbounded and warned above |alpha| = 20.

Metrics per mode: ``r2 = 1 - SS_res / SS_tot`` of the stress, and ``mean_rel_error`` the mean of
``|P_model - P| / max(|P|, 0.01 max|P|)`` (a fraction: 0.05 is 5 %).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elastomers import hyperelastic as hy
from elastomers.stability import StabilityReport, drucker_stability
from hea_core.errors import InputError, ModelError, ParameterError
from hea_core.sizes import format_seconds

#: most Ogden starts a fit refines (each is a full Levenberg-Marquardt solve; the default is 4)
MAX_STARTS = 1000
#: wall seconds an Ogden start costs: perf/RESULTS.md (elastomers: a joint 3-mode Ogden-3 fit with 4 LM
#: starts, median 36-52 ms); an order of magnitude for refusals
START_SECONDS = 0.012


def fit_seconds(starts: float) -> float:
    """About how long (s) an Ogden fit of ``starts`` starts takes (time, not memory, limits it)."""
    return float(starts) * START_SECONDS


_FLOOR = 0.01
_ILL = 1e8


@dataclass
class FitResult:
    """The outcome of :func:`fit` (all SI)."""

    model: hy.Hyperelastic
    params: dict[str, float]
    std_errors: dict[str, float | None]
    metrics: dict[str, dict]
    stable: bool
    warnings: list[str]
    stability: StabilityReport
    modes: list[str]
    residual: str
    n_points: int
    cost: float
    condition_number: float
    #: ``df.attrs`` of the data: where it came from (``source_file``, ``material``, ...)
    data_attrs: dict | None = None

    @property
    def material(self) -> str | None:
        a = self.data_attrs or {}
        return a.get("file_material") or a.get("material")

    @property
    def name(self) -> str:
        return self.model.name

    def to_dict(self) -> dict:
        """The JSON document of ``hea materials fit --json``."""
        return {
            "model": self.model.name,
            "params": dict(self.params),
            "std_errors": dict(self.std_errors),
            "metrics": self.metrics,
            "stable": bool(self.stable),
            "warnings": list(self.warnings),
            "mu0_Pa": float(self.model.mu0),
            "modes": list(self.modes),
            "residual": self.residual,
            "n_points": self.n_points,
            "condition_number": _json_float(self.condition_number),
            "stability": self.stability.summary(),
            **({"convention": "ogden1972"} if self.model.name == "ogden" else {}),
        }


def _json_float(v):
    return float(v) if np.isfinite(v) else None


# --- the data --------------------------------------------------------------------------------------------
def _prepare(data, modes):
    from elastomers.readers import as_tidy

    df = as_tidy(data)
    present = list(dict.fromkeys(df["mode"]))
    if modes is None:
        use = present
    else:
        use = [m.strip() for m in (modes.split(",") if isinstance(modes, str) else modes) if str(m).strip()]
        for m in use:
            if m not in hy.MODES:
                raise InputError(f"unknown mode {m!r}; expected one of {', '.join(hy.MODES)}", column="modes")
            if m not in present:
                raise InputError(f"mode {m!r} requested but the data has only {', '.join(present)}", column="modes")
    df = df[df["mode"].isin(use)]
    if df.empty:
        raise InputError("no data points to fit", column="stretch")
    lam = df["stretch"].to_numpy(float)
    P = df["nominal_stress_Pa"].to_numpy(float)
    mode = df["mode"].to_numpy(str)
    l1 = lam.copy()
    l2 = np.where(mode == "uniaxial", lam**-0.5, np.where(mode == "equibiaxial", lam, 1.0))
    l3 = 1.0 / (l1 * l2)
    w = np.empty_like(P)
    for m in use:
        sel = mode == m
        pmax = np.max(np.abs(P[sel]))
        if pmax <= 0:
            raise InputError(f"all stresses of mode {m!r} are zero; nothing to fit", column="nominal_stress_Pa")
        w[sel] = np.maximum(np.abs(P[sel]), _FLOOR * pmax)
    return use, mode, l1, l2, l3, P, w, dict(df.attrs)


# --- per-model machinery -----------------------------------------------------------------------------------
def _stress(cls, x, l1, l2):
    return cls.from_vector(x).nominal_stress_biaxial(l1, l2)[0]


def _ogden_stress_jac(x, l1, l3):
    mu, a = x[0::2], x[1::2]
    ln1, ln3 = np.log(l1)[:, None], np.log(l3)[:, None]
    e1, e3 = np.exp(ln1 * a), np.exp(ln3 * a)
    inv = (1.0 / l1)[:, None]
    basis = (e1 - e3) * inv
    P = basis @ mu
    J = np.empty((l1.size, x.size))
    J[:, 0::2] = basis
    J[:, 1::2] = mu * (ln1 * e1 - ln3 * e3) * inv
    return P, J


def _linear_basis(cls, n, l1, l2):
    """Columns of the stress for unit parameters: models linear in their constants (NH, MR, Yeoh)."""
    cols = []
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        if cls is hy.NeoHookean:
            cols.append(hy.NeoHookean(1.0).nominal_stress_biaxial(l1, l2)[0])
        else:
            cols.append(cls.from_vector(e).nominal_stress_biaxial(l1, l2)[0])
    return np.column_stack(cols)


def _fd_jac(cls, x, l1, l2, P0):
    J = np.empty((l1.size, x.size))
    for k in range(x.size):
        h = 1e-6 * max(abs(x[k]), 1e-3)
        xk = x.copy()
        xk[k] += h
        J[:, k] = (_stress(cls, xk, l1, l2) - P0) / h
    return J


def n_parameters(cls, terms: int) -> int:
    """Number of fitted parameters: 1 (neo-Hookean), 2 (Mooney-Rivlin, Gent, Arruda-Boyce), N (Yeoh),
    2N (Ogden)."""
    if cls is hy.NeoHookean:
        return 1
    if cls is hy.Yeoh:
        return terms
    if cls is hy.Ogden:
        return 2 * terms
    return 2


def fit(
    data,
    model: str = "ogden",
    terms: int = 3,
    modes=None,
    residual: str = "relative",
    *,
    starts: int | None = None,
    seed: int = 0,
    stability_range=None,
) -> FitResult:
    """Fit a hyperelastic model to nominal stress-stretch data, jointly over the selected load cases.

    Parameters
    ----------
    data : DataFrame, dict, str or Path
        Tidy data with ``mode``, ``stretch`` and ``nominal_stress_Pa`` (see
        :func:`elastomers.readers.as_tidy`), ``{mode: (stretch, stress_Pa)}``, or a file path read with
        :func:`elastomers.readers.read_tensile`.
    model : str
        ``neo-hookean``, ``mooney-rivlin``, ``yeoh``, ``ogden``, ``gent`` or ``arruda-boyce``.
    terms : int
        Number of terms for ``yeoh`` and ``ogden`` (ignored otherwise).
    modes : sequence of str or comma-separated str, optional
        Load cases to fit (default: all in the data).
    residual : {"relative", "absolute"}
    starts : int, optional
        Number of Levenberg-Marquardt starts for Ogden (default 4, chosen from 40 per term screened
        exponent sets, see :func:`_fit_ogden`); other models use a few fixed starts.
    seed : int
        Seed of the random Ogden starts (the fit is deterministic for a given seed).
    stability_range : (float, float), optional
        Stretch range of the Drucker check; default from min(0.5, lowest stretch) to the highest stretch,
        and in every load case only up to the largest I1 the data reach.

    Returns
    -------
    FitResult
    """
    cls, terms = _check_options(model, residual, terms)
    if starts is not None and (
        isinstance(starts, bool) or not isinstance(starts, int) or not 1 <= starts <= MAX_STARTS
    ):
        big = isinstance(starts, (int, float)) and not isinstance(starts, bool) and starts > MAX_STARTS
        took = f" ({starts:g} starts would take about {format_seconds(fit_seconds(starts))})" if big else ""
        raise ParameterError("starts", starts, f"a whole number of Ogden starts, 1 to {MAX_STARTS}{took}")
    use, mode, l1, l2, l3, P, w, attrs = _prepare(data, modes)
    if residual == "absolute":
        w = np.full_like(P, np.max(np.abs(P)))
    S = float(np.max(np.abs(P)))
    n = P.size
    I1max = float(np.max(l1**2 + l2**2 + l3**2)) - 3.0
    _check_determined(cls, terms, mode, l1)
    # solve: x the parameters, J and r the weighted residuals' Jacobian and values at the optimum
    if cls in (hy.NeoHookean, hy.MooneyRivlin, hy.Yeoh):
        x, J, r, names, warns = _solve_linear(cls, terms, l1, l2, P, w, S)
    elif cls is hy.Ogden:
        x, J, r, names, warns = _solve_ogden(terms, l1, l3, P, w, S, starts, seed)
    else:
        x, J, r, names, warns = _solve_two_parameter(cls, l1, l2, P, w, S, I1max)
    fitted = cls.from_vector(x)
    std, cond, more = _standard_errors(J, r, names, n)
    warns += more
    metrics = _metrics(fitted, use, mode, l1, l2, P)
    if stability_range is None:
        stability_range = (min(0.5, float(l1.min())), max(float(l1.max()), 1.0))
    rep = drucker_stability(fitted, stretch_range=stability_range, I1_max=I1max + 3.0)
    if cls is hy.MooneyRivlin and fitted.C10 + fitted.C01 <= 0:
        warns.append(f"C10 + C01 = {fitted.C10 + fitted.C01:.4g} Pa <= 0: initial shear modulus is not positive")
    if not rep.stable:
        warns.append("fitted model is " + rep.summary())
    params = {k: float(v) for k, v in zip(names, x)}
    fitted.source = f"fit of {cls.name} to {n} points ({', '.join(use)}), {residual} residual"
    return FitResult(
        model=fitted,
        params=params,
        std_errors=std,
        metrics=metrics,
        stable=rep.stable,
        warnings=warns,
        stability=rep,
        modes=list(use),
        residual=residual,
        n_points=int(n),
        cost=float(0.5 * r @ r),
        condition_number=cond,
        data_attrs={k: v for k, v in attrs.items() if isinstance(v, (str, int, float))},
    )


def _check_options(model, residual, terms):
    """The model class and the number of terms, or an InputError naming the option."""
    cls = hy.model_class(model)
    if residual not in ("relative", "absolute"):
        raise InputError(f"unknown residual {residual!r}; expected relative or absolute", column="residual")
    try:
        terms = int(terms)
    except (TypeError, ValueError):
        raise InputError(f"terms must be an integer, got {terms!r}", column="terms") from None
    if cls in (hy.Yeoh, hy.Ogden) and not 1 <= terms <= 6:
        raise InputError(f"terms must be 1..6 for {cls.name}, got {terms}", column="terms")
    return cls, terms


def _check_determined(cls, terms, mode, l1):
    """InputError when the data have fewer distinct (load case, stretch) points than the model has
    parameters: points at the same stretch of the same load case carry one equation between them."""
    n, n_par = l1.size, n_parameters(cls, terms)
    n_distinct = len(set(zip(mode.tolist(), l1.tolist())))
    if n_distinct < n_par:
        nterms = f"{terms}-term " if cls in (hy.Yeoh, hy.Ogden) else ""
        same = f" ({n_distinct} distinct stretch/load-case pair(s))" if n_distinct < n else ""
        fewer = "fewer terms" if nterms else "a model with fewer parameters"
        raise InputError(
            f"{n} data point(s){same} cannot determine the {n_par} parameters of the {nterms}{cls.name} "
            f"model; give more points or {fewer}",
            column="terms" if nterms else "model",
        )


# --- the solvers: (x, J, r, names, warnings) ------------------------------------------------------------
def _solve_linear(cls, terms, l1, l2, P, w, S):
    """Neo-Hookean, Mooney-Rivlin and Yeoh: linear in their constants, bounded linear least squares."""
    from scipy.optimize import lsq_linear

    warns = []
    p = 1 if cls is hy.NeoHookean else (2 if cls is hy.MooneyRivlin else terms)
    B = _linear_basis(cls, p, l1, l2)
    A = B / w[:, None]
    lb = np.full(p, -np.inf)
    if cls is not hy.MooneyRivlin:
        lb[0] = 1e-12 * S  # mu, C10 > 0
    # scale columns so lsq_linear's tolerance is meaningful for Pa-sized constants
    cs = np.linalg.norm(A, axis=0)
    cs[cs == 0] = 1.0
    sol = lsq_linear(A / cs, P / w, bounds=(lb * cs, np.full(p, np.inf)), method="bvls")
    x = sol.x / cs
    J = A
    r = A @ x - P / w
    names = cls.param_names if cls is not hy.Yeoh else hy.Yeoh.names_for(p)
    if cls is hy.NeoHookean:
        x = np.maximum(x, 1e-12 * S)
    if cls is not hy.MooneyRivlin and x[0] <= lb[0] * (1.0 + 1e-6):
        warns.append(
            f"{names[0]} = {x[0]:.3g} Pa is at its lower bound (> 0): these data do not support a "
            "positive modulus (check the sign and units of the stress)"
        )
    return x, J, r, names, warns


def _solve_ogden(terms, l1, l3, P, w, S, starts, seed):
    """Ogden: variable projection over the exponents from several starts (:func:`_fit_ogden`)."""
    warns = []
    x, J, r, ok_conv = _fit_ogden(terms, l1, l3, P, w, S, starts, seed)
    if not ok_conv:
        warns.append("optimiser stopped without converging (function evaluation limit)")
    names = hy.Ogden.names_for(terms)
    if np.any(np.abs(x[1::2]) > 20.0):
        warns.append("an Ogden exponent |alpha| exceeds 20: the fit is extrapolating a power law")
    return x, J, r, names, warns


def _solve_two_parameter(cls, l1, l2, P, w, S, I1max):
    """Gent and Arruda-Boyce: bounded trust-region least squares from five starts of the second
    parameter (Gent's Jm above the data's largest I1 - 3), the best kept."""
    from scipy.optimize import least_squares

    warns = []
    mu_guess = _nh_guess(l1, l2, P, w)
    if cls is hy.Gent:
        lo, hi = np.array([1e-9 * S, I1max * (1 + 1e-6) + 1e-9]), np.array([np.inf, 1e6])
        second = [1.2, 2.0, 5.0, 20.0, 100.0]
        x0s = [np.array([mu_guess, max(f * I1max, lo[1] * 1.01)]) for f in second]
    else:
        lo, hi = np.array([1e-9 * S, 1.0 + 1e-6]), np.array([np.inf, 1e3])
        x0s = [np.array([mu_guess, lm]) for lm in (1.5, 2.5, 4.0, 8.0, 30.0)]

    def res(x):
        return (_stress(cls, x, l1, l2) - P) / w

    best = None
    for x0 in x0s:
        x0 = np.clip(x0, lo * 1.0001, hi * 0.9999)
        try:
            sol = least_squares(
                res, x0, bounds=(lo, hi), x_scale=np.array([S, max(x0[1], 1.0)]), method="trf", max_nfev=300
            )
        except (ModelError, ValueError):
            continue
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None:
        raise ModelError(f"no {cls.name} start converged")
    x, r = best.x, best.fun
    J = _fd_jac(cls, x, l1, l2, _stress(cls, x, l1, l2)) / w[:, None]
    names = cls.param_names
    if best.status <= 0:
        warns.append(f"optimiser stopped without converging ({best.message})")
    if np.isclose(x[1], lo[1], rtol=1e-4) or np.isclose(x[1], hi[1], rtol=1e-4):
        warns.append(f"{names[1]} = {x[1]:.4g} is at its bound")
    return x, J, r, names, warns


# --- what the fit is worth ---------------------------------------------------------------------------------
def _standard_errors(J, r, names, n):
    """Parameter standard errors ``sqrt(diag(s^2 (J^T J)^-1))`` and the condition number of J with
    unit-normed columns (Bates & Watts 1988), with the warnings they call for."""
    p = len(names)
    warns = []
    cn = np.linalg.norm(J, axis=0)
    cn[cn == 0] = 1.0
    sv = np.linalg.svd(J / cn, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    std: dict[str, float | None] = dict.fromkeys(names)
    if n > p and np.isfinite(cond):
        s2 = float(r @ r) / (n - p)
        try:
            cov = s2 * np.linalg.inv(J.T @ J)
            d = np.diag(cov)
            std = {k: (float(np.sqrt(v)) if np.isfinite(v) and v >= 0 else None) for k, v in zip(names, d)}
        except np.linalg.LinAlgError:
            pass
    else:
        warns.append(f"{n} points for {p} parameters: no standard errors")
    if not np.isfinite(cond) or cond > _ILL:
        warns.append(
            f"ill-conditioned fit (condition number {cond:.3g} > {_ILL:.0e}): these data do not "
            "determine the parameters independently; their standard errors are not meaningful"
        )
    return std, cond, warns


def _metrics(fitted, use, mode, l1, l2, P) -> dict:
    """Per load case: R^2 of the stress, mean relative error (floor 1 % of the largest stress), points."""
    Pm = fitted.nominal_stress_biaxial(l1, l2)[0]
    metrics = {}
    for m in use:
        sel = mode == m
        d, e = P[sel], Pm[sel]
        ss_tot = float(np.sum((d - d.mean()) ** 2))
        ss_res = float(np.sum((e - d) ** 2))
        floor = _FLOOR * np.max(np.abs(d))
        metrics[m] = {
            "r2": (1.0 - ss_res / ss_tot) if ss_tot > 0 else None,
            "mean_rel_error": float(np.mean(np.abs(e - d) / np.maximum(np.abs(d), floor))),
            "n": int(sel.sum()),
        }
    return metrics


def _fit_ogden(terms, l1, l3, P, w, S, starts, seed):
    """Ogden by variable projection, then a joint polish.

    For fixed exponents the stress is linear in the moduli, ``P = B(alpha) mu``; the moduli are
    eliminated by linear least squares and only the exponents are searched (Golub & Pereyra 1973,
    SIAM J. Numer. Anal. 10:413), which removes the flat mu_i ~ -mu_j valleys that stall a joint search.
    Starts: ``40 * terms`` exponent sets drawn from U(-6, 9) (``numpy.random.default_rng(seed)``) are
    screened by their projected cost; the best ``starts`` are refined by Levenberg-Marquardt, and the
    best of those is polished over all 2N parameters with the analytic Jacobian.
    """
    from scipy.optimize import least_squares

    ln1, ln3 = np.log(l1)[:, None], np.log(l3)[:, None]
    iw = (1.0 / (l1 * w))[:, None]
    b = P / w

    def basis(a):
        return (np.exp(ln1 * a) - np.exp(ln3 * a)) * iw

    def projected(a):
        B = basis(a)
        mu, *_ = np.linalg.lstsq(B, b, rcond=None)
        return B @ mu - b

    rng = np.random.default_rng(seed)
    cands = np.sort(rng.uniform(-6.0, 9.0, (40 * terms, terms)), axis=1)
    cands[0] = np.linspace(-2.0, 6.0, terms) if terms > 1 else [2.0]
    costs = np.array([float(np.sum(projected(a) ** 2)) for a in cands])
    nst = starts if starts is not None else 4
    best = None
    for i in np.argsort(costs)[: max(int(nst), 1)]:
        sol = least_squares(projected, cands[i], method="lm", max_nfev=400)
        if np.isfinite(sol.cost) and (best is None or sol.cost < best.cost):
            best = sol
    a = best.x
    mu, *_ = np.linalg.lstsq(basis(a), b, rcond=None)
    x0 = np.column_stack([mu, a]).ravel()

    def res(x):
        return (_ogden_stress_jac(x, l1, l3)[0] - P) / w

    def jac(x):
        return _ogden_stress_jac(x, l1, l3)[1] / w[:, None]

    sol = least_squares(res, x0, jac=jac, method="lm", x_scale=np.tile([S, 1.0], terms), max_nfev=400)
    x = sol.x if sol.cost <= 0.5 * float(np.sum(projected(a) ** 2)) else x0
    # an exponent of exactly zero is a dead term; nudge it so the model is defined (its modulus is ~0)
    x[1::2] = np.where(x[1::2] == 0.0, 1e-9, x[1::2])
    return x, jac(x), res(x), bool(sol.status > 0 and best.status > 0)


def _nh_guess(l1, l2, P, w):
    """Neo-Hookean mu by weighted linear least squares: a start for the two-parameter models."""
    b = hy.NeoHookean(1.0).nominal_stress_biaxial(l1, l2)[0] / w
    mu = float(b @ (P / w) / (b @ b))
    return mu if mu > 0 else float(np.max(np.abs(P)))
