"""Identification of the valve flow factors Kv_HP and Kv_LP from a logged pressure response.

Model (the plant's actuator node, :mod:`control.plant`): the logged valve commands drive the armature
model, the logged supply pressure is held over each log interval, and the actuator volume integrates
``Q_HP - Q_LP`` by eq. (1); pressure from the actuator model. Unknowns ``Kv_HP``, ``Kv_LP`` are found by
nonlinear least squares (``scipy.optimize.least_squares``, trust-region reflective, on log factors
relative to the starting guess) minimising the sum of squared differences between modelled and logged
actuator pressure. The pressure sensor is used here, offline, to calibrate the controller's model (the
paper corrected +8 % on HP and +58 % on LP by hand).

Log format (CSV, one row per sample, uniform step): ``time_s``, ``u_hp``, ``u_lp`` (0/1),
``pressure_kPa`` (actuator), ``supply_kPa``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from numba import njit
from scipy.optimize import least_squares

from control.actuator import Actuator, paper_actuator
from control.orifice import orifice_flow_scalar
from control.params import KV_PAPER, DriveParams
from control.plant import table_eval
from control.valve import V_SIZE, valve_init, valve_step
from hea_core.errors import DataFormatError, InputError, ModelError, ParameterError

REQUIRED = ("time_s", "u_hp", "u_lp", "pressure_kPa", "supply_kPa")


@njit(cache=True)
def replay(cmd, ps, p0_V, n_sub, dt, kvh, kvl, ptr, p_tank, th, tl, aV, aP):
    """Actuator pressure at each log sample from commands and supply pressure (see module docstring)."""
    n = cmd.shape[0]
    out = np.empty(n)
    vh = np.zeros(V_SIZE)
    vl = np.zeros(V_SIZE)
    valve_init(vh, 0, 0.0)
    valve_init(vl, 0, 0.0)
    va = p0_V
    pa, idx = table_eval(va, aV, aP, 0.0)
    k = 0
    for i in range(n):
        for _ in range(n_sub):
            t = k * dt
            oh = valve_step(vh, 0, cmd[i, 0], t, dt, th[0], th[1], th[2], th[3], th[4])
            ol = valve_step(vl, 0, cmd[i, 1], t, dt, tl[0], tl[1], tl[2], tl[3], tl[4])
            q = 0.0
            if oh > 0.0:
                q += oh * orifice_flow_scalar(kvh, ps[i], pa, ptr)
            if ol > 0.0:
                q -= ol * orifice_flow_scalar(kvl, pa, p_tank, ptr)
            va += q * dt
            pa, idx = table_eval(va, aV, aP, idx)
            k += 1
        out[i] = pa
    return out


@dataclass
class IdentResult:
    """Identified flow factors, their ratio to the starting guess, fit quality and the covariance-based
    standard errors (from the Jacobian at the optimum)."""

    kv_hp: float
    kv_lp: float
    factor_hp: float
    factor_lp: float
    rms_residual_Pa: float
    std_err_hp: float
    std_err_lp: float
    n_samples: int

    def to_dict(self) -> dict:
        return {
            "kv_hp": self.kv_hp,
            "kv_lp": self.kv_lp,
            "factor_hp": self.factor_hp,
            "factor_lp": self.factor_lp,
            "change_hp_percent": 100 * (self.factor_hp - 1),
            "change_lp_percent": 100 * (self.factor_lp - 1),
            "rms_residual_kPa": self.rms_residual_Pa / 1e3,
            "std_err_hp": self.std_err_hp,
            "std_err_lp": self.std_err_lp,
            "n_samples": self.n_samples,
        }


def identify_kv(
    log: pd.DataFrame,
    params: DriveParams | None = None,
    actuator: Actuator | None = None,
    kv0=(KV_PAPER, KV_PAPER),
    file=None,
) -> IdentResult:
    """Fit Kv_HP and Kv_LP to a log (DataFrame with the columns of the module docstring)."""
    params = (params or DriveParams()).validate()
    act = actuator or paper_actuator()
    for name, v in zip(("kv_hp", "kv_lp"), kv0):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "> 0 (m^3/(s sqrt(Pa)))")
    missing = [c for c in REQUIRED if c not in log.columns]
    if missing:
        raise InputError(f"missing column(s) {', '.join(missing)}; expected {', '.join(REQUIRED)}", file=file)
    arr = {}
    for c in REQUIRED:
        v = pd.to_numeric(log[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise InputError("non-numeric or missing value", file=file, row=int(bad[0]) + 2, column=c)
        arr[c] = v
    for c in ("u_hp", "u_lp"):
        bad = np.flatnonzero((arr[c] != 0) & (arr[c] != 1))
        if bad.size:
            raise InputError("valve command must be 0 or 1", file=file, row=int(bad[0]) + 2, column=c)
    t = arr["time_s"]
    if t.size < 10:
        raise InputError(f"only {t.size} samples; need at least 10", file=file)
    dts = np.diff(t)
    tick = float(np.median(dts))
    if tick <= 0 or np.max(np.abs(dts - tick)) > 1e-6 * max(tick, 1e-9) + 1e-9:
        raise InputError("time_s must be uniformly spaced", file=file, column="time_s")
    n_sub = max(1, int(round(tick / params.dt_s)))
    dt = tick / n_sub
    cmd = np.column_stack([arr["u_hp"], arr["u_lp"]])
    # samples are the state at the end of each interval: the interval i runs (t_i - tick, t_i]
    ps = arr["supply_kPa"] * 1e3
    p_meas = arr["pressure_kPa"] * 1e3
    p0 = p_meas[0]
    # first sample: pressure before the first interval is not logged; take it from the first sample
    v0 = float(act.volume(p0))
    aV = np.ascontiguousarray(act.volume_m3, dtype=float)
    aP = np.ascontiguousarray(act.pressure_Pa, dtype=float)
    th, tl = params.valve_hp.as_array(), params.valve_lp.as_array()
    if cmd[1:, 0].sum() == 0 or cmd[1:, 1].sum() == 0:
        raise InputError("the log must open both valves at least once to identify both flow factors", file=file)

    def model(z):
        return replay(
            cmd[1:],
            ps[1:],
            v0,
            n_sub,
            dt,
            kv0[0] * np.exp(z[0]),
            kv0[1] * np.exp(z[1]),
            params.p_tr_Pa,
            params.p_tank_Pa,
            th,
            tl,
            aV,
            aP,
        )

    def resid(z):
        return (model(z) - p_meas[1:]) / 1e3

    sol = least_squares(resid, np.zeros(2), method="trf", x_scale=1.0, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    if not sol.success:
        raise ModelError(f"identification did not converge: {sol.message}")
    r = sol.fun
    dof = max(1, r.size - 2)
    s2 = float(r @ r) / dof
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        se = np.array([np.inf, np.inf])
    f = np.exp(sol.x)
    return IdentResult(
        float(kv0[0] * f[0]),
        float(kv0[1] * f[1]),
        float(f[0]),
        float(f[1]),
        float(np.sqrt(np.mean(r**2)) * 1e3),
        float(kv0[0] * f[0] * se[0]),
        float(kv0[1] * f[1] * se[1]),
        int(r.size),
    )


def read_log(path) -> pd.DataFrame:
    """Read an identification log CSV (see the module docstring)."""
    path = Path(path)
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"cannot read as CSV: {exc}", file=path) from None
    return df
