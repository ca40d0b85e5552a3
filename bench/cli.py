"""``hea bench``: ingest, list, show, export and fit bench tests (store: ``--db``, default ``hea.db``)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser("bench", help="ingest, validate, store and fit load-cell and bending tests")
    sub = p.add_subparsers(dest="bench_command", metavar="SUBCOMMAND")
    p.set_defaults(func=lambda args: _help(p))

    def common(sp, json_=True):
        sp.add_argument("--db", default="hea.db", help="SQLite store (default: hea.db)")
        if json_:
            sp.add_argument("--json", action="store_true", help="print one JSON document on stdout")

    sp = sub.add_parser("ingest", help="validate bench files (.csv, .lvm, .tdms, SRMD tensile .csv) and store them")
    sp.add_argument("files", nargs="+", help="data files; metadata from the file header or a sidecar <stem>.yaml/.json")
    common(sp)
    sp.set_defaults(func=_ingest)

    sp = sub.add_parser("list", help="list the stored tests")
    common(sp)
    sp.add_argument("--kind", choices=["force", "bending", "tensile"], help="only tests of this kind")
    sp.set_defaults(func=_list)

    sp = sub.add_parser("show", help="one test: metadata and per-step statistics")
    sp.add_argument("test_id")
    common(sp)
    sp.set_defaults(func=_show)

    sp = sub.add_parser("export", help="write all actuator points to CSV or Parquet")
    sp.add_argument("--format", choices=["csv", "parquet"], default="csv")
    sp.add_argument("--out", required=True, help="output file")
    common(sp)
    sp.set_defaults(func=_export)

    sp = sub.add_parser("fit", help="fit the actuator model's shear modulus per material and turns")
    sp.add_argument("--material", help="only this material")
    common(sp)
    sp.set_defaults(func=_fit)


def _help(p: argparse.ArgumentParser) -> int:
    import sys

    p.print_help(sys.stderr)
    return 2


def _ingest(args) -> int:
    from bench.store import Store
    from hea_core.errors import InputError
    from hea_core.output import info, print_json

    with Store(args.db) as st:
        rep = st.ingest(args.files)
    for f in rep.files:
        info(
            f"{f.status:9s} {f.path}"
            + (
                f" ({len(f.test_ids)} tests, {f.n_points} points)"
                if f.status == "ingested"
                else f": {f.problems[0]}"
                if f.problems
                else ""
            )
        )
    if args.json:
        print_json(rep.to_dict())
    if rep.rejected:
        first = rep.rejected[0]
        more = len(first.problems) - 1
        raise InputError(
            f"{len(rep.rejected)} of {len(rep.files)} files rejected, nothing stored from them; "
            f"first: {first.problems[0]}" + (f" (and {more} more problems in that file)" if more else "")
        )
    return 0


def _list(args) -> int:
    from bench.store import Store
    from hea_core.output import print_json

    with Store(args.db) as st:
        df = st.tests(kind=args.kind)
    cols = ["test_id", "kind", "material", "fiber_turns", "n_points", "synthetic", "source"]
    if args.json:
        print_json({"db": args.db, "tests": _records(df[cols])})
    else:
        print(df[cols].to_string(index=False) if len(df) else "(no tests)")
    return 0


def _records(df):
    import math

    import pandas as pd

    out = []
    for rec in df.to_dict(orient="records"):
        out.append(
            {
                k: (None if v is pd.NA or v is None or (isinstance(v, float) and not math.isfinite(v)) else v)
                for k, v in rec.items()
            }
        )
    return out


def _show(args) -> int:
    from bench.analysis import summarize_test
    from bench.store import Store
    from hea_core.output import print_json

    with Store(args.db) as st:
        rec = st.test(args.test_id)
        if rec["kind"] == "tensile":
            pts = st.material_points(args.test_id)
            summary = {
                "n_points": len(pts),
                "max_strain": float(pts["strain"].max()),
                "max_stress_Pa": float(pts["stress_Pa"].max()),
            }
            steps = None
        else:
            pts = st.points(test_id=args.test_id)
            summary, steps = summarize_test(pts, rec)
    if args.json:
        out = {"test": _records_one(rec), "summary": summary}
        if steps is not None:
            out["steps"] = _records(steps)
        print_json(out)
        return 0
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


def _records_one(rec):
    return _records(__import__("pandas").DataFrame([{k: v for k, v in rec.items() if k != "meta"}]))[0] | {
        "meta": rec.get("meta")
    }


def _export(args) -> int:
    from bench.store import Store
    from hea_core.output import info, print_json

    with Store(args.db) as st:
        out = st.export(args.out, args.format)
        n = len(st.points())
    info(f"wrote {n} points to {out}")
    if args.json:
        print_json({"out": str(out), "format": args.format, "n_points": n})
    return 0


def _fit(args) -> int:
    from bench.fit import fit_all
    from bench.store import Store
    from hea_core.output import print_json

    with Store(args.db) as st:
        df = fit_all(st, material=args.material)
    if args.json:
        print_json({"fits": _records(df)})
    else:
        print(df.to_string(index=False) if len(df) else "(no actuator tests to fit)")
    return 0
