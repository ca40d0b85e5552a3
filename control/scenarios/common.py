"""What every scenario shares: the result type, the tick, the duration check, the actuator and its provenance."""

from __future__ import annotations

import hashlib
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from control.formats.designfile import load_actuator
from control.models.actuator import Actuator, paper_actuator
from control.plant.drive import Drive
from control.scenarios.registry import scenario_module
from hea_core import paper
from hea_core.errors import ParameterError
from hea_core.output import nan_to_none
from hea_core.sizes import beyond_machine, format_bytes

TICK_S = 1e-3
#: longest simulated time of one run: every scenario logs one row per 1 ms tick
MAX_DURATION_S = 2000.0
#: bytes a log row holds at the peak: up to 18 float64 columns, twice (each run's frame and the
#: concatenated log); tracemalloc measured 287 B a row (position, 3 runs of 2 s)
LOG_ROW_BYTES = 2 * 18 * 8


def log_bytes(duration_s: float, runs: int = 1) -> float:
    """Peak memory (bytes) of the logs of ``runs`` runs of ``duration_s``: one row per :data:`TICK_S` tick,
    :data:`LOG_ROW_BYTES` each (tested against a scenario's measured allocation within a factor 2)."""
    return float(duration_s) / TICK_S * runs * LOG_ROW_BYTES


@dataclass
class ScenarioResult:
    """A scenario's tidy log (SI or unit-suffixed columns), its figures, its provenance and ``plot(path)``."""

    name: str
    log: pd.DataFrame
    metrics: dict
    tables: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def plot(self, path):
        """Write the scenario's figure (PNG, SVG or PDF by suffix) and return the path."""
        from hea_core import plotting

        return scenario_module(self.name).plot(self, plotting, Path(path))

    def document(self) -> dict:
        """The scenario's JSON document (``hea control simulate --json``): its metrics and its tables, with a
        table's NaN (a deliberate "not applicable", e.g. no paper value for a third point) as null; a NaN
        metric is a model that produced no value and stays an error. Frame logs and per-run tables stay in
        :attr:`tables`."""
        doc = {"scenario": self.name, **self.metrics}
        for k, t in self.tables.items():
            if k not in ("frames", "runs"):
                doc[k] = nan_to_none(t.to_dict(orient="records"))
        return doc


def warm_up() -> None:
    """Compile the plant's loop before a timed run (the real-time factor measures the loop alone)."""
    Drive().run_commands(np.zeros((2, 2)), TICK_S)


def actuator_of(design) -> Actuator:
    if design is None:
        return paper_actuator()
    if isinstance(design, Actuator):
        return design
    return load_actuator(design)


def check_duration(duration_s, runs: int = 1) -> None:
    """Refuse durations whose logs (``runs`` of them kept, one row per 1 ms tick) could not be held, naming the
    size they would take (:func:`log_bytes`)."""
    if duration_s is None:
        return
    if not (math.isfinite(duration_s) and duration_s >= TICK_S):
        raise ParameterError("duration_s", duration_s, f">= {TICK_S} s (one control tick)")
    rows = duration_s / TICK_S * runs
    what = f"the log has one row per {TICK_S * 1e3:g} ms tick, so {duration_s:g} s would be {rows:.3g} rows"
    if duration_s > MAX_DURATION_S:
        raise ParameterError(
            "duration_s",
            duration_s,
            f"<= {MAX_DURATION_S:g} s per run: {what} (about {format_bytes(log_bytes(duration_s, runs))})",
        )
    beyond = beyond_machine(log_bytes(duration_s, runs))
    if beyond:
        raise ParameterError("duration_s", duration_s, f"a log this machine can hold: {what}, {beyond}")


def describe_option(v):
    if callable(v) and not isinstance(v, type):
        return f"<{type(v).__name__}>"
    if hasattr(v, "__dataclass_fields__"):
        return {"type": type(v).__name__, **asdict(v)}
    return v


def actuator_provenance(act: Actuator, design=None) -> dict:
    """What a log needs to say about the actuator it was made with: source, file hash, p(V) table."""
    out = {"source": act.source, "volume_m3": act.volume_m3.tolist(), "pressure_Pa": act.pressure_Pa.tolist()}
    if design is not None and not isinstance(design, Actuator):
        p = Path(design)
        out["design_file"] = str(p)
        out["design_sha256"] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def linearised(act: Actuator) -> Actuator:
    """The controller's actuator model: the paper's linear p = C_A V (C_A from the design's secant at
    250 kPa when a design is given, else the paper's 3.3e11)."""
    if act.source.startswith("paper"):
        return act
    v = float(act.volume(paper.CHIRP_MAX_PA))
    return paper_actuator(C_A_Pa_per_m3=paper.CHIRP_MAX_PA / v, length_m=act.length_m)
