"""The main job: bench data -> material comparison -> design sweep and choice -> drive simulation ->
closed loop with vision in the loop -> one self-contained report.

:func:`run_pipeline` runs the stages of :mod:`hea.stages` in order, shows progress per stage on stderr,
collects each stage's headline figures into ``out/summary.json`` and its figures and tables into
``out/index.html``. A stage run alone (``stages=("control",)``) reuses what earlier runs left in ``out/``
(e.g. ``out/design/design.json``) and otherwise falls back to the bundled reference files.
"""

from __future__ import annotations

import json
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from hea import __version__
from hea.config import STAGES
from hea.context import Context, write_json
from hea.report import write_report
from hea.stages import STAGE_MODULES


def _stderr(msg: str) -> None:
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()


def software_versions() -> dict[str, str]:
    """Versions of Python, the toolkit and its main libraries, and the git commit when known."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "hea-toolkit": __version__, "platform": platform.platform()}
    for dist in (
        "numpy",
        "scipy",
        "pandas",
        "matplotlib",
        "trimesh",
        "opencv-python-headless",
        "numba",
        "pyarrow",
        "nptdms",
        "lvm-read",
    ):
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = "not installed"
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parent,
            timeout=5,
        )
        if rev.returncode == 0:
            out["git_commit"] = rev.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def run_pipeline(
    cfg: dict,
    out: str | Path,
    db: str | Path | None = None,
    stages: tuple[str, ...] = STAGES,
    progress: Callable[[str], None] = _stderr,
) -> dict:
    """Run ``stages`` and write ``out/summary.json`` and ``out/index.html``; returns the summary.

    Parameters
    ----------
    cfg : dict
        A validated configuration (:func:`hea.config.load_config`).
    out : path
        Output folder (created).
    db : path, optional
        Bench database; default ``out/hea.db``.
    stages : tuple of str
        Stages to run, in pipeline order.
    progress : callable
        Receives one status line per event (stderr by default).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(cfg=cfg, out=out, db=Path(db) if db else out / "hea.db", progress=progress)
    previous = out / "summary.json"
    if previous.exists() and set(stages) != set(STAGES):
        # stages run alone keep the other stages' figures from the earlier run
        try:
            ctx.summary = json.loads(previous.read_text())
        except (OSError, json.JSONDecodeError):
            ctx.summary = {}
    ctx.summary.setdefault("stages", {})
    t_all = time.perf_counter()
    todo = [s for s in stages if s != "report"]
    for i, name in enumerate(todo, 1):
        progress(f"[{i}/{len(todo)}] {name}: running")
        t0 = time.perf_counter()
        fn = STAGE_MODULES[name].run
        fn(ctx)
        dt = time.perf_counter() - t0
        ctx.summary["stages"][name] = {"wall_s": round(dt, 3)}
        progress(f"[{i}/{len(todo)}] {name}: done in {dt:.1f} s")
    ctx.summary["run"] = {
        "config": cfg,
        "software": software_versions(),
        "stages_run": list(stages),
        "total_wall_s": round(time.perf_counter() - t_all, 3),
    }
    write_json(out / "summary.json", ctx.summary)
    if "report" in stages:
        path = write_report(ctx)
        progress(f"report: {path}")
    return ctx.summary
