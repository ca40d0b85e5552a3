"""``hea materials``: the elastomer library, Shore A -> modulus, hyperelastic fits, plots and the page.

    hea materials list [--json]
    hea materials modulus --shore-a 45 [--method gent|loglinear|bs903|all] [--json]
    hea materials fit DATA --model ogden --terms 3 [--modes uniaxial,planar] [--residual relative] [--json]
    hea materials plot DATA --model ogden --terms 3 [--modes ...] --out fig.png

The material pages are written by one command, ``hea report materials`` (``--db`` for a bench store's
comparison page, without it the library page); ``hea materials report`` only points there.

DATA is a tidy CSV (``mode``, ``stretch`` or ``strain``, ``nominal_stress_Pa|kPa|MPa``) or an SRMD
semicolon file. Heavy imports happen inside the commands so ``hea --help`` stays fast.
"""

from __future__ import annotations

import argparse

from hea_core.cliargs import bounded, output_file

MODEL_NAMES = ("neo-hookean", "mooney-rivlin", "yeoh", "ogden", "gent", "arruda-boyce")


def _fit_seconds(starts):
    from elastomers.fitting import fit_seconds

    return fit_seconds(starts)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "materials",
        help="elastomer library, Shore A -> modulus, hyperelastic fits",
        description="Elastomer library, Shore A -> modulus, hyperelastic fits.",
    )
    sub = p.add_subparsers(dest="materials_command", metavar="SUBCOMMAND")

    q = sub.add_parser("list", help="the materials library")
    q.add_argument("--json", action="store_true", help="print one JSON document")
    q.set_defaults(func=_list)

    q = sub.add_parser("modulus", help="Young's and shear modulus from Shore A hardness")
    g = q.add_mutually_exclusive_group(required=True)
    g.add_argument("--shore-a", type=bounded(minimum=0, maximum=100), help="Shore A hardness (0-100)")
    g.add_argument("--material", help="a library material name (its Shore A is used)")
    q.add_argument("--method", default="all", choices=("gent", "loglinear", "bs903", "all"))
    q.add_argument("--json", action="store_true", help="print one JSON document")
    q.set_defaults(func=_modulus)

    for name, helptext in (
        ("fit", "fit a hyperelastic model to tensile data"),
        ("plot", "plot tensile data and a fitted model per load case"),
    ):
        q = sub.add_parser(name, help=helptext)
        q.add_argument("data", help="tidy CSV or SRMD tensile file")
        q.add_argument("--model", default="ogden", choices=MODEL_NAMES)
        q.add_argument(
            "--terms", type=bounded(int, minimum=1, maximum=6), default=3, help="terms of yeoh / ogden (default 3)"
        )
        q.add_argument("--modes", help="comma-separated subset of uniaxial,equibiaxial,planar")
        q.add_argument("--residual", default="relative", choices=("relative", "absolute"))
        q.add_argument(
            "--starts",
            type=bounded(
                int, minimum=1, maximum=1000, seconds=_fit_seconds, what="{v:g} starts", why="each start is a full fit"
            ),
            default=None,
            help="Ogden starts (default 4)",
        )
        q.add_argument(
            "--seed",
            type=bounded(int, minimum=0, maximum=2**32 - 1),
            default=0,
            help="seed of the Ogden start screening",
        )
        if name == "fit":
            q.add_argument("--json", action="store_true", help="print one JSON document")
            q.add_argument(
                "--save", type=output_file(".json"), help="also write the fitted model as JSON ({model, params}) here"
            )
            q.set_defaults(func=_fit)
        else:
            q.add_argument("--out", type=output_file(".png", ".svg"), required=True, help="figure file (.png or .svg)")
            q.set_defaults(func=_plot)

    q = sub.add_parser("report", help="moved: the material pages are `hea report materials`")
    for opt in ("--out", "--srmd-dir", "--db"):  # the old options, so the pointer is shown instead of a usage error
        q.add_argument(opt, help=argparse.SUPPRESS)
    q.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    q.set_defaults(func=_report)

    p.set_defaults(func=lambda args: _help(p))
    _add_examples(sub)


#: examples shown under each command's --help (tests/elastomers/test_cli.py parses every one)
EXAMPLES = {
    "list": ["hea materials list", "hea materials list --json"],
    "modulus": ["hea materials modulus --shore-a 45", "hea materials modulus --material PDMS --method gent --json"],
    "fit": [
        "hea materials fit data/elastomers/synthetic_ogden3.csv --model ogden --terms 3",
        "hea materials fit data/elastomers/synthetic_ogden3.csv --model yeoh --terms 2 --modes uniaxial "
        "--json --save yeoh.json",
    ],
    "plot": ["hea materials plot data/elastomers/synthetic_ogden3.csv --model ogden --terms 3 --out ogden3.png"],
    "report": [
        "hea materials report --out out/materials",
        "hea materials report --srmd-dir ../shared/data/soft-robotics-materials-database --json",
    ],
}


def _add_examples(sub) -> None:
    import argparse

    for name, q in sub.choices.items():
        if name in EXAMPLES:
            q.epilog = "examples:\n" + "\n".join(f"  {e}" for e in EXAMPLES[name])
            q.formatter_class = argparse.RawDescriptionHelpFormatter


def _help(parser) -> int:
    import sys

    parser.print_help(sys.stderr)
    return 2


def _list(args) -> int:
    from elastomers.library import load_materials
    from hea_core.output import print_json

    df = load_materials()
    if args.json:
        rows = [
            {k: (None if (isinstance(v, float) and v != v) else v) for k, v in r.items()}
            for r in df.to_dict(orient="records")
        ]
        print_json({"materials": rows})
        return 0
    cols = ["name", "shore_a", "hardness", "hardness_scale", "supplier", "density_kg_per_m3"]
    print(df[cols].to_string(index=False, na_rep="-"))
    return 0


def _modulus(args) -> int:
    from elastomers import hardness
    from hea_core.output import print_json

    shore = args.shore_a
    if args.material:
        from elastomers.library import get_material
        from hea_core.errors import InputError

        mat = get_material(args.material)
        if mat.shore_a is None:
            raise InputError(
                f"material {mat.name!r} has no Shore A hardness (Shore {mat.hardness_scale} {mat.hardness:g})",
                column="material",
            )
        shore = mat.shore_a
    methods = hardness.METHODS if args.method == "all" else (args.method,)
    res = hardness.shore_a_to_modulus_all(shore, methods, warn=False)
    if args.json:
        doc = {"shore_a": shore, "results": [r.to_dict() for r in res]}
        if args.material:
            doc["material"] = args.material
        print_json(doc)
        return 0
    print(f"Shore A {shore:g}")
    for r in res:
        flag = "" if r.in_range else f"   ! {r.warning}"
        print(f"  {r.method:10s} E = {r.E_Pa / 1e6:8.4g} MPa   mu = {r.mu_Pa / 1e6:8.4g} MPa{flag}")
    return 0


#: fit() parameters that are command-line flags here: a message about one names the flag
_FLAGS = {"terms": "--terms", "modes": "--modes", "model": "--model", "residual": "--residual"}


def _do_fit(args):
    from elastomers.fitting import fit
    from hea_core.errors import InputError

    try:
        return fit(
            args.data,
            model=args.model,
            terms=args.terms,
            modes=args.modes,
            residual=args.residual,
            starts=args.starts,
            seed=args.seed,
        )
    except InputError as exc:
        if exc.column in _FLAGS and exc.file is None:
            raise InputError(f"{_FLAGS[exc.column]} {getattr(args, exc.column)}: {exc.message}") from None
        raise


def _fit(args) -> int:
    from hea_core.output import dumps, info, print_json

    res = _do_fit(args)
    if args.save:
        from pathlib import Path

        from hea_core.atomic import write_text

        out = write_text(Path(args.save), dumps(res.model.to_dict()) + "\n")
        info(f"wrote {out}")
    if args.json:
        print_json(res.to_dict())
        return 0
    print(f"{res.model.name} fit to {res.n_points} points ({', '.join(res.modes)}), {res.residual} residual")
    for k, v in res.params.items():
        se = res.std_errors.get(k)
        print(f"  {k:10s} {v:14.6g}" + (f"  +- {se:.3g}" if se is not None else ""))
    print(f"  mu0 = {res.model.mu0:.6g} Pa")
    for m, d in res.metrics.items():
        r2 = "n/a" if d["r2"] is None else f"{d['r2']:.5f}"
        print(f"  {m:12s} R^2 = {r2}   mean relative error = {100 * d['mean_rel_error']:.2f} %   n = {d['n']}")
    print(f"  {res.stability.summary()}")
    for w in res.warnings:
        print(f"  warning: {w}")
    return 0


def _plot(args) -> int:
    from elastomers.report import plot_fit
    from hea_core.output import info

    res = _do_fit(args)
    path = plot_fit(args.data, res, args.out)
    info(f"wrote {path}")
    return 0


def _report(args) -> int:
    from hea_core.errors import InputError

    raise InputError(
        "the material pages are one command: `hea report materials --out DIR` (the library page) or "
        "`hea report materials --db hea.db --out DIR` (a bench store's comparison page)"
    )
