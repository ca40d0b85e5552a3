"""``hea report``: HTML reports. ``hea report materials --db hea.db --out out/materials/``."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("report", help="HTML reports (materials comparison)")
    rs = p.add_subparsers(dest="report", metavar="REPORT")
    m = rs.add_parser(
        "materials",
        help="material comparison page from the bench store",
        description="Force vs pressure, bending, fiber-turns effect, Shore A table with "
        "modulus estimates and fitted moduli, real tensile fits; conclusions "
        "computed from the store.",
    )
    m.add_argument("--db", default="hea.db", help="bench database (default hea.db)")
    m.add_argument("--out", default="out/materials", help="output folder (default out/materials)")
    m.add_argument("--json", action="store_true", help="print {'report': path} on stdout")
    m.set_defaults(func=_materials)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _materials(args) -> int:
    from pathlib import Path

    from bench.report import write_materials_report
    from hea_core.errors import InputError
    from hea_core.output import info, print_json

    if not Path(args.db).exists():
        raise InputError("bench database not found (run `hea bench ingest` first)", file=args.db)
    path = write_materials_report(args.db, args.out)
    if args.json:
        print_json({"report": str(path)})
    else:
        info(f"report: {path}")
    return 0
