"""The pipeline's configuration file (TOML): schema, defaults and validation; the stages' names.

The file is checked whole against one schema (:class:`PipelineConfig`, pydantic: each key's type, default
description and bounds declared once) before any stage runs, and every problem is reported at once
(:class:`hea_core.errors.ValidationError`): an unknown key names it (``[design].turnz``), a wrong type or a
value out of bounds names the key, the value and what is expected. Paths in the file are relative to the
file itself. What needs the library (material names, files that must exist, a calibration that loads) is
checked by :func:`hea.preflight.check` before the first stage.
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
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator
from pydantic import ValidationError as PydanticError

from control.scenarios.registry import SCENARIOS
from hea_core.errors import InputError, Problem, ValidationError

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

#: the FEM check's mesh presets (actuator_design.fem.mesh.PRESETS; a test keeps them in step)
FEM_MESHES = ("tiny", "coarse", "default", "fine")

#: keys holding paths (relative to the file they are written in)
PATH_KEYS = {("bench", "data"), ("bench", "srmd_dir"), ("camera", "calibration")}


def _field(default, expected: str, **bounds):
    """A key's default, what a message says is expected, and its bounds (pydantic's ``Field``)."""
    return Field(default, description=expected, **bounds)


class _Section(BaseModel):
    # strict: TOML's 1 is not true, 2.5 is not a count; extra: a misspelt key is an error, never ignored
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


Count = Annotated[int, Field(ge=0, le=20000)]
Millimetres = Annotated[float, Field(ge=-2000, le=2000)]


class BenchSection(_Section):
    data: str | list[str] | None = _field(None, "a path, glob or list of them")
    srmd_dir: str | None = _field(None, "a folder path")


class DesignSection(_Section):
    materials: list[str] = _field(..., "a non-empty list of material names", min_length=1, max_length=100)
    # at most 20000 turns (actuator_design.geometry bounds each design by its winding layers), 2000 designs
    turns: list[Count] = _field(
        ..., "[start, stop, step] fiber turns, 0 <= start <= stop, step > 0", min_length=3, max_length=3
    )
    max_pressure_kPa: float = _field(..., "a number (kPa) above 0, at most the 600 kPa supply", gt=0, le=600)
    operating_pressure_kPa: float = _field(..., "a number (kPa) above 0", gt=0, le=600)
    payload_g: float = _field(..., "a number (g), 0 to 5000", ge=0, le=5000)
    rule: Literal["max-angle", "max-force", "paper"] = _field(..., "max-angle, max-force or paper")
    fem_check: bool = _field(..., "true or false")
    fem_mesh: Literal[FEM_MESHES] = _field(..., "tiny, coarse, default or fine")

    @model_validator(mode="after")
    def _ranges(self):
        start, stop, step = self.turns
        if stop < start or step <= 0:
            raise ValueError("turns: expected [start, stop, step] integers with 0 <= start <= stop and step > 0")
        if (stop - start) // step + 1 > 2000:
            raise ValueError(f"turns: {(stop - start) // step + 1} values; at most 2000 (use a larger step)")
        if self.operating_pressure_kPa > self.max_pressure_kPa:
            raise ValueError("operating_pressure_kPa exceeds [design].max_pressure_kPa")
        return self


class ControlSection(_Section):
    scenarios: list[Literal[SCENARIOS]] = _field(..., f"a list of scenario names ({', '.join(SCENARIOS)})")
    # control.scenarios.common.MAX_DURATION_S bounds a run's log; the pipeline checks it too before any stage
    duration_s: float = _field(..., "a number (s) above 0, at most 2000", gt=0, le=2000)
    repeats: int = _field(..., "an integer number of runs, 2 to 10000", ge=2, le=10000)


#: most camera frames of one target's run in the vision loop: 30 frames/s for 20 minutes
MAX_LOOP_FRAMES = 36_000


class LoopSection(_Section):
    enabled: bool = _field(..., "true or false")
    fps: float = _field(..., "a number (frames per second), above 0 and at most 1000", gt=0, le=1000)
    latency_ms: float = _field(..., "a number (ms), 0 to 10000", ge=0, le=10000)
    can_delay_ms: float = _field(..., "a number (ms), 0 to 1000", ge=0, le=1000)
    duration_s: float = _field(..., "a number (s) above 0, at most 600", gt=0, le=600)
    targets_mm: list[Millimetres] = _field(..., "a list of tip-y targets (mm)", max_length=100)

    @model_validator(mode="after")
    def _frames(self):
        # every camera frame of a target's run is rendered and measured: time, not memory, is the limit
        n = self.fps * self.duration_s
        if n > MAX_LOOP_FRAMES:
            from hea_core.sizes import format_seconds
            from vision.render import frames_seconds

            raise ValueError(
                f"fps x duration_s: {n:.6g} frames a target; at most {MAX_LOOP_FRAMES} (rendering and measuring them "
                f"would take about {format_seconds(frames_seconds(n))} a target)"
            )
        return self


class CameraSection(_Section):
    calibration: str | None = _field(None, "a calibration JSON path")


class PipelineConfig(_Section):
    """The whole file: every section and key, its type, default and bounds, checked at once."""

    bench: BenchSection
    design: DesignSection
    control: ControlSection
    loop: LoopSection
    camera: CameraSection


SECTIONS = {name: f.annotation for name, f in PipelineConfig.model_fields.items()}


def default_config() -> dict:
    """A deep copy of the defaults."""
    return copy.deepcopy(DEFAULTS)


def load_config(path: str | Path | None) -> dict:
    """Read and validate a pipeline TOML file; ``None`` gives the defaults.

    Raises
    ------
    InputError
        Unreadable TOML (with its line), unknown section or key, wrong type or value: every problem of the
        file at once (:class:`hea_core.errors.ValidationError`).
    """
    cfg = default_config()
    if path is None:
        return cfg
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("configuration file not found", file=path) from None
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text (a TOML file is UTF-8; saved as UTF-16?)", file=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=path) from None
    return merge_config(cfg, raw, base_dir=path.parent, file=path)


def merge_config(cfg: dict, raw: dict, *, base_dir: Path | None = None, file=None) -> dict:
    """Validate ``raw`` (a parsed TOML mapping) merged over ``cfg``, whole (:class:`PipelineConfig`)."""
    merged = copy.deepcopy(cfg)
    problems = []
    for section, values in raw.items():
        if section not in SECTIONS:
            problems.append(Problem(f"unknown section [{section}]; expected one of {', '.join(SECTIONS)}", file=file))
        elif not isinstance(values, dict):
            problems.append(Problem(f"[{section}] must be a table", file=file))
        else:
            merged[section].update(values)
    if problems:
        raise ValidationError(problems, file=file)
    extra = {k: v for k, v in merged.items() if k not in SECTIONS}  # quick_overrides' own marks
    try:
        checked = PipelineConfig.model_validate({k: v for k, v in merged.items() if k in SECTIONS})
    except PydanticError as exc:
        raise ValidationError([_problem(e, merged, file) for e in exc.errors()], file=file) from None
    out = {**checked.model_dump(), **extra}
    if base_dir is not None:
        for section, key in PATH_KEYS:
            if section in raw and key in raw[section] and out[section][key] is not None:
                v = out[section][key]
                out[section][key] = (
                    [str(_resolve(x, base_dir)) for x in v] if isinstance(v, list) else str(_resolve(v, base_dir))
                )
    return out


def _log_cost(duration_s) -> str:
    from control.scenarios.common import log_bytes
    from hea_core.sizes import format_bytes

    return f"a log of {duration_s:g} s would need about {format_bytes(log_bytes(duration_s))}"


def _repeats_cost(repeats) -> str:
    from control.statistics.repeats import repeats_seconds
    from hea_core.sizes import format_seconds

    return f"{repeats:g} runs of 8 s would take about {format_seconds(repeats_seconds(repeats))}"


def _frames_cost(frames: float) -> str:
    from hea_core.sizes import format_seconds
    from vision.render import frames_seconds

    return f"rendering {frames:.6g} frames a target would take about {format_seconds(frames_seconds(frames))}"


#: what a size key's value above its bound would take, said in its message (the others at their defaults)
COSTS = {
    ("control", "duration_s"): _log_cost,
    ("control", "repeats"): _repeats_cost,
    ("loop", "duration_s"): lambda v: _frames_cost(v * DEFAULTS["loop"]["fps"]),
}


def _problem(err: dict, merged: dict, file) -> Problem:
    """One pydantic error as a line naming ``[section].key``, the value written and what is expected."""
    loc = [str(x) for x in err["loc"] if not isinstance(x, int)]
    section = loc[0]
    if len(loc) == 1:  # a check across keys of the section
        return Problem(f"[{section}].{err['msg'].removeprefix('Value error, ')}", file=file)
    key = loc[1]
    fields = SECTIONS[section].model_fields
    if err["type"] == "extra_forbidden":
        return Problem(f"unknown key [{section}].{key}; expected one of {', '.join(fields)}", file=file)
    value = merged[section].get(key)
    expected = fields[key].description
    why = err["msg"][0].lower() + err["msg"][1:]
    cost = COSTS.get((section, key))
    if cost is not None and err["type"] in ("less_than_equal", "less_than") and isinstance(value, (int, float)):
        expected += f" ({cost(value)})"
    return Problem(f"[{section}].{key} = {value!r}: {why}; expected {expected}", file=file)


def _resolve(p: str, base: Path) -> Path:
    q = Path(p).expanduser()
    return q if q.is_absolute() else base / q


def parse_stages(text: str | None) -> tuple[str, ...]:
    """``"design,control"`` -> ("design", "control") in pipeline order; ``None`` -> all stages."""
    if text is None:
        return STAGES
    wanted = [s.strip() for s in text.split(",") if s.strip()]
    if not wanted:
        raise InputError(f"--stages {text!r}: no stage named; expected a comma list of {', '.join(STAGES)}")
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
