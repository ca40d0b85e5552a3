"""``hea control``: simulate the paper's scenarios and identify valve flow factors from a log.

    hea control simulate --scenario chirp|chirp-mismatch|position|loaded|hysteresis|cascade|fusion
                         [--design design.json] [--duration-s S] [--json] [--plot out.png] [--out log.csv]
    hea control identify LOG.csv [--phase NAME] [--kv-hp KV] [--kv-lp KV] [--design design.json] [--json]

The JSON document carries the scenario's figures (``rms_error_kPa``, ``max_error_kPa``, ``valve_switches``,
``final_error_mm``, ...), ``sim_wall_s`` and ``realtime_factor`` (simulated seconds per wall second of the
simulation loop), and ``actuator`` (which actuator model was used).
"""

from __future__ import annotations

import math

SCENARIOS = ("chirp", "chirp-mismatch", "position", "loaded", "hysteresis", "cascade", "fusion")


def register(subparsers) -> None:
    p = subparsers.add_parser("control", help="digital hydraulic drive simulation and the paper's controllers")
    sub = p.add_subparsers(dest="control_command", metavar="SUBCOMMAND")
    s = sub.add_parser("simulate", help="run one of the paper's experiments in simulation")
    s.add_argument("--scenario", required=True, choices=SCENARIOS)
    s.add_argument("--design", help="design.json (schema hea-design/1); default the paper's linear C_A")
    s.add_argument("--duration-s", type=float, dest="duration_s", help="simulated time per run (s)")
    s.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    s.add_argument("--plot", help="write the scenario's figure (PNG or SVG)")
    s.add_argument("--out", help="write the tidy log as CSV")
    s.set_defaults(func=_simulate)
    i = sub.add_parser("identify", help="least-squares Kv_HP / Kv_LP from a logged pressure response")
    i.add_argument("log", help="CSV with time_s, u_hp, u_lp, pressure_kPa, supply_kPa")
    i.add_argument("--phase", help="use only rows whose 'phase' column equals this (default: the first phase)")
    i.add_argument("--kv-hp", type=float, dest="kv_hp", help="presumed HP flow factor, m^3/(s sqrt(Pa))")
    i.add_argument("--kv-lp", type=float, dest="kv_lp", help="presumed LP flow factor, m^3/(s sqrt(Pa))")
    i.add_argument("--design", help="design.json for the actuator's p(V); default the paper's linear C_A")
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=_identify)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _clean(obj):
    """NaN -> None (deliberate "not applicable" in tables), recursively."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _write_csv_atomic(df, path) -> None:
    from hea_core.atomic import atomic_path

    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)


def _simulate(args) -> int:
    from control.experiments import run_scenario
    from hea_core.output import info, print_json

    res = run_scenario(args.scenario, design=args.design, duration_s=args.duration_s)
    doc = {"scenario": res.name, **res.metrics}
    for k, t in res.tables.items():
        if k != "frames":
            # NaN in a table is a deliberate "not applicable" (no paper value for a third point); a NaN
            # metric is a model that produced no value and must not be printed as null
            doc[k] = _clean(t.to_dict(orient="records"))
    if args.out:
        _write_csv_atomic(res.log, args.out)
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
    from control.designfile import load_actuator
    from control.identify import identify_kv, read_log
    from control.params import KV_PAPER, DriveParams
    from hea_core.errors import InputError
    from hea_core.output import info, print_json

    df = read_log(args.log)
    phase = None
    if "phase" in df.columns:
        phase = args.phase or str(df["phase"].iloc[0])
        df = df[df["phase"].astype(str) == phase].reset_index(drop=True)
        if df.empty:
            raise InputError(f"no rows with phase {phase!r}", file=args.log, column="phase")
        info(f"using rows of phase {phase!r}")
    elif args.phase:
        raise InputError("the log has no 'phase' column", file=args.log, column="phase")
    act = load_actuator(args.design) if args.design else None
    # 0 is a bad value to report, not a request for the default
    kv0 = (KV_PAPER if args.kv_hp is None else args.kv_hp, KV_PAPER if args.kv_lp is None else args.kv_lp)
    res = identify_kv(df, DriveParams(), actuator=act, kv0=kv0, file=args.log)
    doc = {"log": str(args.log), "phase": phase, "kv_hp_presumed": kv0[0], "kv_lp_presumed": kv0[1], **res.to_dict()}
    if args.json:
        print_json(_clean(doc))
    else:
        for k, v in doc.items():
            info(f"{k}: {v}")
    return 0
