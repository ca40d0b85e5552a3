"""``hea pipeline``: the main job (see :mod:`hea.pipeline`)."""

from __future__ import annotations

from hea_core.cliargs import output_folder

EPILOG = """examples:
  hea pipeline --out out/                                   everything (what `make demo` runs)
  hea pipeline --config examples/pipeline.toml --out out/   every key of the file is its default
  hea pipeline --out out/ --stages design,control           re-run two stages; the page marks stale ones
  hea pipeline --quick --out /tmp/smoke --json              a short smoke run, summary.json on stdout
Stages: bench -> materials; design -> control, loop; the report is rebuilt after every run. A stage whose
inputs were re-run after it is listed in summary.json["stale"] and flagged in out/index.html until it runs.
"""


def register(sub) -> None:
    import argparse

    p = sub.add_parser(
        "pipeline",
        help="the main job: bench data -> design -> drive -> vision loop -> report",
        description="Run the whole flow on the bundled data (or the data a config names) and "
        "write out/index.html and out/summary.json.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--config", help="pipeline TOML file (every key optional; unknown keys are an error)")
    p.add_argument("--db", help="bench database (default OUT/hea.db)")
    p.add_argument("--out", type=output_folder(), default="out", help="output folder (default: out)")
    p.add_argument(
        "--stages",
        help="comma-separated subset of bench,materials,design,control,loop,report; others are reused from OUT",
    )
    p.add_argument("--quick", action="store_true", help="reduced run (short durations, few designs) for smoke tests")
    p.add_argument("--json", action="store_true", help="print summary.json on stdout")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from pathlib import Path

    from hea.config import load_config, parse_stages, quick_overrides
    from hea.pipeline import run_pipeline
    from hea_core.output import info, print_json

    cfg = load_config(args.config)
    if args.quick:
        cfg = quick_overrides(cfg)
    stages = parse_stages(args.stages)
    summary = run_pipeline(cfg, args.out, db=args.db, stages=stages, bars=False if args.json else None)
    if args.json:
        print_json(summary)
    else:
        info(f"summary: {Path(args.out) / 'summary.json'}")
    return 0
