"""Everything the pipeline can check before its first stage writes a file.

:func:`hea.config.load_config` checks the file against its schema (types, bounds, names). What needs the
library is checked here, for every stage about to run, so a bad value fails in seconds with nothing
written rather than after earlier stages replaced 18-48 files: the output folder and the store (a bench
store or no file), the bench files (every glob matches), the tensile folder, the materials (in the library,
with a modulus), the durations (what a log can hold), the camera calibration (it loads). All problems
found are reported at once.
"""

from __future__ import annotations

from pathlib import Path

from bench.store import check_store_file
from control.scenarios.common import check_duration
from elastomers.hardness import default_model
from hea.stages.bench import bench_inputs, srmd_folder
from hea_core.errors import InputError, Problem, ValidationError
from hea_core.outpath import check_output
from vision.calibration import load_calibration


def check(cfg: dict, out, db, stages) -> None:
    """Raise :class:`ValidationError` naming every problem that the stages in ``stages`` would meet."""
    problems: list[Problem] = []

    def attempt(fn, *args, where=None):
        try:
            fn(*args)
        except InputError as exc:
            problems.append(Problem(f"{where}: {exc}" if where else str(exc)))

    attempt(lambda: check_output(Path(out), folder=True), where="--out")
    if "bench" in stages or "materials" in stages:
        attempt(check_store_file, Path(db))
    if "bench" in stages:
        attempt(bench_inputs, cfg)
        attempt(srmd_folder, cfg)
    if "design" in stages:
        for m in cfg["design"]["materials"]:
            attempt(default_model, m, where=f"[design].materials {m!r}")
    if "control" in stages:
        attempt(check_duration, cfg["control"]["duration_s"], where="[control].duration_s")
    if "loop" in stages and cfg["loop"]["enabled"] and cfg["camera"]["calibration"]:
        attempt(load_calibration, cfg["camera"]["calibration"], where="[camera].calibration")
    if problems:
        raise ValidationError(problems)
