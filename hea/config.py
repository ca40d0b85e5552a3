"""The pipeline's configuration file (TOML): schema, defaults and validation; the stages' names.

Every key is known; an unknown key is an :class:`hea_core.errors.InputError` naming it (``[design].turnz``), a
wrong type names the key and the type expected. Paths in the file are relative to the file itself.
``examples/pipeline.toml`` lists every key with its default and what it means (a test keeps it in step
with :data:`DEFAULTS`).

Example (every key optional)::

    [bench]
    data = ["my_tests/*.csv"]        # files or globs; default: the bundled synthetic reference set
    srmd_dir = "tensile/"            # real tensile files (SRMD format); default ../shared if present
    [design]
    materials = ["PUR", "TPE", "NR", "PDMS"]
    turns = [0, 400, 20]             # start, stop (inclusive), step
    max_pressure_kPa = 600.0         # supply limit (pressure switch)
    operating_pressure_kPa = 200.0
    payload_g = 10.0
    rule = "max-angle"               # max-angle | max-force | paper (PDMS, 240 turns)
    fem_check = true                 # FEM of the chosen design against its tables
    fem_mesh = "coarse"              # tiny | coarse | default | fine (actuator_design.fem.mesh.PRESETS)
    [control]
    scenarios = ["chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion"]
    duration_s = 20.0                # chirp length (0 -> 1 Hz); chirp-mismatch identifies Kv_HP, Kv_LP
    repeats = 50                     # runs per setting of the position statistics (findings need >= 50)
    [loop]
    enabled = true
    fps = 30.0
    latency_ms = 40.0                # vision processing latency (assumed; the paper gives none)
    can_delay_ms = 4.0               # the paper's CAN round trip
    duration_s = 4.0
    targets_mm = [25.0, 50.0]        # tip-y targets (mm, actuator base frame); default [] = the chosen
                                     # design's tip at 50 and 100 kPa
    [camera]
    calibration = "cam.json"         # a calibration from `hea vision calibrate`; default: the synthetic rig
"""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

from control.scenarios.registry import SCENARIOS
from hea_core.errors import InputError

#: the pipeline's stages in order (their modules and dependency graph: :mod:`hea.stages`)
STAGES = ("bench", "materials", "design", "control", "loop", "report")

DEFAULTS: dict[str, dict] = {
    "bench": {"data": None, "srmd_dir": None},
    "design": {
        "materials": ["PUR", "TPE", "NR", "PDMS"],
        "turns": [0, 400, 20],
        "max_pressure_kPa": 600.0,
        "operating_pressure_kPa": 200.0,
        "payload_g": 10.0,
        "rule": "max-angle",
        "fem_check": True,
        "fem_mesh": "coarse",
    },
    "control": {
        "scenarios": list(SCENARIOS),
        "duration_s": 20.0,
        "repeats": 50,
    },
    "loop": {
        "enabled": True,
        "fps": 30.0,
        "latency_ms": 40.0,
        "can_delay_ms": 4.0,
        "duration_s": 4.0,
        "targets_mm": [],
    },
    "camera": {"calibration": None},
}

# key -> (accepted python types, description for messages, is_path)
_TYPES: dict[str, dict[str, tuple]] = {
    "bench": {
        "data": ((list, str, type(None)), "a path, glob or list of them", True),
        "srmd_dir": ((str, type(None)), "a folder path", True),
    },
    "design": {
        "materials": ((list,), "a list of material names", False),
        "turns": ((list,), "[start, stop, step] fiber turns", False),
        "max_pressure_kPa": ((int, float), "a number (kPa)", False),
        "operating_pressure_kPa": ((int, float), "a number (kPa)", False),
        "payload_g": ((int, float), "a number (g)", False),
        "rule": ((str,), "max-angle, max-force or paper", False),
        "fem_check": ((bool,), "true or false", False),
        "fem_mesh": ((str,), "tiny, coarse, default or fine", False),
    },
    "control": {
        "scenarios": ((list,), "a list of scenario names", False),
        "duration_s": ((int, float), "a number (s)", False),
        "repeats": ((int,), "an integer number of runs", False),
    },
    "loop": {
        "enabled": ((bool,), "true or false", False),
        "fps": ((int, float), "a number (frames per second)", False),
        "latency_ms": ((int, float), "a number (ms)", False),
        "can_delay_ms": ((int, float), "a number (ms)", False),
        "duration_s": ((int, float), "a number (s)", False),
        "targets_mm": ((list,), "a list of tip-y targets (mm)", False),
    },
    "camera": {"calibration": ((str, type(None)), "a calibration JSON path", True)},
}

#: the FEM check's mesh presets (actuator_design.fem.mesh.PRESETS; a test keeps them in step)
FEM_MESHES = ("tiny", "coarse", "default", "fine")


def default_config() -> dict:
    """A deep copy of the defaults."""
    return copy.deepcopy(DEFAULTS)


def load_config(path: str | Path | None) -> dict:
    """Read and validate a pipeline TOML file; ``None`` gives the defaults.

    Raises
    ------
    InputError
        Unreadable TOML (with its line), unknown section or key, wrong type or value.
    """
    cfg = default_config()
    if path is None:
        return cfg
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("configuration file not found", file=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=path) from None
    return merge_config(cfg, raw, base_dir=path.parent, file=path)


def merge_config(cfg: dict, raw: dict, *, base_dir: Path | None = None, file=None) -> dict:
    """Validate ``raw`` (a parsed TOML mapping) and merge it over ``cfg``."""
    for section, values in raw.items():
        if section not in _TYPES:
            raise InputError(f"unknown section [{section}]; expected one of {', '.join(_TYPES)}", file=file)
        if not isinstance(values, dict):
            raise InputError(f"[{section}] must be a table", file=file)
        for key, value in values.items():
            spec = _TYPES[section].get(key)
            if spec is None:
                raise InputError(
                    f"unknown key [{section}].{key}; expected one of {', '.join(_TYPES[section])}", file=file
                )
            types, desc, is_path = spec
            if isinstance(value, bool) and bool not in types:
                raise InputError(f"[{section}].{key} = {value!r}: expected {desc}", file=file)
            if not isinstance(value, types):
                raise InputError(f"[{section}].{key} = {value!r}: expected {desc}", file=file)
            if is_path and value is not None and base_dir is not None:
                value = (
                    [str(_resolve(v, base_dir)) for v in value]
                    if isinstance(value, list)
                    else str(_resolve(value, base_dir))
                )
            cfg[section][key] = value
    _check_values(cfg, file)
    return cfg


def _resolve(p: str, base: Path) -> Path:
    q = Path(p).expanduser()
    return q if q.is_absolute() else base / q


def _check_values(cfg: dict, file) -> None:
    d = cfg["design"]
    t = d["turns"]
    if (
        len(t) != 3
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in t)
        or t[0] < 0
        or t[1] < t[0]
        or t[2] <= 0
    ):
        raise InputError(
            f"[design].turns = {t!r}: expected [start, stop, step] integers with 0 <= start <= stop and step > 0",
            file=file,
        )
    for key in ("max_pressure_kPa", "operating_pressure_kPa"):
        if not d[key] > 0:
            raise InputError(f"[design].{key} = {d[key]!r}: expected > 0", file=file)
    if d["operating_pressure_kPa"] > d["max_pressure_kPa"]:
        raise InputError("[design].operating_pressure_kPa exceeds [design].max_pressure_kPa", file=file)
    if d["payload_g"] < 0:
        raise InputError(f"[design].payload_g = {d['payload_g']!r}: expected >= 0", file=file)
    if d["fem_mesh"] not in FEM_MESHES:
        raise InputError(f"[design].fem_mesh = {d['fem_mesh']!r}: expected {', '.join(FEM_MESHES)}", file=file)
    if d["rule"] not in ("max-angle", "max-force", "paper"):
        raise InputError(f"[design].rule = {d['rule']!r}: expected max-angle, max-force or paper", file=file)
    if not d["materials"] or not all(isinstance(m, str) for m in d["materials"]):
        raise InputError("[design].materials: expected a non-empty list of names", file=file)
    for s in cfg["control"]["scenarios"]:
        if s not in SCENARIOS:
            raise InputError(
                f"[control].scenarios: unknown scenario {s!r}; expected any of {', '.join(SCENARIOS)}", file=file
            )
    if not cfg["control"]["duration_s"] > 0:
        raise InputError("[control].duration_s: expected > 0", file=file)
    if isinstance(cfg["control"]["repeats"], bool) or not cfg["control"]["repeats"] >= 2:
        raise InputError(f"[control].repeats = {cfg['control']['repeats']!r}: expected an integer >= 2", file=file)
    lp = cfg["loop"]
    for key in ("fps", "duration_s"):
        if not lp[key] > 0:
            raise InputError(f"[loop].{key} = {lp[key]!r}: expected > 0", file=file)
    for key in ("latency_ms", "can_delay_ms"):
        if lp[key] < 0:
            raise InputError(f"[loop].{key} = {lp[key]!r}: expected >= 0", file=file)
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in lp["targets_mm"]):
        raise InputError("[loop].targets_mm: expected a list of numbers (mm)", file=file)


def parse_stages(text: str | None) -> tuple[str, ...]:
    """``"design,control"`` -> ("design", "control") in pipeline order; ``None`` -> all stages."""
    if text is None:
        return STAGES
    wanted = [s.strip() for s in text.split(",") if s.strip()]
    for s in wanted:
        if s not in STAGES:
            raise InputError(f"--stages: unknown stage {s!r}; expected any of {', '.join(STAGES)}")
    return tuple(s for s in STAGES if s in wanted)


def quick_overrides(cfg: dict) -> dict:
    """A reduced configuration for smoke tests: few designs, short simulations, one loop target."""
    cfg = copy.deepcopy(cfg)
    cfg["design"]["turns"] = [0, 300, 60]
    cfg["control"]["duration_s"] = 4.0
    cfg["control"]["repeats"] = 3
    cfg["design"]["fem_mesh"] = "tiny"
    cfg["control"]["scenarios"] = ["chirp", "chirp-mismatch", "position", "hysteresis"]
    cfg["loop"]["duration_s"] = 2.0
    cfg["quick"] = True
    return cfg
