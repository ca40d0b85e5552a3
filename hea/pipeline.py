"""The main job: bench data -> material comparison -> design sweep and choice -> drive simulation ->
closed loop with vision in the loop -> one self-contained report.

:func:`run_pipeline` runs the stages of :mod:`hea.stages` in order, shows progress per stage on stderr,
collects each stage's headline figures into ``out/summary.json`` and its figures and tables into
``out/index.html``. A stage run alone (``stages=("control",)``) reuses what earlier runs left in ``out/``
(e.g. ``out/design/design.json``) and otherwise falls back to the bundled reference files.

Partial runs stay honest: each stage's record in ``summary.json["stages"]`` holds a token of its output
(the sha256 of ``design.json`` for the design stage, a unique run token for the others) and the tokens of
the stages it read (:data:`hea.stages.DEPENDS_ON`). A stage whose inputs changed since it ran is listed in
``summary.json["stale"]`` with the reason, and its section of the page says so, until it is run again.
The page is rebuilt after every run.

Nothing half done: the configuration is checked whole before any stage (:func:`hea.config.load_config`,
:func:`hea.preflight.check`), and while the stages run ``summary.json["in_progress"]`` names the run (start,
pid, stages, those done) and the page says "run in progress" above everything, until the run finishes.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

from hea import __version__, preflight
from hea.config import STAGES
from hea.context import Context, write_json
from hea.report import write_report
from hea.stages import DEPENDS_ON, STAGE_MODULES
from hea_core.outpath import os_errors


def _stderr(msg: str) -> None:
    from tqdm import tqdm

    tqdm.write(msg, file=sys.stderr)  # above any progress bar on the terminal, not through it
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
    bars: bool | None = None,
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
    bars : bool, optional
        Progress bars of the long stages on stderr: False never (``--json``), None on a terminal or with
        ``HEA_PROGRESS=1`` (:mod:`hea_core.progress`), True always.
    """
    out = Path(out)
    db = Path(db) if db else out / "hea.db"
    # every check that needs no stage's work, before the first file is written
    preflight.check(cfg, out, db, stages)
    with os_errors(out):
        out.mkdir(parents=True, exist_ok=True)
    ctx = Context(cfg=cfg, out=out, db=db, progress=progress, bars=bars)
    previous = out / "summary.json"
    if previous.exists() and set(stages) != set(STAGES):
        # stages run alone keep the other stages' figures from the earlier run
        try:
            ctx.summary = json.loads(previous.read_text())
        except (OSError, json.JSONDecodeError):
            ctx.summary = {}
    records = ctx.summary.setdefault("stages", {})
    t_all = time.perf_counter()
    todo = [s for s in stages if s != "report"]
    # until the last stage finishes, summary.json and the page say a run is under way, and which of its
    # stages are done: a killed run leaves that mark, never a summary claiming a complete run
    ctx.summary.pop("run", None)
    ctx.summary["in_progress"] = {
        "started": time.strftime("%Y-%m-%d %H:%M:%S"),
        "pid": os.getpid(),
        "stages": todo,
        "done": [],
    }
    if todo:
        write_json(out / "summary.json", ctx.summary)
        write_report(ctx)
    for i, name in enumerate(todo, 1):
        progress(f"[{i}/{len(todo)}] {name}: running")
        t0 = time.perf_counter()
        inputs = {d: records.get(d, {}).get("output") for d in DEPENDS_ON[name]}
        fn = STAGE_MODULES[name].run
        fn(ctx)
        dt = time.perf_counter() - t0
        records[name] = {
            "wall_s": round(dt, 3),
            "finished": time.strftime("%Y-%m-%d %H:%M:%S"),
            "output": _output_token(ctx, name),
            "inputs": inputs,
            **({"design_used": _design_label(ctx)} if "design" in DEPENDS_ON[name] else {}),
        }
        ctx.summary["in_progress"]["done"].append(name)
        write_json(out / "summary.json", ctx.summary)
        progress(f"[{i}/{len(todo)}] {name}: done in {dt:.1f} s")
    del ctx.summary["in_progress"]
    ctx.summary["stale"] = stale_stages(records, _design_label(ctx) if "design" in records else None)
    for name, why in ctx.summary["stale"].items():
        progress(f"{name}: STALE ({why})")
    ctx.summary["run"] = {
        "config": cfg,
        "software": software_versions(),
        "stages_run": list(stages),
        "total_wall_s": round(time.perf_counter() - t_all, 3),
    }
    write_json(out / "summary.json", ctx.summary)
    if "report" in stages or todo:  # the page is rebuilt after every run, so it never lags summary.json
        path = write_report(ctx)
        progress(f"report: {path}")
    return ctx.summary


def _output_token(ctx, name: str) -> str:
    """What a stage's dependants record having read: the design file's sha256 (an identical re-run keeps
    them current), else a token unique to this run (they are stale until run again)."""
    if name == "design":
        p = ctx.out / "design" / "design.json"
        if p.exists():
            return "sha256:" + hashlib.sha256(p.read_bytes()).hexdigest()
    return f"run:{time.time_ns()}"


def _design_label(ctx) -> str | None:
    """ "PDMS, 40 turns (design/design.json)": the design the stages read now."""
    from hea.stages.design import design_file

    p = design_file(ctx)
    try:
        d = json.loads(p.read_text())["design"]
        where = p.relative_to(ctx.out) if p.is_relative_to(ctx.out) else p.name
        return f"{d['material']}, {int(d['fiber_turns'])} turns ({where})"
    except (OSError, KeyError, TypeError, ValueError):
        return None


def stale_stages(records: dict, design_now: str | None = None) -> dict[str, str]:
    """Stages whose inputs changed since they ran: ``{stage: reason}`` (see :data:`hea.stages.DEPENDS_ON`).

    ``records`` is ``summary.json["stages"]``; a stage is stale when a stage it depends on has run since
    (its output token differs from the one recorded) or is stale itself.
    """
    stale: dict[str, str] = {}
    for s in STAGES:
        rec = records.get(s)
        if s == "report" or rec is None:
            continue
        for d in DEPENDS_ON[s]:
            if d in stale:
                stale[s] = f"it depends on {d}, which is stale"
                break
            drec = records.get(d)
            if drec is not None and rec.get("inputs", {}).get(d) != drec.get("output"):
                why = (
                    f"{d} was re-run ({drec.get('finished', 'later')}) after {s} ran ({rec.get('finished', 'earlier')})"
                )
                used = rec.get("design_used")
                if d == "design" and used and design_now and used != design_now:
                    why += f"; {s} describes {used}, the design is now {design_now}"
                stale[s] = why + f"; run `hea pipeline --stages {s}` to refresh it"
                break
    return stale
