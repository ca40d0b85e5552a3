"""Test metadata: from a sidecar YAML/JSON beside the data file and from the file's own header.

Keys as a lab writes them, with units in the names where the value has a dimension::

    test_id: PDMS-240-F1          sample_id: PDMS-240-A      material: PDMS     fiber_turns: 240
    length_mm: 170   r_out_mm: 8   r_in_mm: 5                 # geometry (default: the paper's tube)
    date: 2016-09-01  operator: MMK  instrument: Kyowa LTS-1KA 10 N load cell, LabVIEW 2012
    load_cell_capacity_N: 10      load_cell_noise_N: 0.02     # over-range and noise limits
    contact_angle_deg: 10         # force tests: the tube's angle when its tip meets the load cell
                                  # (default 0: held straight)
    steps: {start: 0.5, stop: 5, step: 0.5, unit: bar, tolerance: 0.05}   # the declared pattern
    pressure_range: {min: 0, max: 5.2, unit: bar}              # optional; default: the pattern
    column_map: {"Pressure (bar)": pressure_bar, "Load (N)": force_N}
    synthetic: true  generator: scripts/make_bench_reference.py  seed: 20161

The sidecar is ``<stem>.yaml``, ``<stem>.yml`` or ``<stem>.json`` beside the file. A key given in both
the header and the sidecar must agree (else a "mismatched metadata" problem). Values are converted to
SI here (``length_m``, ``step_Pa``, ...); the defaults below are stated, never guessed silently: the
record keeps ``defaulted`` listing the keys that took a default.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import yaml

from actuator_design.geometry import FIBER_DIAMETER_M, max_turns
from hea_core import paper
from hea_core.errors import DataFormatError, Problem
from hea_core.units import FACTORS, split_unit

#: field -> hea_core.units quantity (dimensioned) or a python type
FIELDS: dict[str, object] = {
    "test_id": str,
    "sample_id": str,
    "material": str,
    "fiber_turns": int,
    "kind": str,
    "length": "length",
    "r_out": "length",
    "r_in": "length",
    "fiber_diameter": "length",
    "date": str,
    "operator": str,
    "instrument": str,
    "notes": str,
    "load_cell_capacity": "force",
    "load_cell_noise": "force",
    "contact_angle": "angle",
    "synthetic": bool,
    "generator": str,
    "seed": int,
    "true_mu": "stress",
    "steps": dict,
    "pressure_range": dict,
    "column_map": dict,
    "tdms_group": str,
}

_SI_UNIT = {"length": "m", "force": "N", "stress": "Pa", "pressure": "Pa", "angle": "rad"}

#: the paper's tube (Appendix: length 170 mm, outer radius 8 mm, inner radius 5 mm) and its 10 N cell
DEFAULTS = {
    "length_m": paper.LENGTH_M,
    "r_out_m": paper.R_OUT_M,
    "r_in_m": paper.R_IN_M,
    "load_cell_capacity_N": paper.LOAD_CELL_CAPACITY_N,
    "contact_angle_rad": 0.0,
    # assumed noise of a 10 N strain-gauge cell with a LabVIEW DAQ (about 0.1 % of range)
    "load_cell_noise_N": 0.01,
}


def sidecar_path(path: Path) -> Path | None:
    """The sidecar metadata file of ``path``, if one exists."""
    for suffix in (".yaml", ".yml", ".json"):
        cand = path.with_suffix(suffix)
        if cand.is_file() and cand != path:
            return cand
    return None


def read_sidecar(path: Path) -> dict:
    """Raw key/value pairs of a sidecar file (YAML or JSON; UTF-8, else Windows-1252 text)."""
    data = path.read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = data.decode("cp1252", errors="replace")
    try:
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        raise DataFormatError(f"cannot parse metadata: {exc}", file=path) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise DataFormatError("metadata must be a mapping of key: value", file=path)
    return data


def yaml_key_rows(lines: list[str], rows) -> dict[str, int]:
    """Top-level key -> 1-based file line of a YAML (or JSON) mapping given as ``lines``.

    ``rows`` is the file line of each of ``lines`` (a list), or the line of the first (an int). Returns
    ``{}`` for text that is not a mapping (the parser reports that itself).
    """
    if not lines:
        return {}
    try:
        node = yaml.compose("\n".join(lines))
    except yaml.YAMLError:
        return {}
    if not isinstance(node, yaml.MappingNode):
        return {}
    out = {}
    for key, _ in node.value:
        i = key.start_mark.line
        out[str(key.value)] = (
            rows[i] if isinstance(rows, list) and i < len(rows) else (rows + i if isinstance(rows, int) else None)
        )
    return out


def sidecar_key_rows(path: Path) -> dict[str, int]:
    """Top-level key -> 1-based line in a sidecar file (for problems naming where a value was given)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return {}
    return yaml_key_rows(text.splitlines(), 1)


def parse_header_yaml(lines: list[str], file: Path, first_line: int) -> dict:
    """Header comment lines (``# key: value``, without the ``#``) parsed as one YAML mapping."""
    if not lines:
        return {}
    try:
        data = yaml.safe_load("\n".join(lines))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        row = first_line + mark.line if mark is not None else first_line
        raise DataFormatError(
            f"header metadata is not 'key: value' lines: {exc}".split("\n")[0], file=file, row=row
        ) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise DataFormatError("header metadata must be 'key: value' lines", file=file, row=first_line)
    return data


def normalise(raw: dict, origin: str, file) -> tuple[dict, list[Problem]]:
    """Convert raw metadata to SI keys. Unknown keys go to ``extra``; returns (meta, problems)."""
    meta: dict = {}
    extra: dict = {}
    problems: list[Problem] = []
    for key, value in raw.items():
        key = str(key).strip()
        base, unit = split_unit(key)
        kind = FIELDS.get(base)
        if kind is None:
            extra[key] = value
            continue
        if isinstance(kind, str):
            if unit is None or unit not in FACTORS[kind]:
                problems.append(
                    Problem(
                        f"{origin} metadata {key!r} needs a {kind} unit suffix, e.g. "
                        f"{base}_{next(iter(FACTORS[kind]))}",
                        file=file,
                    )
                )
                continue
            try:
                v = float(value) * FACTORS[kind][unit]
            except (TypeError, ValueError):
                problems.append(Problem(f"{origin} metadata {key!r}={value!r} is not a number", file=file))
                continue
            if not math.isfinite(v):
                problems.append(Problem(f"{origin} metadata {key!r} is not finite", file=file))
                continue
            meta[f"{base}_{_SI_UNIT[kind]}"] = v
        elif kind is dict:
            if not isinstance(value, dict):
                problems.append(Problem(f"{origin} metadata {key!r} must be a mapping", file=file))
                continue
            if base == "steps":
                problems += _steps(value, origin, file, meta)
            elif base == "pressure_range":
                problems += _range(value, origin, file, meta)
            else:
                meta[base] = {str(k): (None if v is None else str(v)) for k, v in value.items()}
        elif kind is int:
            try:
                if isinstance(value, bool) or float(value) != int(float(value)):
                    raise ValueError
                meta[base] = int(float(value))
            except (TypeError, ValueError):
                problems.append(Problem(f"{origin} metadata {key!r}={value!r} is not an integer", file=file))
        elif kind is bool:
            if isinstance(value, bool):
                meta[base] = value
            elif str(value).strip().lower() in ("true", "yes", "1"):
                meta[base] = True
            elif str(value).strip().lower() in ("false", "no", "0"):
                meta[base] = False
            else:
                problems.append(Problem(f"{origin} metadata {key!r}={value!r} is not true/false", file=file))
        else:
            meta[base] = str(value)
    if extra:
        meta["extra"] = extra
    return meta, problems


def _pressure(value, unit, what, origin, file, problems):
    try:
        return float(value) * FACTORS["pressure"][unit]
    except (TypeError, ValueError):
        problems.append(Problem(f"{origin} metadata {what}={value!r} is not a number", file=file))
        return None


def _steps(d: dict, origin, file, meta) -> list[Problem]:
    problems: list[Problem] = []
    unit = d.get("unit")
    if unit not in FACTORS["pressure"]:
        return [
            Problem(
                f"{origin} metadata steps.unit={unit!r}: expected one of {', '.join(FACTORS['pressure'])}", file=file
            )
        ]
    vals = {}
    for k in ("start", "stop", "step"):
        if k not in d:
            problems.append(Problem(f"{origin} metadata steps needs {k!r}", file=file))
            continue
        vals[k] = _pressure(d[k], unit, f"steps.{k}", origin, file, problems)
    tol = _pressure(d["tolerance"], unit, "steps.tolerance", origin, file, problems) if "tolerance" in d else None
    if problems or None in vals.values():
        return problems
    if not (vals["step"] > 0 and vals["stop"] > vals["start"] >= 0):
        return [Problem(f"{origin} metadata steps: expected 0 <= start < stop and step > 0", file=file)]
    n = (vals["stop"] - vals["start"]) / vals["step"]
    if abs(n - round(n)) > 1e-6:
        return [Problem(f"{origin} metadata steps: (stop - start) is not a whole number of steps", file=file)]
    meta["step_start_Pa"], meta["step_stop_Pa"], meta["step_Pa"] = vals["start"], vals["stop"], vals["step"]
    meta["step_unit"] = unit
    if tol is not None:
        if not 0 < tol < vals["step"] / 2:
            return [Problem(f"{origin} metadata steps.tolerance must be in (0, step/2)", file=file)]
        meta["step_tolerance_Pa"] = tol
    return problems


def _range(d: dict, origin, file, meta) -> list[Problem]:
    problems: list[Problem] = []
    unit = d.get("unit")
    if unit not in FACTORS["pressure"]:
        return [
            Problem(
                f"{origin} metadata pressure_range.unit={unit!r}: expected one of {', '.join(FACTORS['pressure'])}",
                file=file,
            )
        ]
    lo = _pressure(d.get("min"), unit, "pressure_range.min", origin, file, problems)
    hi = _pressure(d.get("max"), unit, "pressure_range.max", origin, file, problems)
    if problems:
        return problems
    if not hi > lo:
        return [Problem(f"{origin} metadata pressure_range: expected min < max", file=file)]
    meta["pressure_min_Pa"], meta["pressure_max_Pa"] = lo, hi
    return problems


def _same(a, b) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        try:
            return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
        except (TypeError, ValueError):
            return False
    return a == b


def merge(header: dict, sidecar: dict, file, sidecar_file) -> tuple[dict, list[Problem]]:
    """Merge normalised header and sidecar metadata; any key on which they disagree is a problem."""
    problems = []
    out = dict(header)
    for k, v in sidecar.items():
        if k == "extra":
            out.setdefault("extra", {}).update(v)
            continue
        if k in header and not _same(header[k], v):
            problems.append(
                Problem(
                    f"mismatched metadata {k!r}: file header says {header[k]!r}, "
                    f"{Path(str(sidecar_file)).name} says {v!r}",
                    file=file,
                )
            )
        out[k] = v
    return out, problems


#: key -> (lowest, highest, whether the bounds are open) of the values the models can use (SI)
RANGES = {
    "length_m": (0.0, None, True),
    "r_out_m": (0.0, None, True),
    "r_in_m": (0.0, None, True),
    "fiber_diameter_m": (0.0, None, True),
    "load_cell_capacity_N": (0.0, None, True),
    "load_cell_noise_N": (0.0, None, False),
    "contact_angle_rad": (0.0, math.pi, False),
    "true_mu_Pa": (0.0, None, True),
    "fiber_turns": (0, None, False),
}


def check_ranges(meta: dict, file) -> list[Problem]:
    """Problems for metadata outside the physical domain (a negative length, r_in >= r_out, ...), so a bad
    header is refused at ingest rather than stored and failing later in a fit."""
    problems = []
    for k, (lo, hi, open_) in RANGES.items():
        v = meta.get(k)
        if v is None:
            continue
        bad_lo = v <= lo if open_ else v < lo
        bad_hi = hi is not None and (v >= hi if k == "contact_angle_rad" else v > hi)
        if bad_lo or bad_hi:
            want = (f"> {lo:g}" if open_ else f">= {lo:g}") + (f" and < {hi:g}" if hi is not None else "")
            problems.append(Problem(f"metadata {k}={v!r} out of range: expected {want}", file=file))
    n, length = meta.get("fiber_turns"), meta.get("length_m", paper.LENGTH_M)
    if n is not None and length and length > 0:
        fd = meta.get("fiber_diameter_m")
        most = max_turns(length, fd if fd is not None and fd > 0 else FIBER_DIAMETER_M)
        if n > most:
            problems.append(
                Problem(f"metadata fiber_turns={n!r} out of range: expected <= {most} (ten layers of yarn)", file=file)
            )
    ri, ro = meta.get("r_in_m"), meta.get("r_out_m")
    if ri is not None and ro is not None and ri > 0 and ro > 0 and ri >= ro:
        problems.append(Problem(f"metadata r_in_m={ri:g} must be below r_out_m={ro:g}", file=file))
    return problems


def with_defaults(meta: dict) -> dict:
    """Fill the stated defaults (see :data:`DEFAULTS`) and the step tolerance (10 % of a step)."""
    out = dict(meta)
    defaulted = []
    for k, v in DEFAULTS.items():
        if k not in out:
            out[k] = v
            defaulted.append(k)
    if "step_Pa" in out and "step_tolerance_Pa" not in out:
        out["step_tolerance_Pa"] = 0.1 * out["step_Pa"]
        defaulted.append("step_tolerance_Pa")
    if "step_Pa" in out and "pressure_min_Pa" not in out:
        out["pressure_min_Pa"] = out["step_start_Pa"] - out["step_tolerance_Pa"]
        out["pressure_max_Pa"] = out["step_stop_Pa"] + out["step_tolerance_Pa"]
        defaulted.append("pressure_range")
    out["defaulted"] = defaulted
    return out
