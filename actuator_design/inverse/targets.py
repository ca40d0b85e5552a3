"""What the user needs from a tube: targets (to meet within a tolerance) and limits (to respect).

All SI inside. Each target has a normalised error ``e`` (0 when met exactly, 1 at its tolerance), so that
one scale ranks them all and "met" means ``e <= 1``:

- :class:`AngleTarget`: free bending angle theta* at pressure p, ``e = |theta - theta*| / (rel_tol theta*)``
  (default 2 %);
- :class:`TipTarget`: tip position (x*, y*) at p (layer tip, the design.json frame), optionally a pose
  (the tip angle too): ``e = max(|r - r*| / tol, |theta - theta*| / angle_tol)`` (defaults 1 mm, 2 deg);
- :class:`PathTarget`: a planar tip path over a pressure ramp, points (p_k, x_k, y_k):
  ``e = RMS_k |r(p_k) - r_k| / rms_tol`` (default 1 mm);

and the limits (inequalities, "met" when they hold):

- :class:`ForceLimit`: blocked force >= F at p (the stop holding the tube at ``angle_rad``, 0: straight);
- :class:`PayloadLimit`: a tip mass m lifted to tip height >= h at p (elastica with self-weight, gravity -y);
- ``max_volume_m3``: fill volume (added over V0) <= V at the operating pressure;
- ``max_pressure_Pa``: the working pressure: every target pressure <= p_max and the tube inside the model
  and within its strength up to p_max (default: the largest target pressure; never above the 600 kPa
  supply);
- ``strength_fraction``: largest wall stretch ``lambda_max - 1 <= fraction * elongation at break``
  (:mod:`.strength`).

Readers: :func:`targets_from_toml` (a targets file, the complex cases), :func:`read_path_csv` (a path CSV
with columns ``pressure_kPa, tip_x_mm, tip_y_mm``); the CLI builds :class:`Targets` directly.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from hea_core import paper
from hea_core.errors import DataFormatError, InputError

#: default tolerances: 2 % on an angle, 1 mm on a tip, 1 mm RMS on a path, 2 deg on a pose's angle
ANGLE_REL_TOL = 0.02
TIP_TOL_M = 1e-3
PATH_RMS_TOL_M = 1e-3
POSE_ANGLE_TOL_RAD = math.radians(2.0)
#: extra objectives a user may ask for beside meeting the targets
OBJECTIVES = ("none", "max-force", "min-volume")


def _positive(v, name, unit):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise InputError(f"{name} must be a number > 0 {unit}, got {v!r}", column=name)
    return float(v)


def _pressure(v, name):
    return _positive(v, name, "Pa")


@dataclass(frozen=True)
class AngleTarget:
    """Free bending angle ``angle_rad`` (rad, > 0) at ``pressure_Pa`` (Pa), met within ``rel_tol``."""

    pressure_Pa: float
    angle_rad: float
    rel_tol: float = ANGLE_REL_TOL

    def __post_init__(self):
        _pressure(self.pressure_Pa, "pressure_Pa")
        _positive(self.angle_rad, "angle_rad", "rad")
        _positive(self.rel_tol, "rel_tol", "(-)")

    def error(self, angle_rad) -> np.ndarray:
        return np.abs(np.asarray(angle_rad, float) - self.angle_rad) / (self.rel_tol * self.angle_rad)

    def label(self) -> str:
        return f"angle {math.degrees(self.angle_rad):.4g} deg at {self.pressure_Pa / 1e3:.4g} kPa"


@dataclass(frozen=True)
class TipTarget:
    """Tip (x, y) (m) at ``pressure_Pa``; with ``angle_rad`` a pose (position and tip angle)."""

    pressure_Pa: float
    x_m: float
    y_m: float
    angle_rad: float | None = None
    tol_m: float = TIP_TOL_M
    angle_tol_rad: float = POSE_ANGLE_TOL_RAD

    def __post_init__(self):
        _pressure(self.pressure_Pa, "pressure_Pa")
        for name in ("x_m", "y_m"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{name} must be a finite number (m), got {v!r}", column=name)
        _positive(self.tol_m, "tol_m", "m")
        _positive(self.angle_tol_rad, "angle_tol_rad", "rad")

    def error(self, x_m, y_m, angle_rad) -> np.ndarray:
        e = np.hypot(np.asarray(x_m, float) - self.x_m, np.asarray(y_m, float) - self.y_m) / self.tol_m
        if self.angle_rad is not None:
            e = np.maximum(e, np.abs(np.asarray(angle_rad, float) - self.angle_rad) / self.angle_tol_rad)
        return e

    def label(self) -> str:
        pose = "" if self.angle_rad is None else f", {math.degrees(self.angle_rad):.4g} deg"
        return f"tip ({self.x_m * 1e3:.4g}, {self.y_m * 1e3:.4g}) mm{pose} at {self.pressure_Pa / 1e3:.4g} kPa"


@dataclass(frozen=True)
class PathTarget:
    """Tip path: points (x_k, y_k) (m) the tip passes at the increasing pressures p_k (Pa)."""

    pressure_Pa: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    rms_tol_m: float = PATH_RMS_TOL_M
    source: str = "points"

    def __post_init__(self):
        p, x, y = (np.atleast_1d(np.asarray(v, float)) for v in (self.pressure_Pa, self.x_m, self.y_m))
        if not (p.ndim == x.ndim == y.ndim == 1 and p.size == x.size == y.size) or p.size < 2:
            raise InputError(f"{self.source}: a path needs at least 2 points of (pressure, x, y) of equal length")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise InputError(f"{self.source}: path values must be finite numbers")
        if np.any(p <= 0) or np.any(np.diff(p) <= 0):
            raise InputError(f"{self.source}: path pressures must be > 0 and increasing")
        _positive(self.rms_tol_m, "rms_tol_m", "m")
        for name, v in (("pressure_Pa", p), ("x_m", x), ("y_m", y)):
            object.__setattr__(self, name, v)

    def error(self, x_m, y_m) -> np.ndarray:
        d2 = (np.asarray(x_m, float) - self.x_m) ** 2 + (np.asarray(y_m, float) - self.y_m) ** 2
        return np.sqrt(np.mean(d2, axis=-1)) / self.rms_tol_m

    def label(self) -> str:
        return (
            f"path of {self.pressure_Pa.size} points, {self.pressure_Pa[0] / 1e3:.4g}-"
            f"{self.pressure_Pa[-1] / 1e3:.4g} kPa, RMS <= {self.rms_tol_m * 1e3:.3g} mm"
        )


@dataclass(frozen=True)
class ForceLimit:
    """Blocked force >= ``force_N`` (N) at ``pressure_Pa``, the stop holding the tube at ``angle_rad``."""

    force_N: float
    pressure_Pa: float
    angle_rad: float = 0.0

    def __post_init__(self):
        _positive(self.force_N, "force_N", "N")
        _pressure(self.pressure_Pa, "pressure_Pa")
        if not (0.0 <= self.angle_rad < math.pi):
            raise InputError(f"force contact angle must be 0 <= angle < 180 deg, got {self.angle_rad!r} rad")

    def label(self) -> str:
        at = "" if self.angle_rad == 0 else f" held at {math.degrees(self.angle_rad):.3g} deg"
        return f"blocked force >= {self.force_N:.4g} N at {self.pressure_Pa / 1e3:.4g} kPa{at}"


@dataclass(frozen=True)
class PayloadLimit:
    """A tip mass ``mass_kg`` lifted to a tip height >= ``height_m`` (m, gravity -y) at ``pressure_Pa``."""

    mass_kg: float
    height_m: float
    pressure_Pa: float

    def __post_init__(self):
        _positive(self.mass_kg, "mass_kg", "kg")
        if not math.isfinite(self.height_m):
            raise InputError(f"payload height must be finite, got {self.height_m!r}")
        _pressure(self.pressure_Pa, "pressure_Pa")

    def label(self) -> str:
        return f"lift {self.mass_kg * 1e3:.4g} g to {self.height_m * 1e3:.4g} mm at {self.pressure_Pa / 1e3:.4g} kPa"


@dataclass(frozen=True)
class Targets:
    """Every target and limit of one inverse problem (SI)."""

    angles: tuple = ()
    tips: tuple = ()
    path: PathTarget | None = None
    force: ForceLimit | None = None
    payload: PayloadLimit | None = None
    max_volume_m3: float | None = None
    operating_pressure_Pa: float | None = None
    max_pressure_Pa: float | None = None
    strength_fraction: float | None = None
    #: user-given elongation at break (strain, e.g. 3.64 for 364 %) by material name, with a source
    elongation_at_break: dict = field(default_factory=dict)
    objective: str = "none"

    def __post_init__(self):
        object.__setattr__(self, "angles", tuple(self.angles))
        object.__setattr__(self, "tips", tuple(self.tips))
        if self.max_pressure_Pa is not None:
            _pressure(self.max_pressure_Pa, "max_pressure_Pa")
        if not (self.angles or self.tips or self.path is not None or self.force or self.payload):
            raise InputError(
                "no target given: give an angle at a pressure, a tip, a path, a force or a payload to lift"
            )
        if self.max_volume_m3 is not None:
            _positive(self.max_volume_m3, "max_volume_m3", "m^3")
        if self.strength_fraction is not None and not (0 < self.strength_fraction <= 1):
            raise InputError(f"strength fraction must be in (0, 1], got {self.strength_fraction!r}")
        if self.objective not in OBJECTIVES:
            raise InputError(f"unknown objective {self.objective!r}; expected one of {', '.join(OBJECTIVES)}")
        top = max(self.pressures_Pa())
        limit = paper.SUPPLY_MAX_PA if self.max_pressure_Pa is None else self.max_pressure_Pa
        if top > limit or limit > paper.SUPPLY_MAX_PA:
            raise InputError(
                f"a target asks for {max(top, limit) / 1e3:g} kPa, above the working pressure limit "
                f"{min(limit, paper.SUPPLY_MAX_PA) / 1e3:g} kPa (the supply gives at most "
                f"{paper.SUPPLY_MAX_PA / 1e3:g} kPa)"
            )
        if self.operating_pressure_Pa is None:
            object.__setattr__(self, "operating_pressure_Pa", top)
        _pressure(self.operating_pressure_Pa, "operating_pressure_Pa")

    def pressures_Pa(self) -> list[float]:
        """Every pressure a target or limit names (Pa)."""
        out = [t.pressure_Pa for t in (*self.angles, *self.tips)]
        if self.path is not None:
            out += list(self.path.pressure_Pa)
        out += [t.pressure_Pa for t in (self.force, self.payload) if t is not None]
        if self.operating_pressure_Pa is not None:
            out.append(self.operating_pressure_Pa)
        return out

    def labels(self) -> list[str]:
        out = [t.label() for t in (*self.angles, *self.tips)]
        if self.path is not None:
            out.append(self.path.label())
        return out

    def limit_labels(self) -> list[str]:
        out = [t.label() for t in (self.force, self.payload) if t is not None]
        if self.max_volume_m3 is not None:
            out.append(
                f"fill volume <= {self.max_volume_m3 * 1e6:.4g} ml at {self.operating_pressure_Pa / 1e3:.4g} kPa"
            )
        if self.strength_fraction is not None:
            out.append(f"largest wall strain <= {self.strength_fraction:g} x elongation at break")
        return out

    def scaled(
        self, angle_factors=None, tip_shift=None, path_shift=None, force_factor=None, volume_factor=None
    ) -> Targets:
        """The targets the model must aim at so that a response off by these factors/shifts meets the
        originals: angle theta* / c, tip r* - d, path r_k* - d_k, force F / c_F, volume V / c_V (output space
        mapping, :mod:`.verify`; c = FEM / model, d = FEM - model)."""
        angles = self.angles
        if angle_factors is not None:
            angles = tuple(replace(t, angle_rad=t.angle_rad / c) for t, c in zip(self.angles, angle_factors))
        tips = self.tips
        if tip_shift is not None:
            tips = tuple(replace(t, x_m=t.x_m - dx, y_m=t.y_m - dy) for t, (dx, dy) in zip(self.tips, tip_shift))
        path = self.path
        if path_shift is not None and path is not None:
            path = replace(path, x_m=path.x_m - path_shift[0], y_m=path.y_m - path_shift[1])
        force = self.force
        if force_factor is not None and force is not None:
            force = replace(force, force_N=force.force_N / force_factor)
        vmax = self.max_volume_m3
        if volume_factor is not None and vmax is not None:
            vmax = vmax / volume_factor
        return replace(self, angles=angles, tips=tips, path=path, force=force, max_volume_m3=vmax)

    def to_dict(self) -> dict:
        """JSON-ready, units in the keys."""
        d = {
            "angles": [
                {"pressure_kPa": t.pressure_Pa / 1e3, "angle_deg": math.degrees(t.angle_rad), "rel_tol": t.rel_tol}
                for t in self.angles
            ],
            "tips": [
                {
                    "pressure_kPa": t.pressure_Pa / 1e3,
                    "tip_x_mm": t.x_m * 1e3,
                    "tip_y_mm": t.y_m * 1e3,
                    "angle_deg": None if t.angle_rad is None else math.degrees(t.angle_rad),
                    "tol_mm": t.tol_m * 1e3,
                }
                for t in self.tips
            ],
            "path": None
            if self.path is None
            else {
                "pressure_kPa": (self.path.pressure_Pa / 1e3).tolist(),
                "tip_x_mm": (self.path.x_m * 1e3).tolist(),
                "tip_y_mm": (self.path.y_m * 1e3).tolist(),
                "rms_tol_mm": self.path.rms_tol_m * 1e3,
                "source": self.path.source,
            },
            "min_force": None
            if self.force is None
            else {
                "force_N": self.force.force_N,
                "pressure_kPa": self.force.pressure_Pa / 1e3,
                "angle_deg": math.degrees(self.force.angle_rad),
            },
            "payload": None
            if self.payload is None
            else {
                "mass_g": self.payload.mass_kg * 1e3,
                "height_mm": self.payload.height_m * 1e3,
                "pressure_kPa": self.payload.pressure_Pa / 1e3,
            },
            "max_volume_ml": None if self.max_volume_m3 is None else self.max_volume_m3 * 1e6,
            "operating_pressure_kPa": self.operating_pressure_Pa / 1e3,
            "max_pressure_kPa": None if self.max_pressure_Pa is None else self.max_pressure_Pa / 1e3,
            "strength_fraction": self.strength_fraction,
            "objective": self.objective,
        }
        return d


def read_path_csv(path, rms_tol_m=PATH_RMS_TOL_M) -> PathTarget:
    """A tip path from a CSV with columns ``pressure_kPa, tip_x_mm, tip_y_mm`` (one point a row)."""
    import pandas as pd

    path = Path(path)
    try:
        df = pd.read_csv(path, comment="#")
    except FileNotFoundError:
        raise DataFormatError("path file not found", file=path) from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise DataFormatError(f"cannot read the path CSV: {exc}", file=path) from None
    need = ("pressure_kPa", "tip_x_mm", "tip_y_mm")
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise DataFormatError(f"missing column(s) {', '.join(missing)}; expected columns {', '.join(need)}", file=path)
    for c in need:
        v = pd.to_numeric(df[c], errors="coerce")
        bad = np.flatnonzero(~np.isfinite(v.to_numpy(float)))
        if bad.size:
            raise DataFormatError(
                f"not a finite number: {df[c].iloc[bad[0]]!r}", file=path, row=int(bad[0]) + 2, column=c
            )
        df[c] = v
    try:
        return PathTarget(
            df["pressure_kPa"].to_numpy(float) * 1e3,
            df["tip_x_mm"].to_numpy(float) * 1e-3,
            df["tip_y_mm"].to_numpy(float) * 1e-3,
            rms_tol_m,
            source=str(path),
        )
    except InputError as exc:
        raise DataFormatError(exc.message, file=path) from None


_TOML_KEYS = {
    "angle",
    "tip",
    "path",
    "path_csv",
    "path_rms_tol_mm",
    "min_force",
    "payload",
    "max_volume_ml",
    "operating_pressure_kPa",
    "max_pressure_kPa",
    "strength",
    "objective",
    "space",
    "search",
    "materials",
}


def _num(d, key, where, default=None):
    v = d.get(key, default)
    if v is None:
        raise InputError(f"{where}: {key} is required")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{where}: {key} must be a number, got {v!r}")
    return float(v)


def targets_from_toml(path) -> tuple[Targets, dict]:
    """``(Targets, rest)`` from a targets file; ``rest`` holds its ``[space]``, ``[search]`` and
    ``materials`` tables for the caller (:mod:`.space`). Layout (units in the keys)::

        [[angle]]           pressure_kPa = 300, angle_deg = 90, rel_tol = 0.02
        [[tip]]             pressure_kPa, x_mm, y_mm, angle_deg (optional: a pose), tol_mm
        path = [[p_kPa, x_mm, y_mm], ...]   or   path_csv = "tip.csv" (relative to the file); path_rms_tol_mm
        [min_force]         force_N, pressure_kPa, angle_deg (default 0: held straight)
        [payload]           mass_g, height_mm, pressure_kPa
        max_volume_ml, operating_pressure_kPa, max_pressure_kPa, objective = "max-force"
        [strength]          fraction = 0.5, [strength.elongation_at_break_pct] "Dragon Skin 30" = 364
        materials = ["PDMS", "NR"]; [space] turns = [20, 400], wall_mm, r_in_mm, length_mm, segments
    """
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFormatError("targets file not found", file=path) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError) as exc:
        raise DataFormatError(f"not a TOML targets file: {exc}", file=path) from None
    unknown = sorted(set(doc) - _TOML_KEYS)
    if unknown:
        raise DataFormatError(
            f"unknown key(s) {', '.join(unknown)}; expected {', '.join(sorted(_TOML_KEYS))}", file=path
        )
    try:
        angles = [
            AngleTarget(
                _num(a, "pressure_kPa", f"angle {i + 1}") * 1e3,
                math.radians(_num(a, "angle_deg", f"angle {i + 1}")),
                _num(a, "rel_tol", f"angle {i + 1}", ANGLE_REL_TOL),
            )
            for i, a in enumerate(doc.get("angle", []))
        ]
        tips = [
            TipTarget(
                _num(t, "pressure_kPa", f"tip {i + 1}") * 1e3,
                _num(t, "x_mm", f"tip {i + 1}") * 1e-3,
                _num(t, "y_mm", f"tip {i + 1}") * 1e-3,
                None if t.get("angle_deg") is None else math.radians(_num(t, "angle_deg", f"tip {i + 1}")),
                _num(t, "tol_mm", f"tip {i + 1}", TIP_TOL_M * 1e3) * 1e-3,
            )
            for i, t in enumerate(doc.get("tip", []))
        ]
        rms = _num(doc, "path_rms_tol_mm", "path", PATH_RMS_TOL_M * 1e3) * 1e-3
        tpath = None
        if "path_csv" in doc:
            tpath = read_path_csv(path.parent / str(doc["path_csv"]), rms)
        elif "path" in doc:
            pts = np.asarray(doc["path"], float)
            if pts.ndim != 2 or pts.shape[1] != 3:
                raise InputError("path: expected a list of [pressure_kPa, x_mm, y_mm] points")
            tpath = PathTarget(pts[:, 0] * 1e3, pts[:, 1] * 1e-3, pts[:, 2] * 1e-3, rms, source=f"{path} path")
        force = None
        if "min_force" in doc:
            f = doc["min_force"]
            force = ForceLimit(
                _num(f, "force_N", "min_force"),
                _num(f, "pressure_kPa", "min_force") * 1e3,
                math.radians(_num(f, "angle_deg", "min_force", 0.0)),
            )
        payload = None
        if "payload" in doc:
            f = doc["payload"]
            payload = PayloadLimit(
                _num(f, "mass_g", "payload") * 1e-3,
                _num(f, "height_mm", "payload") * 1e-3,
                _num(f, "pressure_kPa", "payload") * 1e3,
            )
        strength = doc.get("strength", {})
        eab = {str(k): float(v) / 100.0 for k, v in strength.get("elongation_at_break_pct", {}).items()}
        kw = {}
        if "max_pressure_kPa" in doc:
            kw["max_pressure_Pa"] = _num(doc, "max_pressure_kPa", "max_pressure_kPa") * 1e3
        targets = Targets(
            angles=angles,
            tips=tips,
            path=tpath,
            force=force,
            payload=payload,
            max_volume_m3=None if "max_volume_ml" not in doc else _num(doc, "max_volume_ml", "max_volume_ml") * 1e-6,
            operating_pressure_Pa=None
            if "operating_pressure_kPa" not in doc
            else _num(doc, "operating_pressure_kPa", "operating_pressure_kPa") * 1e3,
            strength_fraction=None if "fraction" not in strength else _num(strength, "fraction", "strength"),
            elongation_at_break=eab,
            objective=str(doc.get("objective", "none")),
            **kw,
        )
    except DataFormatError:
        raise
    except InputError as exc:
        raise DataFormatError(exc.message, file=path) from None
    rest = {k: doc[k] for k in ("space", "search", "materials") if k in doc}
    return targets, rest
