"""``hea report materials``: the one command for the material pages.

With ``--db`` it writes the comparison page of a bench store (the page the pipeline's materials stage
writes: the paper's Figs. 2-4, the Shore A table with fitted moduli, every fit, real tensile fits); without
it, the library page (Shore A conversions, the materials library, fits of the real SRMD tensile curves).
Either goes to ``OUT/materials.html``. A page already there that another command or another source wrote
(e.g. the pipeline's ``out/materials/materials.html``) is never replaced silently: the command refuses
(exit 2) unless ``--force`` is given.
"""

from __future__ import annotations

import argparse

from hea_core.cliargs import output_folder

EPILOG = """examples:
  hea report materials --db hea.db --out materials/       bench store -> materials/materials.html
  hea report materials --out library/                     library and real tensile fits, no store
  hea report materials --db hea.db --out out/materials/ --force   replace the pipeline's page there
"""


def register(sub) -> None:
    p = sub.add_parser(
        "report",
        help="HTML reports (the material comparison page)",
        description="Self-contained HTML reports (open offline). The pipeline's own report is written by "
        "`hea pipeline`.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    rs = p.add_subparsers(dest="report", metavar="REPORT")
    m = rs.add_parser(
        "materials",
        help="material comparison page from a bench store (--db), or the library page",
        description="With --db: force vs pressure, bending, fiber-turns effect, Shore A table with "
        "modulus estimates and fitted moduli, every model fit and the store's real tensile fits; conclusions "
        "computed from the store. Without --db: Shore A -> modulus conversions, the materials library and "
        "fits of the real SRMD tensile curves. Writes OUT/materials.html; refuses to replace a page another "
        "command or source wrote there unless --force.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    m.add_argument("--db", help="bench database (`hea bench ingest`); without it, the library page")
    m.add_argument("--srmd-dir", help="without --db: folder of SRMD tensile files (default ../shared's copy)")
    m.add_argument("--out", type=output_folder(), default="out/materials", help="output folder (default out/materials)")
    m.add_argument("--force", action="store_true", help="replace a page another command or source wrote there")
    m.add_argument("--json", action="store_true", help="print {'report': path} on stdout")
    m.set_defaults(func=_materials)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def guard_page(target, generator: str, source: str, force: bool) -> str | None:
    """Refuse (InputError, exit 2) to replace ``target`` unless it is absent, was written by the same
    command from the same source, or ``force``; returns a warning line when ``force`` replaces a page."""
    from pathlib import Path

    from hea_core.errors import InputError
    from hea_core.html import read_meta

    target = Path(target)
    if not target.exists():
        return None
    meta = read_meta(target)
    if meta.get("generator") == generator and meta.get("source") == source:
        return None
    there = (
        f"`{meta['generator']}`'s page from the {meta.get('source', 'unknown source')}"
        if meta.get("generator")
        else "a page this toolkit did not write (or an older version of it)"
    )
    if force:
        return f"warning: --force: replacing {target} ({there})"
    raise InputError(
        f"holds {there}; this command would replace it with a page from the {source}. Write elsewhere "
        "(--out another folder) or pass --force to replace it",
        file=target,
    )


def _materials(args) -> int:
    from pathlib import Path

    from hea_core.errors import InputError
    from hea_core.output import info, print_json

    out = Path(args.out)
    generator = "hea report materials"
    if args.db:
        if not Path(args.db).exists():
            raise InputError("bench database not found (run `hea bench ingest` first)", file=args.db)
        if args.srmd_dir:
            raise InputError(
                "--srmd-dir is for the library page (without --db); a store's page shows its own tensile tests"
            )
        source = f"bench store {Path(args.db)}"
    else:
        source = "library"
        if args.srmd_dir:
            if not Path(args.srmd_dir).is_dir():
                raise InputError("not a folder", file=args.srmd_dir)
            source = f"library and tensile files {Path(args.srmd_dir)}"
        else:
            from hea_core.paths import shared_dir

            s = shared_dir()
            cand = None if s is None else s / "data" / "soft-robotics-materials-database"
            if cand is not None and cand.is_dir():
                source = f"library and tensile files {cand}"
    warning = guard_page(out / "materials.html", generator, source, args.force)
    if warning:
        info(warning)
    if args.db:
        from bench.report import write_materials_report

        path = write_materials_report(args.db, out, generator=generator)
    else:
        from elastomers.report import write_materials_page

        path = write_materials_page(out, srmd_dir=args.srmd_dir, generator=generator)
    if args.json:
        print_json({"report": str(path)})
    else:
        info(f"report: {path}")
    return 0
