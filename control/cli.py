"""``hea control``: simulate the paper's scenarios, identify valve flow factors from a log, run a Monte Carlo.

    hea control simulate --scenario chirp|chirp-mismatch|position|loaded|hysteresis|cascade|fusion
                         [--design design.json] [--duration-s S] [--json] [--plot out.png] [--out log.csv]
                         [--repeats N] [--seed N] [--schedule block|spread|pwm] [--duty F] [--dead-band-mm D]
                         [--noise-mm S] [--fps F] [--latency-ms L]
    hea control identify LOG.csv [--phase NAME] [--kv-hp KV] [--kv-lp KV] [--design design.json | --c-a C]
                         [--json]
    hea control batch --variants N [--duration-s S] [--seed N] [--dask local|tcp://host:port] [--json]

The JSON document carries the scenario's figures (``rms_error_kPa``, ``max_error_kPa``, ``valve_switches``,
``final_error_mm``, with ``--repeats`` ``final_error_mm_p50``, ``final_error_mm_p95``,
``settled_fraction``, ...), ``sim_wall_s`` and ``realtime_factor`` (simulated seconds per wall second of the
simulation loop), and ``actuator`` (which actuator model was used).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from control.scenarios.registry import POSITION_SCENARIOS, SCENARIOS
from hea_core.cliargs import bounded, output_file
from hea_core.output import nan_to_none

PLOT_FORMATS = (".png", ".svg", ".pdf")

SIMULATE_EPILOG = """examples:
  hea control simulate --scenario chirp --json
  hea control simulate --scenario chirp --design design.json --controller-model design --tol-kPa 5 --ideal-valves
  hea control simulate --scenario chirp-mismatch --design design.json --out log.csv --plot chirp.png
  hea control simulate --scenario position --repeats 50 --json
  hea control simulate --scenario position --schedule spread --dead-band-mm 0.3 --noise-mm 0.2 --repeats 50
"""
IDENTIFY_EPILOG = """examples:
  hea control simulate --scenario chirp-mismatch --out log.csv
  hea control identify log.csv --json
  hea control identify measured.csv --c-a 3.3e11 --kv-hp 1.12e-8 --kv-lp 1.12e-8 --json

A log written by 'simulate --out' carries its provenance (design, parameters, seeds): identification then
uses the actuator p(V) the log was made with, and warns when told to use another (--design, --c-a).
"""
BATCH_EPILOG = """examples:
  hea control batch --variants 1000 --json
  hea control batch --variants 10000 --duration-s 10 --dask local --json
  hea control batch --variants 10000 --dask tcp://scheduler:8786 --out variants.csv
"""


def _repeats_seconds(repeats):
    from control.statistics.repeats import repeats_seconds

    return repeats_seconds(repeats)


def _variants_seconds(n):
    from control.plant.batch import batch_seconds

    return batch_seconds(n, 10.0)


def _workers_bytes(n):
    from control.plant.batch import workers_bytes

    return workers_bytes(n)


def _variant_seconds(duration_s):
    from control.plant.batch import batch_seconds

    return batch_seconds(1, duration_s)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "control",
        help="digital hydraulic drive simulation and the paper's controllers",
        description="Simulate the digital hydraulic drive and the paper's controllers, identify flow factors.",
    )
    sub = p.add_subparsers(dest="control_command", metavar="SUBCOMMAND")
    fmt = argparse.RawDescriptionHelpFormatter
    s = sub.add_parser(
        "simulate", help="run one of the paper's experiments in simulation", epilog=SIMULATE_EPILOG, formatter_class=fmt
    )
    s.add_argument("--scenario", required=True, choices=SCENARIOS)
    s.add_argument("--design", help="design.json (schema hea-design/2 or /1); default the paper's linear C_A")
    s.add_argument("--duration-s", type=bounded(unit="s"), dest="duration_s", help="simulated time per run (s)")
    s.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    s.add_argument("--plot", type=output_file(*PLOT_FORMATS), help="write the scenario's figure (.png, .svg or .pdf)")
    s.add_argument(
        "--out", type=output_file(".csv"), help="write the tidy log as CSV with its provenance header (.csv)"
    )
    g = s.add_argument_group("position control (position, loaded)")
    g.add_argument(
        "--repeats",
        type=bounded(int, minimum=1, maximum=10000, seconds=_repeats_seconds, what="{v:g} runs of 8 s"),
        help="runs over random targets and seeds (statistics; position only)",
    )
    g.add_argument(
        "--seed",
        type=bounded(int, minimum=0, maximum=2**32 - 1),
        default=0,
        help="seed of the targets and the camera noise (default 0)",
    )
    g.add_argument("--schedule", choices=("block", "spread", "pwm"), help="valve modulation schedule (default block)")
    g.add_argument(
        "--duty", type=bounded(above=0, maximum=1), help="commanded fraction of each 100 ms period (default 0.2)"
    )
    g.add_argument(
        "--dead-band-mm",
        type=bounded(minimum=0, maximum=100, unit="mm"),
        dest="dead_band_mm",
        help="switching dead band (default 0.5)",
    )
    g.add_argument(
        "--noise-mm",
        type=bounded(minimum=0, maximum=100, unit="mm"),
        dest="noise_mm",
        help="camera noise, RMS at the tip (default 0.1)",
    )
    g.add_argument("--fps", type=bounded(above=0, maximum=1000, unit="frames/s"), help="camera frame rate (default 30)")
    g.add_argument(
        "--latency-ms",
        type=bounded(minimum=0, maximum=10000, unit="ms"),
        dest="latency_ms",
        help="image processing latency (default 40)",
    )
    g.add_argument(
        "--targets-mm", dest="targets_mm", help="fixed tip-y targets, one run each, e.g. 30,60 (default: 100, 200 kPa)"
    )
    g.add_argument(
        "--target-range-kPa",
        dest="target_range_kPa",
        help="with --repeats: target pressures drawn uniformly from LOW,HIGH (default 100,250)",
    )
    c = s.add_argument_group("model-based pressure control (chirp)")
    c.add_argument(
        "--tol-kPa",
        type=bounded(above=0, maximum=1000, unit="kPa"),
        dest="tol_kPa",
        help="controller's error tolerance (kPa, default the paper's 10)",
    )
    c.add_argument(
        "--ideal-valves", action="store_true", dest="ideal_valves", help="valves without armature delay and movement"
    )
    c.add_argument(
        "--controller-model",
        choices=("linear", "design"),
        dest="controller_model",
        help="the controller's actuator p(V): linear (the paper's p = C_A V; default) or the design's own",
    )
    s.set_defaults(func=_simulate)
    i = sub.add_parser(
        "identify",
        help="least-squares Kv_HP / Kv_LP from a logged pressure response",
        epilog=IDENTIFY_EPILOG,
        formatter_class=fmt,
    )
    i.add_argument("log", help="CSV with time_s, u_hp, u_lp and the actuator and supply pressures (kPa)")
    i.add_argument("--phase", help="use only rows whose 'phase' column equals this (default: the first phase)")
    i.add_argument(
        "--kv-hp", type=bounded(above=0, maximum=1e-5), dest="kv_hp", help="presumed HP flow factor, m^3/(s sqrt(Pa))"
    )
    i.add_argument(
        "--kv-lp", type=bounded(above=0, maximum=1e-5), dest="kv_lp", help="presumed LP flow factor, m^3/(s sqrt(Pa))"
    )
    m = i.add_mutually_exclusive_group()
    m.add_argument("--design", help="design.json for the actuator's p(V) (default: the log's provenance)")
    m.add_argument(
        "--c-a",
        type=bounded(above=0, maximum=1e15, unit="Pa/m^3"),
        dest="c_a",
        help="identify with a linear actuator p = C_A V (Pa/m^3)",
    )
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=_identify)
    b = sub.add_parser(
        "batch",
        help="Monte Carlo of the model-based controller over plant variants (serial or Dask)",
        epilog=BATCH_EPILOG,
        formatter_class=fmt,
    )
    b.add_argument(
        "--variants",
        type=bounded(int, minimum=1, maximum=1_000_000, seconds=_variants_seconds, what="{v:g} variants of 10 s"),
        required=True,
        help="number of plant variants",
    )
    b.add_argument(
        "--duration-s",
        type=bounded(above=0, maximum=2000, unit="s", seconds=_variant_seconds, what="each variant of {v:g} s"),
        dest="duration_s",
        default=10.0,
        help="chirp per variant (s)",
    )
    b.add_argument("--seed", type=bounded(int, minimum=0, maximum=2**32 - 1), default=0)
    b.add_argument("--dask", help="'local' for a LocalCluster on this machine, or a scheduler address tcp://host:port")
    b.add_argument(
        "--workers",
        type=bounded(int, minimum=1, maximum=256, memory=_workers_bytes, what="{v:g} worker processes"),
        help="worker processes of --dask local (default: 2 or the cores)",
    )
    b.add_argument("--out", type=output_file(".csv"), help="write one row per variant as CSV")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=_batch)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _check_suffix(path, allowed, option):
    from hea_core.errors import ParameterError

    if path is not None and Path(path).suffix.lower() not in allowed:
        raise ParameterError(option, path, f"a file ending in {', '.join(allowed)}")


def _numbers(text, name, scale, n=None):
    """``"30,60"`` -> [0.03, 0.06] with ``scale``; None stays None."""
    from hea_core.errors import ParameterError

    if text is None:
        return None
    try:
        vals = [float(v) * scale for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(name, text, "comma-separated numbers") from None
    if not vals or (n is not None and len(vals) != n) or not all(math.isfinite(v) for v in vals):
        raise ParameterError(name, text, f"{n or 'one or more'} comma-separated finite numbers")
    return vals


def _position_options(args) -> dict:
    from hea_core.errors import ParameterError

    given = {
        "repeats": args.repeats,
        "schedule": args.schedule,
        "duty": args.duty,
        "threshold_mm": args.dead_band_mm,
        "noise_mm": args.noise_mm,
        "fps": args.fps,
        "latency_ms": args.latency_ms,
        "targets": _numbers(args.targets_mm, "targets_mm", 1e-3),
        "target_range_kPa": _numbers(args.target_range_kPa, "target_range_kPa", 1.0, n=2),
    }
    given = {k: v for k, v in given.items() if v is not None}
    if args.scenario not in POSITION_SCENARIOS:
        if given:
            flag = {"threshold_mm": "dead-band-mm", "targets": "targets-mm", "target_range_kPa": "target-range-kPa"}
            names = ", ".join("--" + flag.get(k, k.replace("_", "-")) for k in given)
            raise ParameterError("scenario", args.scenario, f"position or loaded for {names}")
        return {}
    if args.repeats is not None and args.scenario != "position":
        raise ParameterError("repeats", args.repeats, "used with --scenario position only")
    if args.repeats is not None and args.repeats < 1:
        raise ParameterError("repeats", args.repeats, ">= 1")
    if "targets" in given and args.repeats is not None:
        raise ParameterError("targets_mm", args.targets_mm, "fixed targets without --repeats (repeats draw their own)")
    if "target_range_kPa" in given and args.repeats is None:
        raise ParameterError("target_range_kPa", args.target_range_kPa, "used with --repeats")
    given["seed"] = args.seed
    return given


#: the chirp's controller options: dest -> flag
CHIRP_FLAGS = {"tol_kPa": "--tol-kPa", "ideal_valves": "--ideal-valves", "controller_model": "--controller-model"}


def _chirp_options(args) -> dict:
    """The chirp controller's options given (the Drive page's three fields for the chirp)."""
    from hea_core.errors import ParameterError

    given = {k: getattr(args, k) for k in CHIRP_FLAGS if getattr(args, k) not in (None, False)}
    if given and args.scenario != "chirp":
        raise ParameterError("scenario", args.scenario, f"chirp for {', '.join(CHIRP_FLAGS[k] for k in given)}")
    if "tol_kPa" in given and not (math.isfinite(given["tol_kPa"]) and given["tol_kPa"] > 0):
        raise ParameterError("--tol-kPa", given["tol_kPa"], "> 0 kPa")
    return given


def _simulate(args) -> int:
    from control.formats.logfile import write_log
    from control.scenarios.common import check_duration
    from control.scenarios.run import run_scenario
    from hea_core.output import info, print_json

    # refuse bad options before minutes of simulation
    _check_suffix(args.plot, PLOT_FORMATS, "plot")
    _check_suffix(args.out, (".csv",), "out")
    options = {**_position_options(args), **_chirp_options(args)}
    from control.statistics.repeats import KEEP_LOGS

    check_duration(args.duration_s, min(options.get("repeats") or 1, KEEP_LOGS))
    res = run_scenario(args.scenario, design=args.design, duration_s=args.duration_s, **options)
    doc = res.document()
    if args.out:
        prov = {**res.provenance, "generator": "hea control simulate (control.scenarios.run.run_scenario)"}
        write_log(args.out, res.log, prov)
        doc["log"] = str(args.out)
    if args.plot:
        res.plot(args.plot)
        doc["plot"] = str(args.plot)
    if args.json:
        print_json(doc)
    else:
        for k, v in doc.items():
            if not isinstance(v, (list, dict)):
                info(f"{k}: {v}")
            else:
                info(f"{k}: {v if len(str(v)) < 200 else str(v)[:200] + ' ...'}")
    return 0


def _identify(args) -> int:
    from control.identify.from_log import identify_log
    from hea_core.output import info, print_json

    doc = identify_log(args.log, phase=args.phase, kv_hp=args.kv_hp, kv_lp=args.kv_lp, design=args.design, c_a=args.c_a)
    for w in doc["warnings"]:
        info(f"warning: {w}")
    if args.json:
        print_json(nan_to_none(doc))
    else:
        for k, v in doc.items():
            if k != "warnings":
                info(f"{k}: {v}")
    return 0


def _batch(args) -> int:
    from control.plant.batch import monte_carlo
    from hea_core.atomic import write_table
    from hea_core.output import info, print_json

    _check_suffix(args.out, (".csv",), "out")
    df, summ = monte_carlo(
        args.variants, args.duration_s, seed=args.seed, executor=args.dask or "serial", workers=args.workers
    )
    if args.out:
        write_table(df, args.out)
        summ["out"] = str(args.out)
    if args.json:
        print_json(summ)
    else:
        for k, v in summ.items():
            info(f"{k}: {v}")
    return 0
