"""Identification from a log file, checked against the log's provenance (``hea control identify``)."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np

from control.formats.designfile import load_actuator
from control.formats.logfile import read_log
from control.identify.kv import identify_kv
from control.models.actuator import Actuator, paper_actuator
from control.plant.params import KV_PAPER, DriveParams, ValveTiming
from hea_core import paper
from hea_core.errors import InputError, ParameterError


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
    """Identify from a log file (:mod:`control.formats.logfile`), checking it against its provenance.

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
