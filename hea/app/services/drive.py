"""The Drive page's actions: ``hea control simulate`` and the scenario options the page lets a user edit."""

from __future__ import annotations

import math
from dataclasses import dataclass

from control.scenarios.position import POSITION_DURATION_S, camera_from, switching_controller
from control.scenarios.registry import SCENARIOS
from control.scenarios.run import run_scenario
from hea.app.services.common import noop
from hea_core import paper
from hea_core.errors import InputError, ParameterError


@dataclass(frozen=True)
class Option:
    """A scenario option the Drive page lets a user edit: the keyword of :func:`run_scenario`, its label
    and unit (shown as "label (unit)"), default, kind ("float", "int", "bool", "choice") and bounds
    (``low``/``high`` inclusive, ``above``: strictly greater); ``choices`` for a choice."""

    key: str
    label: str
    unit: str = ""
    default: object = None
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    above: float | None = None
    choices: tuple = ()
    blank: str = ""  # what an empty field means, when it may be empty

    def expected(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        what = "an integer" if self.kind == "int" else "a number"
        if self.above is not None and self.high is not None:
            rng = f" > {self.above:g} and <= {self.high:g}{u}"
        elif self.above is not None:
            rng = f" > {self.above:g}{u}"
        elif self.low is not None and self.high is not None:
            rng = f" {self.low:g}..{self.high:g}{u}"
        elif self.low is not None:
            rng = f" >= {self.low:g}{u}"
        else:
            rng = u
        return what + rng + (f" (or blank: {self.blank})" if self.blank else "")


#: runs of one statistics request from the page. Measured (compiled loop, 8 s per run, paper actuator, load
#: 4 on 2 cores): the default 50 runs 0.24 s, 200 runs 0.91 s, 1000 runs 2.5 s; so the page answers in seconds
MAX_REPEATS = 1000
#: and at most this simulated time over all runs (repeats x simulated time per run), the same bound in time
MAX_REPEATS_SIMULATED_S = MAX_REPEATS * POSITION_DURATION_S
#: the default of the page's statistics: the library's minimum for findings (control.statistics.repeats)
DEFAULT_REPEATS = 50

_SWITCHING = [
    Option("schedule", "valve modulation schedule", "", "block", "choice", choices=("block", "spread", "pwm")),
    Option("duty", "commanded fraction of each 100 ms period", "fraction", 0.2, above=0.0, high=1.0),
    Option("pwm_period_ms", "PWM carrier period (pwm only)", "ms", 25.0, above=0.0, high=100.0),
    Option("threshold_mm", "switching dead band", "mm", 0.5, low=0.0, high=50.0),
    Option("noise_mm", "camera noise, Gaussian RMS at the tip", "mm", 0.1, low=0.0, high=10.0),
    Option("fps", "camera frame rate", "frames/s", 30.0, above=0.0, high=1000.0),
    Option("latency_ms", "image processing latency", "ms", 40.0, low=0.0, high=1000.0),
]

#: options of each scenario that the page lets a user edit
SCENARIO_OPTIONS: dict[str, list[Option]] = {
    "chirp": [
        Option("tol_kPa", "controller tolerance", "kPa", 10.0, above=0.0),
        Option("ideal_valves", "ideal valves (no armature delay)", "", False, "bool"),
        Option("controller_model", "controller's actuator model", "", "linear", "choice", choices=("linear", "design")),
    ],
    "chirp-mismatch": [],
    "position": [
        Option(
            "repeats",
            "runs over random targets and seeds",
            "",
            DEFAULT_REPEATS,
            "int",
            low=1,
            high=MAX_REPEATS,
            blank="the two fixed targets, one run each",
        ),
        Option("seed", "seed of the targets and the camera noise", "", 0, "int", low=0),
        *_SWITCHING,
        Option("payload_kg", "tip payload", "kg", 0.0, low=0.0),
    ],
    "loaded": [*_SWITCHING, Option("payload_kg", "tip payload", "kg", paper.LOADED_PAYLOAD_KG, low=0.0)],
    "hysteresis": [Option("hold_s", "hold per pressure level", "s", None, above=0.0, blank="duration / levels")],
    "cascade": [
        Option("kp_Pa_per_mm", "PI proportional gain", "Pa/mm", 500.0, low=0.0),
        Option("ki_Pa_per_mm_s", "PI integral gain", "Pa/(mm s)", 2500.0, low=0.0),
    ],
    "fusion": [Option("noise_mm", "camera noise (1 sigma)", "mm", 0.2, low=0.0)],
}


#: the library's parameter names -> the page's fields
_PAGE_NAMES = {
    "pwm_period_s": "pwm_period_ms",
    "threshold_m": "threshold_mm",
    "latency_s": "latency_ms",
    "noise_m": "noise_mm",
}


def _option_value(opt: Option, v):
    """A field's value as the option's type, inside its bounds (ParameterError naming the option)."""
    if opt.kind == "bool":
        return bool(v)
    if opt.kind == "choice":
        if str(v) not in opt.choices:
            raise ParameterError(opt.key, v, "one of " + ", ".join(opt.choices))
        return str(v)
    text = v.strip() if isinstance(v, str) else v
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise ParameterError(opt.key, v, opt.expected()) from None
    if not math.isfinite(x):
        raise ParameterError(opt.key, v, opt.expected())
    if opt.kind == "int":
        if x != int(x):
            raise ParameterError(opt.key, v, opt.expected())
        x = int(x)
    if (
        (opt.low is not None and x < opt.low)
        or (opt.high is not None and x > opt.high)
        or (opt.above is not None and not x > opt.above)
    ):
        raise ParameterError(opt.key, v, opt.expected())
    return x


def scenario_options(name: str, values: dict, duration_s=None) -> dict:
    """Keyword options of :func:`control.scenarios.run.run_scenario` from the page's fields (unit-named).

    Values are checked against each option's bounds, then the switching controller and the camera are
    built by the library (:func:`control.scenarios.position.switching_controller`, :func:`camera_from`) so that a
    schedule the valves cannot follow is refused here, before a run; options equal to the library's
    defaults are left out (the document then equals the CLI's without them). ``repeats`` times the
    simulated time per run is bounded by :data:`MAX_REPEATS_SIMULATED_S`.
    """
    if name not in SCENARIOS:
        raise InputError(f"unknown scenario {name!r}; expected one of {', '.join(SCENARIOS)}", column="scenario")
    out, given = {}, {}
    for opt in SCENARIO_OPTIONS[name]:
        v = values.get(opt.key, opt.default)
        if v is None or (isinstance(v, str) and not v.strip()):
            if opt.blank or opt.default is None:
                continue
            raise ParameterError(opt.key, v, opt.expected())
        v = _option_value(opt, v)
        given[opt.key] = v
        if v != opt.default or opt.key == "repeats":
            out[opt.key] = v
    if name in ("position", "loaded"):
        g = {o.key: given.get(o.key, o.default) for o in _SWITCHING}
        try:
            switching_controller(g["threshold_mm"], g["schedule"], g["duty"], pwm_period_ms=g["pwm_period_ms"])
            camera_from(g["noise_mm"], g["fps"], g["latency_ms"])
        except ParameterError as exc:
            # the library speaks SI; name the page's field and the value typed there
            key = _PAGE_NAMES.get(exc.name, exc.name)
            raise ParameterError(key, g.get(key, exc.value), exc.expected) from None
    if "repeats" in out:
        per_run = _seconds(duration_s) or POSITION_DURATION_S
        total = out["repeats"] * per_run
        if total > MAX_REPEATS_SIMULATED_S:
            raise ParameterError(
                "repeats",
                out["repeats"],
                f"repeats x simulated time per run <= {MAX_REPEATS_SIMULATED_S:g} s on this page "
                f"({out['repeats']} x {per_run:g} s = {total:g} s; the CLI has no such bound: "
                f"hea control simulate --scenario position --repeats N)",
            )
    return out


def _seconds(duration_s):
    if duration_s in ("", None):
        return None
    try:
        x = float(duration_s)
    except (TypeError, ValueError):
        raise ParameterError("duration_s", duration_s, "a number of seconds") from None
    if not math.isfinite(x):
        raise ParameterError("duration_s", duration_s, "a finite number of seconds")
    return x


def simulate(name: str, design=None, duration_s=None, options=None, progress=noop) -> tuple[dict, object]:
    """``hea control simulate --scenario NAME [--design F] [--duration-s D] --json``: (document, result).

    ``options`` are the scenario's keyword options (:data:`SCENARIO_OPTIONS`), beyond the CLI's; without
    them the document equals the CLI's (timings ``sim_wall_s``/``realtime_factor`` aside, which vary).
    """
    duration_s = _seconds(duration_s)
    options = options or {}
    reps = options.get("repeats")
    progress(None, f"simulating {name}" + (f": {reps} runs" if reps else ""))
    res = run_scenario(name, design=design, duration_s=duration_s, **options)
    return res.document(), res
