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

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from control.identify.replay import replay
from control.models.actuator import Actuator, paper_actuator
from control.plant.params import KV_PAPER, DriveParams
from hea_core.errors import InputError, ModelError, ParameterError

COMMAND_COLUMNS = ("time_s", "u_hp", "u_lp")
#: (actuator, supply) pressure columns in order of preference
PRESSURE_COLUMNS = (("pressure_sensor_kPa", "supply_sensor_kPa"), ("pressure_kPa", "supply_kPa"))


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
    missing = [c for c in COMMAND_COLUMNS if c not in log.columns]
    if not missing:
        for pcol, scol in PRESSURE_COLUMNS:
            if pcol in log.columns and scol in log.columns:
                return (*COMMAND_COLUMNS, pcol, scol)
    need = ", ".join(COMMAND_COLUMNS) + " and pressure_kPa, supply_kPa (or pressure_sensor_kPa, supply_sensor_kPa)"
    raise InputError(f"missing column(s) {', '.join(missing or ['pressure columns'])}; expected {need}", file=file)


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


#: smallest share of the logged pressure's variance the fitted model must explain (R^2): below it the model
#: does not follow the log (pressures unrelated to the valve commands) and its factors mean nothing
MIN_R2 = 0.9
#: widest 95 % interval of ln(factor) accepted (+- ln 2: the factor known within a factor 2 either way);
#: wider, the log does not bound the factor (as bench.fit refuses a modulus it does not bound)
MAX_LN_HALF_WIDTH = math.log(2.0)


def check_identified(y_Pa, resid_kPa, se, file=None) -> None:
    """Refuse flow factors the log does not identify (:class:`InputError` naming the log): the model explains
    less than :data:`MIN_R2` of the logged pressure's variance, or a 95 % interval of ln(factor) is wider
    than +- :data:`MAX_LN_HALF_WIDTH` (``se``: standard errors of ln f_HP, ln f_LP, ...)."""
    dev = (np.asarray(y_Pa, float) - np.mean(y_Pa)) / 1e3
    sst = float(dev @ dev)
    r2 = 1.0 - float(resid_kPa @ resid_kPa) / sst if sst > 0 else -math.inf
    half = 1.96 * np.asarray(se[:2], float)
    problems = []
    if not r2 >= MIN_R2:
        problems.append(f"the model explains R^2 = {r2:.3g} of the logged pressure's variance (at least {MIN_R2:g})")
    for name, h in zip(("HP", "LP"), half):
        if not h <= MAX_LN_HALF_WIDTH:
            width = "unbounded" if not math.isfinite(h) else f"a factor {math.exp(h):.3g} either way"
            problems.append(f"the {name} factor's 95 % interval is {width} (at most a factor 2)")
    if problems:
        raise InputError(
            "the log does not identify the flow factors: "
            + "; ".join(problems)
            + ". It needs a pressure response to the logged valve commands (e.g. the chirp-mismatch log of "
            "`hea control simulate`)",
            file=file,
        )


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
    table_volume = np.ascontiguousarray(act.volume_m3, dtype=float)
    table_pressure = np.ascontiguousarray(act.pressure_Pa, dtype=float)
    timing_hp, timing_lp = params.valve_hp.as_array(), params.valve_lp.as_array()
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
            timing_hp,
            timing_lp,
            table_volume,
            table_pressure,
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
    check_identified(y, r, se, file)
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
