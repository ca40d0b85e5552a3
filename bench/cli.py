"""``hea bench``: ingest, list, show, export and fit bench tests (store: ``--db``, default ``hea.db``)."""

from __future__ import annotations

import argparse

from hea_core.cliargs import bounded, output_file


def register(subparsers) -> None:
    p = subparsers.add_parser("bench", help="ingest, validate, store and fit load-cell and bending tests")
    sub = p.add_subparsers(dest="bench_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda args: _help(p))

    def common(sp, json_=True):
        sp.add_argument("--db", default="hea.db", help="SQLite store (default: hea.db)")
        if json_:
            sp.add_argument("--json", action="store_true", help="print one JSON document on stdout")

    def command(name, help_, examples):
        return sub.add_parser(
            name,
            help=help_,
            description=help_[0].upper() + help_[1:] + ".",
            epilog="examples:\n" + "\n".join(f"  {e}" for e in examples),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )

    sp = command(
        "ingest", "validate bench files (.csv, .lvm, .tdms, SRMD tensile .csv) and store them", EXAMPLES["ingest"]
    )
    sp.add_argument(
        "files", nargs="+", help="data files or folders; metadata from the file header or a sidecar <stem>.yaml/.json"
    )
    common(sp)
    sp.set_defaults(func=_ingest)

    sp = command(
        "inspect",
        "channels, units, sample counts and header metadata of any CSV, LVM or TDMS file",
        EXAMPLES["inspect"],
    )
    sp.add_argument("file", help="a .csv, .lvm or .tdms file (need not be a bench test)")
    sp.add_argument(
        "--rows",
        type=bounded(int, minimum=0, maximum=1000),
        default=5,
        help="first data lines shown as written (decimal separator; default 5)",
    )
    sp.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    sp.set_defaults(func=_inspect)

    sp = command(
        "sidecar",
        "write the sidecar <stem>.yaml that maps a file's channels to bench columns (then ingest the file)",
        EXAMPLES["sidecar"],
    )
    sp.add_argument("file", help="the .lvm, .tdms or .csv file the sidecar describes")
    sp.add_argument(
        "--map",
        action="append",
        default=[],
        metavar="CHANNEL=COLUMN",
        help="a channel and its bench column (quantity_unit: pressure_kPa, force_N, tip_x_mm, angle_deg, ...; "
        "'CHANNEL=-' ignores it); repeat per channel",
    )
    sp.add_argument("--material", help="the elastomer (hea materials list)")
    sp.add_argument("--turns", type=bounded(int, minimum=0, maximum=10000, unit="turns"), help="fiber turns")
    sp.add_argument("--steps", help="the declared pressure steps START:STOP:STEP (unit: --steps-unit)")
    sp.add_argument("--steps-unit", default="kPa", help="unit of --steps (default kPa; bar, MPa, Pa, psi)")
    sp.add_argument("--test-id", help="the test's id (default: from the file name)")
    sp.add_argument("--kind", choices=["force", "bending"], help="the test's kind (default: from the columns)")
    sp.add_argument("--out", help="where to write (default <stem>.yaml beside the file)")
    sp.add_argument("--force", action="store_true", help="replace an existing sidecar")
    sp.add_argument("--json", action="store_true", help="print one JSON document on stdout")
    sp.set_defaults(func=_sidecar)

    sp = command("list", "list the stored tests", EXAMPLES["list"])
    common(sp)
    sp.add_argument("--kind", choices=["force", "bending", "tensile"], help="only tests of this kind")
    sp.set_defaults(func=_list)

    sp = command("show", "one test: metadata and per-step statistics", EXAMPLES["show"])
    sp.add_argument("test_id")
    common(sp)
    sp.set_defaults(func=_show)

    sp = command("export", "write all actuator points to CSV or Parquet", EXAMPLES["export"])
    sp.add_argument("--format", choices=["csv", "parquet"], default="csv")
    sp.add_argument("--out", type=output_file(".csv", ".parquet"), required=True, help="output file (.csv or .parquet)")
    common(sp)
    sp.set_defaults(func=_export)

    sp = command("fit", "fit the actuator model's shear modulus per material and turns", EXAMPLES["fit"])
    sp.add_argument("--material", help="only this material (one with actuator tests in the store)")
    common(sp)
    sp.set_defaults(func=_fit)


#: examples shown under each command's --help (tests/bench/test_cli.py parses every one)
EXAMPLES = {
    "ingest": [
        "hea bench ingest data/bench/ --db hea.db",
        "hea bench ingest run1.lvm run2.tdms --db hea.db --json",
    ],
    "inspect": [
        "hea bench inspect ../shared/data/labview-lvm/with_comments.lvm",
        "hea bench inspect data/bench/force_PDMS_turns.tdms --json",
    ],
    "sidecar": [
        "hea bench sidecar run1.lvm --map 'Pressure (bar)=pressure_bar' --map 'Load (N)=force_N' "
        "--material PDMS --turns 240",
        "hea bench sidecar run2.tdms --map 'Load=force_N' --map 'P=pressure_kPa' --steps 50:500:50 --json",
    ],
    "list": ["hea bench list --db hea.db", "hea bench list --db hea.db --kind force --json"],
    "show": ["hea bench show PDMS-240-force --db hea.db", "hea bench show NR-240-bending --db hea.db --json"],
    "export": [
        "hea bench export --db hea.db --out points.csv",
        "hea bench export --db hea.db --format parquet --out points.parquet",
    ],
    "fit": ["hea bench fit --db hea.db", "hea bench fit --db hea.db --material TPE --json"],
}


def _help(p: argparse.ArgumentParser) -> int:
    import sys

    p.print_help(sys.stderr)
    return 2


def _ingest(args) -> int:
    from bench.store import Store
    from bench.stored import rejection
    from hea_core.output import info, print_json

    with Store(args.db) as st:
        rep = st.ingest(args.files)
        created = st.exists
    for f in rep.files:
        line = f.path
        if f.status == "ingested":
            line += f" ({len(f.test_ids)} tests, {f.n_points} points)"
        elif f.problems:
            # a problem names its file (and row) already
            first = f.problems[0]
            line = first if first.startswith(f.path) else f"{f.path}: {first}"
        info(f"{f.status:9s} {line}")
        for w in f.warnings:
            info(f"  warning: {w}")
    if not created:
        info(f"no file stored: {args.db} was not created")
    if args.json:
        print_json(rep.to_dict())
    exc = rejection(rep)
    if exc is not None:
        raise exc
    return 0


def _list(args) -> int:
    from bench.store import Store
    from bench.stored import TEST_COLUMNS, records
    from hea_core.output import print_json

    with Store(args.db, create=False) as st:
        df = st.tests(kind=args.kind)
    if args.json:
        print_json({"db": args.db, "tests": records(df[TEST_COLUMNS])})
    else:
        print(df[TEST_COLUMNS].to_string(index=False) if len(df) else "(no tests)")
    return 0


def _show(args) -> int:
    from bench.store import Store
    from bench.stored import stored_test
    from hea_core.output import print_json

    with Store(args.db, create=False) as st:
        t = stored_test(st, args.test_id)
    if args.json:
        print_json(t.document())
        return 0
    rec, summary, steps = t.record, t.summary, t.steps
    for k in (
        "test_id",
        "kind",
        "material",
        "fiber_turns",
        "sample_id",
        "source",
        "sha256",
        "synthetic",
        "generator",
        "seed",
    ):
        print(f"{k:12s} {rec.get(k)}")
    for k, v in summary.items():
        print(f"{k:28s} {v}")
    if steps is not None:
        print(steps.to_string(index=False))
    return 0


def _export(args) -> int:
    from bench.store import Store
    from hea_core.output import info, print_json

    with Store(args.db, create=False) as st:
        out = st.export(args.out, args.format)
        n = len(st.points())
    info(f"wrote {n} points to {out}")
    if args.json:
        print_json({"out": str(out), "format": args.format, "n_points": n})
    return 0


def _fit(args) -> int:
    from bench.fit import fit_all
    from bench.store import Store
    from bench.stored import records
    from hea_core.output import print_json

    with Store(args.db, create=False) as st:
        df = fit_all(st, material=args.material)
    if args.json:
        print_json({"fits": records(df)})
    else:
        print(df.to_string(index=False) if len(df) else "(no actuator tests to fit)")
    return 0


def _inspect(args) -> int:
    from bench.fileinfo import inspect_file
    from hea_core.output import print_json

    if args.rows < 0:
        from hea_core.errors import ParameterError

        raise ParameterError("--rows", args.rows, ">= 0")
    info = inspect_file(args.file, rows=args.rows)
    if args.json:
        print_json(info.to_dict())
        return 0
    print(_inspect_text(info))
    return 0


def _inspect_text(info) -> str:
    """The inspect report as a person reads it: header, a channel table, comments, notes, bench verdict."""
    import pandas as pd

    from bench.columns import GUIDE

    lines = [f"{info.path}: {info.format.upper()}" + (f", {info.encoding} text" if info.encoding else "")]
    if info.sidecar:
        lines.append(f"sidecar: {info.sidecar}")
    if info.header:
        lines.append("header:")
        lines += [f"  {k}: {v}" for k, v in info.header.items()]
    for seg in info.segments:
        extra = {k: v for k, v in seg.items() if k not in ("Channels",)}
        if extra:
            lines.append("  " + "  ".join(f"{k}={v}" for k, v in extra.items()))
    rows = []
    for c in info.channels:
        st = c.stats()
        rows.append(
            {
                "channel": c.name,
                **({"group": c.group} if any(x.group for x in info.channels) else {}),
                "unit": c.unit or "-",
                "kind": c.kind,
                "samples": c.samples,
                "declared": "-" if c.declared_samples is None else c.declared_samples,
                "min": f"{st['min']:.6g}" if "min" in st else "-",
                "max": f"{st['max']:.6g}" if "max" in st else "-",
            }
        )
    lines.append(pd.DataFrame(rows).to_string(index=False) if rows else "(no channels)")
    if info.comments:
        vals = ", ".join(f"{k!r} x{v}" for k, v in info.comments["values"].items())
        lines.append(f"comments: {info.comments['rows_with_comment']} of {info.comments['rows']} rows: {vals}")
    lines += [f"note: {n}" for n in info.notes]
    if info.first_rows:
        lines.append("first rows as written:" if info.format != "tdms" else "first values:")
        lines += [f"  {r}" for r in info.first_rows]
    b = info.bench or {}
    if b.get("ingestible"):
        what = b.get("as") or ", ".join(f"{t['test_id']} ({t['kind']}, {t['n_points']} points)" for t in b["tests"])
        lines.append(f"as a bench test: ingestible: {what}")
        lines += [f"  warning: {w}" for w in b.get("warnings", [])]
    elif b:
        lines.append(f"as a bench test: not ingestible ({b['n_problems']} problem(s)); first: {b['problems'][0]}")
        lines.append(f"  map its channels: hea bench sidecar {info.path} --map 'CHANNEL=force_N' ... ({GUIDE})")
    return "\n".join(lines)


def _sidecar(args) -> int:
    from bench.fileinfo import inspect_file
    from bench.sidecar import parse_map, parse_steps, sidecar_doc, sidecar_text, write_sidecar
    from hea_core.output import info, print_json

    cmap = parse_map(args.map)
    steps = None if args.steps is None else parse_steps(args.steps, args.steps_unit)
    found = inspect_file(args.file, bench_check=False, rows=0)
    doc = sidecar_doc(
        found, cmap, material=args.material, fiber_turns=args.turns, steps=steps, test_id=args.test_id, kind=args.kind
    )
    out = write_sidecar(args.file, sidecar_text(found, doc), out=args.out, force=args.force)
    info(f"wrote {out}")
    checked = inspect_file(args.file, rows=0).bench if args.out is None else None
    if checked is not None:
        if checked.get("ingestible"):
            info(f"{args.file}: ingestible with it (hea bench ingest {args.file})")
        else:
            info(f"{args.file}: not ingestible yet; first problem: {checked['problems'][0]}")
    if args.json:
        print_json({"sidecar": str(out), "keys": doc, "bench": checked})
    return 0
