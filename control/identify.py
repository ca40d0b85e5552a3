"""Identification of the valve flow factors Kv_HP and Kv_LP from a logged pressure response.

Model (the plant's own components): the logged valve commands drive the armature model
(:mod:`control.components.valve`), the supply pressure is interpolated linearly between the readings at
each log interval's ends (the pump moves it by up to 0.6 kPa per millisecond), and the
actuator volume integrates ``Q_HP - Q_LP`` by eq. (1) (:mod:`control.components.orifice`) with the
identifier's actuator model ``p = f(V)`` (:mod:`control.components.actuator`). Unknowns: the two factors
``f_HP``, ``f_LP`` on the presumed flow factors and the initial actuator pressure ``p_0`` (the state the
log starts in is not known; its first reading is only a noisy sample). They are found by nonlinear least
squares (``scipy.optimize.least_squares``, trust-region reflective, on ``log f``) minimising the squared
differences between modelled and logged actuator pressure.

Uncertainty: the Jacobian at the optimum gives the covariance ``s^2 (J^T J)^-1``. Residuals of a real log
are not white (sensor noise is, model error is not), so the variance is inflated by the AR(1) factor
``(1 + rho) / (1 - rho)`` of the residuals' lag-1 autocorrelation ``rho`` (the effective-sample-size
correction, e.g. Bayley & Hammersley 1946; Box, Jenkins & Reinsel, *Time Series Analysis*, section 2.1).
95 % intervals are ``exp(log f +- 1.96 se)``.

What the factors mean depends on the actuator model: with the plant's true p(V) they are the true ratio
of the flow factors to the presumed ones; with a simpler model (the controller's linear ``C_A``) they are
*effective* factors that also absorb that model's error, which is what a controller using that model
needs. :func:`identify_kv` reports which model it used; the CLI reads a simulated log's provenance to
use the model the log was made with, and warns when told to use another.

Log format (CSV, one row per sample, uniform step): ``time_s``, ``u_hp``, ``u_lp`` (0/1), the actuator
pressure and the supply pressure in kPa: ``pressure_sensor_kPa`` / ``supply_sensor_kPa`` (a simulated
log's sensor readings) or else ``pressure_kPa`` / ``supply_kPa`` (a measured log).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from numba import njit
from scipy.optimize import least_squares

from control.actuator import Actuator, paper_actuator
from control.components.actuator import actuator_node, actuator_pressure
from control.components.orifice import orifice_q
from control.components.valve import V_SIZE, valve_init, valve_step
from control.designfile import load_actuator
from control.logfile import read_log
from control.params import KV_PAPER, DriveParams, ValveTiming
from hea_core import paper
from hea_core.errors import InputError, ModelError, ParameterError
from hea_core.numbacache import dependency_cache

#: cached on disk, stamped by every source file of control and hea_core (hea_core.numbacache)
CACHE = dependency_cache(__name__, ("control", "hea_core"))

COMMAND_COLUMNS = ("time_s", "u_hp", "u_lp")
#: (actuator, supply) pressure columns in order of preference
PRESSURE_COLUMNS = (("pressure_sensor_kPa", "supply_sensor_kPa"), ("pressure_kPa", "supply_kPa"))


@njit(cache=CACHE)
def replay(cmd, ps, p0, n_sub, dt, kvh, kvl, ptr, p_tank, th, tl, aV, aP):
    """Actuator pressure at the end of each log interval ``i`` from its commands ``cmd[i]`` and the supply
    readings at its ends ``ps[i]``, ``ps[i + 1]`` (``ps`` has one value more than ``cmd`` has rows), starting
    at the actuator pressure ``p0`` with both valves closed (see the module docstring).

    Cached with a stamp over ``control`` and ``hea_core`` (it inlines the components' laws from their
    modules; :mod:`hea_core.numbacache`).
    """
    n = cmd.shape[0]
    out = np.empty(n)
    vh = np.zeros(V_SIZE)
    vl = np.zeros(V_SIZE)
    valve_init(vh, np.int64(0), 0.0)
    valve_init(vl, np.int64(0), 0.0)
    va, idx = actuator_pressure(p0, aP, aV, 0.0)  # the swapped table is the inverse
    pa, idx = actuator_pressure(va, aV, aP, idx)
    k = 0
    for i in range(n):
        for j in range(n_sub):
            t = k * dt
            oh = valve_step(vh, np.int64(0), cmd[i, 0], t, dt, th[0], th[1], th[2], th[3], th[4])
            ol = valve_step(vl, np.int64(0), cmd[i, 1], t, dt, tl[0], tl[1], tl[2], tl[3], tl[4])
            p_s = ps[i] + (ps[i + 1] - ps[i]) * (j / n_sub)
            q_hp = oh * orifice_q(kvh, p_s, pa, ptr) if oh > 0.0 else 0.0
            q_lp = ol * orifice_q(kvl, pa, p_tank, ptr) if ol > 0.0 else 0.0
            va, pa, idx = actuator_node(va, pa, idx, q_hp, q_lp, dt, aV, aP)
            k += 1
        out[i] = pa
    return out


@dataclass
class IdentResult:
    """Identified flow factors (ratios to the presumed ones) with 95 % intervals, the fitted initial
    pressure, fit quality, and the actuator model used."""

    kv_hp: float
    kv_lp: float
    factor_hp: float
    factor_lp: float
    factor_hp_ci95: tuple
    factor_lp_ci95: tuple
    p0_Pa: float
    rms_residual_Pa: float
    residual_lag1_autocorrelation: float
    n_samples: int
    actuator: str = ""
    warnings: list = field(default_factory=list)

    @property
    def std_err_hp(self) -> float:
        """Standard error of Kv_HP (m^3/(s sqrt(Pa))), from the interval's half width in log space."""
        return self.kv_hp * math.log(self.factor_hp_ci95[1] / self.factor_hp) / 1.96

    @property
    def std_err_lp(self) -> float:
        return self.kv_lp * math.log(self.factor_lp_ci95[1] / self.factor_lp) / 1.96

    def to_dict(self) -> dict:
        return {
            "kv_hp": self.kv_hp,
            "kv_lp": self.kv_lp,
            "factor_hp": self.factor_hp,
            "factor_lp": self.factor_lp,
            "factor_hp_ci95": list(self.factor_hp_ci95),
            "factor_lp_ci95": list(self.factor_lp_ci95),
            "change_hp_percent": 100 * (self.factor_hp - 1),
            "change_lp_percent": 100 * (self.factor_lp - 1),
            "p0_kPa": self.p0_Pa / 1e3,
            "rms_residual_kPa": self.rms_residual_Pa / 1e3,
            "residual_lag1_autocorrelation": self.residual_lag1_autocorrelation,
            "std_err_hp": self.std_err_hp,
            "std_err_lp": self.std_err_lp,
            "n_samples": self.n_samples,
            "actuator": self.actuator,
            "warnings": list(self.warnings),
        }


def _columns(log: pd.DataFrame, file):
    for pcol, scol in PRESSURE_COLUMNS:
        if pcol in log.columns and scol in log.columns:
            return (*COMMAND_COLUMNS, pcol, scol)
    need = ", ".join(COMMAND_COLUMNS) + " and pressure_kPa, supply_kPa (or pressure_sensor_kPa, supply_sensor_kPa)"
    missing = [c for c in COMMAND_COLUMNS if c not in log.columns] or ["pressure columns"]
    raise InputError(f"missing column(s) {', '.join(missing)}; expected {need}", file=file)


def _arrays(log: pd.DataFrame, file) -> dict:
    cols = _columns(log, file)
    arr = {}
    for c in cols:
        v = pd.to_numeric(log[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise InputError("non-numeric or missing value", file=file, row=int(bad[0]) + 2, column=c)
        arr[c] = v
    for c in ("u_hp", "u_lp"):
        bad = np.flatnonzero((arr[c] != 0) & (arr[c] != 1))
        if bad.size:
            raise InputError("valve command must be 0 or 1", file=file, row=int(bad[0]) + 2, column=c)
    return {"t": arr["time_s"], "cmd": np.column_stack([arr["u_hp"], arr["u_lp"]]), "p": arr[cols[3]] * 1e3,
            "ps": arr[cols[4]] * 1e3, "pressure_column": cols[3]}  # fmt: skip


def identify_kv(
    log: pd.DataFrame,
    params: DriveParams | None = None,
    actuator: Actuator | None = None,
    kv0=(KV_PAPER, KV_PAPER),
    file=None,
) -> IdentResult:
    """Fit the flow factors (and the initial pressure) to a log (columns of the module docstring).

    ``params`` supplies the armature timings, ``p_tr`` and the tank pressure of the identifier's model;
    ``actuator`` its p(V) (default the paper's linear C_A); ``kv0`` the presumed flow factors.
    """
    params = (params or DriveParams()).validate()
    act = actuator or paper_actuator()
    for name, v in zip(("kv_hp", "kv_lp"), kv0):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "> 0 (m^3/(s sqrt(Pa)))")
    a = _arrays(log, file)
    t, cmd, p_meas, ps = a["t"], a["cmd"], a["p"], a["ps"]
    if t.size < 10:
        raise InputError(f"only {t.size} samples; need at least 10", file=file)
    dts = np.diff(t)
    tick = float(np.median(dts))
    if tick <= 0 or np.max(np.abs(dts - tick)) > 1e-6 * max(tick, 1e-9) + 1e-9:
        raise InputError("time_s must be uniformly spaced", file=file, column="time_s")
    if cmd[1:, 0].sum() == 0 or cmd[1:, 1].sum() == 0:
        raise InputError("the log must open both valves at least once to identify both flow factors", file=file)
    n_sub = max(1, int(round(tick / params.dt_s)))
    dt = tick / n_sub
    aV = np.ascontiguousarray(act.volume_m3, dtype=float)
    aP = np.ascontiguousarray(act.pressure_Pa, dtype=float)
    th, tl = params.valve_hp.as_array(), params.valve_lp.as_array()
    # samples are the state at the end of each interval: interval i runs (t_i - tick, t_i]; the state at the
    # first sample is unknown (z[2], in kPa relative to its reading)
    cmd1, ps1, y = np.ascontiguousarray(cmd[1:]), np.ascontiguousarray(ps), p_meas[1:]

    def model(z):
        return replay(
            cmd1,
            ps1,
            p_meas[0] + 1e3 * z[2],
            n_sub,
            dt,
            kv0[0] * math.exp(z[0]),
            kv0[1] * math.exp(z[1]),
            params.p_tr_Pa,
            params.p_tank_Pa,
            th,
            tl,
            aV,
            aP,
        )

    def resid(z):
        return (model(z) - y) / 1e3

    sol = least_squares(resid, np.zeros(3), method="trf", x_scale=np.array([0.1, 0.1, 1.0]), xtol=1e-10, ftol=1e-12)
    if not sol.success:
        raise ModelError(f"identification did not converge: {sol.message}")
    r = sol.fun
    dof = max(1, r.size - 3)
    s2 = float(r @ r) / dof
    rho = float(np.corrcoef(r[:-1], r[1:])[0, 1]) if r.size > 3 and np.std(r) > 0 else 0.0
    rho = min(max(rho, 0.0), 0.999)
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2 * (1 + rho) / (1 - rho)
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        se = np.full(3, np.inf)
    f = np.exp(sol.x[:2])
    ci = [(float(np.exp(sol.x[i] - 1.96 * se[i])), float(np.exp(sol.x[i] + 1.96 * se[i]))) for i in range(2)]
    return IdentResult(
        float(kv0[0] * f[0]),
        float(kv0[1] * f[1]),
        float(f[0]),
        float(f[1]),
        ci[0],
        ci[1],
        float(p_meas[0] + 1e3 * sol.x[2]),
        float(np.sqrt(np.mean(r**2)) * 1e3),
        rho,
        int(r.size),
        actuator=act.source,
    )


def _logged_params(prov: dict | None) -> DriveParams:
    """The drive parameters a simulated log was made with (timings, p_tr, tank), else the defaults."""
    d = (prov or {}).get("drive_params")
    if not isinstance(d, dict):
        return DriveParams()
    kw = {k: v for k, v in d.items() if k in DriveParams.__dataclass_fields__}
    for k in ("valve_hp", "valve_lp"):
        if isinstance(kw.get(k), dict):
            kw[k] = ValveTiming(**kw[k])
    return DriveParams(**kw)


def identify_log(path, phase=None, kv_hp=None, kv_lp=None, design=None, c_a=None) -> dict:
    """Identify from a log file (:mod:`control.logfile`), checking it against its provenance.

    The actuator model is, in order: ``design`` (a design.json), ``c_a`` (a linear ``p = C_A V``), the p(V)
    recorded in the log's provenance, or (a log without provenance, a measurement) the paper's linear C_A.
    Using another model than the one a simulated log was made with is allowed but warned about: the factors
    then absorb the model difference. The presumed flow factors are, in order: ``kv_hp``/``kv_lp``, the
    controller's in the provenance, the paper's orifice. Returns the JSON-ready document (with ``warnings``).
    """
    path = Path(path)
    df, prov = read_log(path)
    warnings = []
    if "phase" in df.columns:
        phase = phase or str(df["phase"].iloc[0])
        df = df[df["phase"].astype(str) == phase].reset_index(drop=True)
        if df.empty:
            raise InputError(f"no rows with phase {phase!r}", file=path, column="phase")
    elif phase:
        raise InputError("the log has no 'phase' column", file=path, column="phase")
    logged = (prov or {}).get("actuator") if isinstance(prov, dict) else None
    if design is not None:
        act = load_actuator(design)
        if logged:
            sha = hashlib.sha256(Path(design).read_bytes()).hexdigest()
            if logged.get("design_sha256") != sha:
                warnings.append(
                    f"{path.name} was simulated with {logged.get('source')}; identifying with {design} instead, so "
                    "the factors include the difference between the two actuator models"
                )
    elif c_a is not None:
        if not (math.isfinite(c_a) and c_a > 0):
            raise ParameterError("c_a", c_a, "> 0 (Pa/m^3)")
        act = paper_actuator(C_A_Pa_per_m3=c_a)
        if logged:
            warnings.append(
                f"{path.name} was simulated with {logged.get('source')}; identifying with a linear p = C_A V "
                f"(C_A = {c_a:.3g} Pa/m^3), so the factors are effective ones for that linear model"
            )
    elif logged:
        try:
            v = np.asarray(logged["volume_m3"], dtype=float)
            p = np.asarray(logged["pressure_Pa"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise InputError("provenance has no usable actuator p(V) table", file=path, column="provenance") from None
        if v.ndim != 1 or v.size < 2 or v.shape != p.shape or np.any(np.diff(v) <= 0) or np.any(np.diff(p) <= 0):
            raise InputError("provenance p(V) table is not increasing", file=path, column="provenance")
        act = Actuator(v, p, p, np.zeros_like(p), np.zeros_like(p), np.zeros_like(p), paper.LENGTH_M,
                       source=f"the log's provenance: {logged.get('source')}")  # fmt: skip
    else:
        act = paper_actuator()
        warnings.append(
            f"{path.name} carries no provenance (a measurement?): identifying with the paper's linear "
            f"p = C_A V (C_A = {act.compliance_Pa_per_m3:.3g} Pa/m^3); pass --design or --c-a to say otherwise"
        )
    ctl = (prov or {}).get("controller") or {}
    kv0 = (
        kv_hp if kv_hp is not None else float(ctl.get("kv_hp", KV_PAPER)),
        kv_lp if kv_lp is not None else float(ctl.get("kv_lp", KV_PAPER)),
    )
    res = identify_kv(df, _logged_params(prov), actuator=act, kv0=kv0, file=path)
    res.warnings = warnings
    return {
        "log": str(path),
        "phase": phase,
        "kv_hp_presumed": kv0[0],
        "kv_lp_presumed": kv0[1],
        "provenance": bool(prov),
        **res.to_dict(),
    }
