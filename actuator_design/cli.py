"""``hea design evaluate | sweep | choose | mesh | report`` (heavy imports inside the commands)."""

from __future__ import annotations

import argparse
import sys

from hea_core.cliargs import bounded, output_file, output_folder
from hea_core.outpath import check_output

#: most pressures of one FEM ramp (each is a load step)
MAX_FEM_PRESSURES = 1000


#: most hoop turns of a design (actuator_design.geometry.max_turns bounds them by the length too)
MAX_TURNS = 20000


def _mesh_turns_bytes(turns):
    from actuator_design.meshes import mesh_bytes

    return mesh_bytes(0.17, turns)


def _table_bytes(n_pressures):
    from actuator_design.designfile import table_bytes

    return table_bytes(n_pressures)


def _design_options(p, with_turns=True, turns_type=None):
    p.add_argument("--material", default="PDMS", help="library material name (default PDMS)")
    if with_turns:
        p.add_argument(
            "--turns",
            type=turns_type or bounded(int, minimum=0, maximum=MAX_TURNS),
            default=240,
            help="hoop fiber turns over the length (default 240)",
        )
    p.add_argument(
        "--length-mm",
        type=bounded(above=0, maximum=2000, unit="mm"),
        default=170.0,
        help="active length (mm, default 170)",
    )
    p.add_argument(
        "--r-out-mm", type=bounded(above=0, maximum=200, unit="mm"), default=8.0, help="outer radius (mm, default 8)"
    )
    p.add_argument(
        "--r-in-mm", type=bounded(above=0, maximum=200, unit="mm"), default=5.0, help="inner radius (mm, default 5)"
    )
    p.add_argument(
        "--fiber-diameter-mm",
        type=bounded(above=0, maximum=10, unit="mm"),
        default=None,
        help="yarn diameter (mm; default 0.45, the stated Technora T-240 assumption)",
    )
    p.add_argument("--cap", choices=("VHB4910", "NR"), default="VHB4910", help="tip cap (default VHB4910, 1.5 mm)")
    p.add_argument(
        "--winding-stiffening",
        action="store_true",
        help="assume the dense winding stiffens the outer skin (Halpin-Tsai; off by default: the FEM shows none)",
    )
    p.add_argument(
        "--model-json",
        default=None,
        help='fitted material model file {"model": ..., "params": {...}} replacing the Shore-A default',
    )
    p.add_argument(
        "--segments",
        default=None,
        help="segments in series, base to tip: KIND:LENGTH_MM:TURNS,... with KIND bending (axial fiber) or "
        "extending (none), e.g. extending:85:120,bending:85:120 (replaces --length-mm and --turns)",
    )


def _segments(text):
    """``--segments`` as Segment objects; errors name the flag, the item and the unit."""
    from actuator_design.geometry import Segment
    from hea_core.errors import InputError

    out = []
    for i, item in enumerate(t for t in text.split(",") if t.strip()):
        parts = [x.strip() for x in item.split(":")]
        try:
            kind, length_mm, turns = parts
            length, n = float(length_mm), float(turns)
        except ValueError:
            raise InputError(
                f"--segments item {i + 1} {item!r}: expected KIND:LENGTH_MM:TURNS, e.g. bending:85:120"
            ) from None
        try:
            out.append(Segment(length * 1e-3, n, kind))
        except InputError as exc:
            raise InputError(f"--segments item {i + 1} {item!r}: {exc}") from None
    if not out:
        raise InputError("--segments: no segment given (KIND:LENGTH_MM:TURNS,...)")
    return out


def _design_from_args(args):
    from pathlib import Path

    from actuator_design.geometry import FIBER_DIAMETER_M, Design
    from hea_core.cliargs import check_number
    from hea_core.errors import InputError

    if getattr(args, "design", None):
        from actuator_design.designfile import load_design

        return load_design(args.design).design

    # checked here so a message names the flag and its unit, not the SI field it becomes (length_m)
    for flag, v in (("--length-mm", args.length_mm), ("--r-out-mm", args.r_out_mm), ("--r-in-mm", args.r_in_mm)):
        check_number(v, flag, "mm", above=0.0)
    check_number(args.fiber_diameter_mm, "--fiber-diameter-mm", "mm", above=0.0)
    check_number(getattr(args, "turns", 0), "--turns", None, minimum=0)
    if args.r_in_mm >= args.r_out_mm:
        raise InputError(f"--r-in-mm {args.r_in_mm:g}: the inner radius must be below --r-out-mm {args.r_out_mm:g} mm")
    model = None
    if args.model_json:
        from elastomers.hyperelastic import model_from_dict
        from hea_core.jsonfile import read_json_object

        path = Path(args.model_json)
        d = read_json_object(path, "--model-json file")
        model = model_from_dict(d.get("material_model", d))
        model.source = d.get("source") or f"fitted model from {path}"
    fd = FIBER_DIAMETER_M if args.fiber_diameter_mm is None else args.fiber_diameter_mm * 1e-3
    if getattr(args, "segments", None):
        return Design.from_segments(
            _segments(args.segments),
            r_out_m=args.r_out_mm * 1e-3,
            r_in_m=args.r_in_mm * 1e-3,
            material=args.material,
            fiber_diameter_m=fd,
            cap_material=args.cap,
            winding_stiffening=args.winding_stiffening,
            material_model=model,
        )
    return Design(
        length_m=args.length_mm * 1e-3,
        r_out_m=args.r_out_mm * 1e-3,
        r_in_m=args.r_in_mm * 1e-3,
        fiber_turns=getattr(args, "turns", 240),
        material=args.material,
        fiber_diameter_m=fd,
        cap_material=args.cap,
        winding_stiffening=args.winding_stiffening,
        material_model=model,
    )


def _floats(text, flag, unit=None, **limits):
    """A list-valued option (``a,b,c`` or ``start:stop:step``); errors name the flag and its unit."""
    from hea_core.cliargs import number_list

    return number_list(text, flag, unit, **limits)


def register(subparsers) -> None:
    p = subparsers.add_parser("design", help="fiber-reinforced actuator model, sweeps, chosen design, meshes")
    sub = p.add_subparsers(dest="design_command", metavar="SUBCOMMAND")

    e = sub.add_parser("evaluate", help="bending, force, tip and volume of one design at given pressures")
    e.add_argument("--design", default=None, help="design.json of any design (else the design options below)")
    _design_options(e)
    e.add_argument("--pressure-kPa", default="50,100,200", help="pressures (kPa): list or start:stop:step")
    e.add_argument(
        "--payload-g",
        type=bounded(minimum=0, maximum=5000, unit="g"),
        default=None,
        help="tip payload (g): adds the elastica tip",
    )
    e.add_argument(
        "--operating-pressure-kPa",
        type=bounded(above=0, maximum=600, unit="kPa"),
        default=200.0,
        help="where C_A is taken (kPa)",
    )
    e.add_argument("--json", action="store_true", help="print one JSON document")
    e.set_defaults(func=cmd_evaluate)

    s = sub.add_parser("sweep", help="evaluate a grid of designs x pressures to Parquet/CSV")
    s.add_argument("--turns", default="0:400:20", help="turns: start:stop:step (inclusive) or list")
    s.add_argument("--materials", default="PUR,TPE,NR,PDMS", help="comma list of library materials")
    s.add_argument("--pressure-kPa", default="0:600:10", help="pressures (kPa), at most the 600 kPa supply")
    s.add_argument("--r-in-mm", default="5", help="inner radii (mm): list or range")
    s.add_argument("--wall-mm", default="3", help="wall thicknesses (mm): list or range")
    s.add_argument("--length-mm", default="170", help="lengths (mm): list or range")
    s.add_argument(
        "--winding-stiffening", action="store_true", help="assume Halpin-Tsai skin stiffening (off by default)"
    )
    s.add_argument(
        "--scheduler", default=None, help="Dask scheduler address tcp://host:port (default: local processes)"
    )
    s.add_argument(
        "--executor",
        choices=("processes", "serial"),
        default="processes",
        help="local executor when no --scheduler is given",
    )
    s.add_argument(
        "--figure", type=output_file(".png"), default=None, help="also write the turns-effect figure (PNG) here"
    )
    s.add_argument("--out", type=output_file(".parquet", ".csv"), required=True, help="output table (.parquet or .csv)")
    s.add_argument("--json", action="store_true", help="print one JSON summary")
    s.set_defaults(func=cmd_sweep)

    c = sub.add_parser("choose", help="pick a design from a sweep by a stated rule and write design.json")
    c.add_argument("sweep", help="sweep table from `hea design sweep` (.parquet or .csv)")
    c.add_argument(
        "--rule",
        default="max-angle",
        choices=("max-angle", "max-force", "paper"),  # actuator_design.sweep.RULES (not imported for a fast --help)
        help="max-angle (default): largest bending at the operating pressure among feasible designs; max-force: "
        "largest blocked force; paper: PDMS with 240 turns",
    )
    c.add_argument(
        "--operating-pressure-kPa",
        type=bounded(above=0, maximum=600, unit="kPa"),
        default=200.0,
        help="objectives taken here (kPa)",
    )
    c.add_argument(
        "--payload-g",
        type=bounded(minimum=0, maximum=5000, unit="g"),
        default=30.0,
        help="required buckling payload (g, paper: 30)",
    )
    c.add_argument(
        "--n-pressures",
        type=bounded(
            int,
            minimum=2,
            maximum=6001,
            unit="pressures",
            disk=_table_bytes,
            what="a design.json of {v:g} pressures",
            why="a 0.1 kPa grid",
        ),
        default=61,
        help="table pressures 0..600 kPa (default 61: 10 kPa)",
    )
    c.add_argument("--out", type=output_file(".json"), required=True, help="design.json to write")
    c.add_argument("--json", action="store_true", help="print one JSON document")
    c.set_defaults(func=cmd_choose)

    m = sub.add_parser(
        "mesh",
        help="meshes of a design, straight or bent, and its casting mould: STL, OBJ and PLY in millimetres "
        "(as slicers read them), GLB in metres (glTF's unit)",
    )
    m.add_argument("--design", default=None, help="design.json (else the design options below)")
    mesh_turns = bounded(
        int, minimum=0, maximum=MAX_TURNS, memory=_mesh_turns_bytes, what="the meshes of {v:g} turns on a 170 mm tube"
    )
    _design_options(m, turns_type=mesh_turns)
    m.add_argument(
        "--pressure-kPa",
        type=bounded(minimum=0, maximum=600, unit="kPa"),
        default=None,
        help="bend to the free shape at this pressure",
    )
    m.add_argument(
        "--payload-g",
        type=bounded(minimum=0, maximum=5000, unit="g"),
        default=None,
        help="with --pressure-kPa: elastica shape with payload",
    )
    m.add_argument("--mould", action="store_true", help="also write the two mould halves and the core")
    m.add_argument(
        "--out",
        type=output_file(".stl", ".obj", ".ply", ".glb"),
        required=True,
        help="output mesh: .stl, .obj, .ply (millimetres) or .glb (metres)",
    )
    m.add_argument("--json", action="store_true", help="print one JSON document")
    m.set_defaults(func=cmd_mesh)

    f = sub.add_parser(
        "fem",
        help="nonlinear FEM of a design (felupe): angle, tip, centreline, volume, blocked force, VTU/XDMF",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="""examples:
  hea design fem --material PDMS --turns 240 --pressure-kPa 0:200:25 --out fem/
  hea design fem --material PDMS --turns 240 --pressure-kPa 0:200:25 --mesh fine --blocked-force --out fem/
  hea design fem --material NR --turns 240 --model-json nr_yeoh.json --pressure-kPa 0:400:50 --out fem/
  hea design fem --materials PDMS,NR --turns 20,40,240 --pressure-kPa 0:300:25 --out sweep/ --json
  hea design fem --materials PDMS --turns 20,240 --pressure-kPa 0:200:25 --scheduler tcp://10.0.0.5:8786 --out sweep/
  hea design fem --design design.json --pressure-kPa 0:300:50 --mesh coarse --out fem/
  hea design fem --segments extending:85:120,bending:85:120 --pressure-kPa 0:200:50 --out fem/

With --design the file's design (segmented too) runs and the answer states the file's tables' error
against this FEM (angle, volume, tip).

One design writes fem.json, fem.vtu (last state) and fem.xdmf (+ .h5, every pressure) for ParaView.
Several (turns x materials) run as a sweep on Dask (a LocalCluster unless --scheduler is given), one
JSON per design plus fem_summary.csv; every ramp is cached by a hash of its inputs (--cache).""",
    )
    f.add_argument("--design", default=None, help="design.json of any design (else the design options below)")
    _design_options(f, with_turns=False)
    f.add_argument("--turns", default="240", help="hoop turns, or a list/range for a sweep (default 240)")
    f.add_argument("--materials", default=None, help="comma list of materials for a sweep (overrides --material)")
    f.add_argument("--pressure-kPa", default="0:200:25", help="pressures (kPa): start:stop:step or list")
    f.add_argument("--mesh", choices=("coarse", "default", "fine"), default="default", help="mesh preset")
    f.add_argument(
        "--element",
        choices=("linear", "quadratic"),
        default="linear",
        help="trilinear (default) or 20-node hexahedra (perf/bench_fem_quadratic.py compares them)",
    )
    f.add_argument("--blocked-force", action="store_true", help="also the tip held by a point stop (reaction)")
    f.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://host:port for a sweep")
    f.add_argument("--serial", action="store_true", help="run a sweep in this process instead of on Dask")
    f.add_argument(
        "--cache", default=None, help="FEM cache folder (default $HEA_FEM_CACHE or ~/.cache/hea-toolkit/fem)"
    )
    f.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    f.add_argument("--out", type=output_folder(), required=True, help="output folder")
    f.add_argument("--json", action="store_true", help="print one JSON document (no progress bar)")
    f.set_defaults(func=cmd_fem)

    v = sub.add_parser(
        "validate",
        help=(
            "the reduced model's agreement with the project's FEM reference set (its own reference, "
            "not measurements): error table and figure"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="""examples:
  hea design validate
  hea design validate --out validation/ --json
  hea design validate --reference my_fem_points.csv --out validation/""",
    )
    v.add_argument("--reference", default=None, help="FEM reference CSV (default data/design/fem_reference.csv)")
    v.add_argument(
        "--out", type=output_folder(), default="fem_validation", help="output folder (default fem_validation/)"
    )
    v.add_argument("--json", action="store_true", help="print one JSON document")
    v.set_defaults(func=cmd_validate)

    _register_inverse(sub)

    r = sub.add_parser("report", help="HTML report: pressure-unit question and fiber-turns effect")
    r.add_argument("--out", type=output_folder(), required=True, help="output folder")
    r.add_argument("--json", action="store_true", help="print one JSON document")
    r.set_defaults(func=cmd_report)

    p.set_defaults(func=lambda args: (p.print_help(sys.stderr), 2)[1])


def cmd_evaluate(args) -> int:
    import numpy as np

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.evaluate import evaluate
    from actuator_design.volume import compliance
    from hea_core.cliargs import check_number
    from hea_core.errors import InputError, ModelError
    from hea_core.output import info, print_json

    d = _design_from_args(args)
    model = d.model()
    p = np.asarray(_floats(args.pressure_kPa, "--pressure-kPa", "kPa", minimum=0.0, maximum=600.0)) * 1e3
    check_number(args.payload_g, "--payload-g", "g", minimum=0.0)
    check_number(args.operating_pressure_kPa, "--operating-pressure-kPa", "kPa", above=0.0)
    if args.payload_g is not None and not d.uniform:
        raise InputError("--payload-g: the elastica is of the uniform tube; a segmented design takes no payload")
    res = evaluate(d, p, model=model)
    lam2 = solve(d, p, model=model).lam2 if d.uniform else None
    points = []
    for i, pi in enumerate(p):
        st = STATUS_NAMES[int(res.status[i])]
        pt = {"pressure_kPa": pi / 1e3, "status": st}
        if st in ("ok", "no-bending"):
            th = float(res.angle_rad[i])
            pt.update(
                {
                    "angle_deg": float(np.degrees(th)),
                    "curvature_1_per_m": th / d.length_m,
                    "tip_x_mm": float(res.tip_x_m[i]) * 1e3,
                    "tip_y_mm": float(res.tip_y_m[i]) * 1e3,
                    "tip_theta_deg": float(np.degrees(res.tip_theta_rad[i])),
                    "blocked_force_N": float(res.blocked_force_N[i]),
                    "volume_m3": float(res.volume_m3[i]),
                    "water_volume_m3": float(res.water_volume_m3[i]),
                    "max_stretch": float(res.max_stretch[i]),
                }
            )
            if lam2 is not None:
                pt["hoop_stretch"] = float(lam2[i])
            else:
                pt["segment_angle_deg"] = [float(v) for v in np.degrees(res.segment_angle_rad[:, i])]
                pt["segment_stretch"] = [float(v) for v in res.segment_stretch[:, i]]
            if args.payload_g is not None:
                from actuator_design.elastica import shape

                try:
                    sh = shape(d, pi, args.payload_g * 1e-3, model=model)
                    pt.update(
                        {
                            "payload_tip_x_mm": sh.tip_x_m * 1e3,
                            "payload_tip_y_mm": sh.tip_y_m * 1e3,
                            "payload_angle_deg": float(np.degrees(sh.angle_rad)),
                        }
                    )
                except ModelError as exc:
                    pt["payload_status"] = str(exc)
        else:
            for k in ("angle_deg", "curvature_1_per_m", "tip_x_mm", "tip_y_mm", "blocked_force_N", "volume_m3"):
                pt[k] = None  # outside the model: explicit null, never NaN
        points.append(pt)
    try:
        ca = compliance(d, args.operating_pressure_kPa * 1e3, model=model)
    except ModelError:
        ca = None
    doc = {
        "design": d.to_dict(),
        "material_model": _model_dict(d, model),
        "points": points,
        "operating_pressure_kPa": args.operating_pressure_kPa,
        "compliance_Pa_per_m3": ca,
    }
    if args.payload_g is not None:
        doc["payload_g"] = args.payload_g
    if args.json:
        print_json(doc)
    else:
        what = (
            f"{d.fiber_turns} turns"
            if d.uniform
            else " + ".join(f"{sg.kind} {sg.length_m * 1e3:g} mm/{sg.fiber_turns} turns" for sg in d.segments)
        )
        info(f"{d.material}, {what}, model: {d.model_source()}")
        sys.stdout.write("pressure_kPa  angle_deg  tip_x_mm  tip_y_mm  blocked_force_N  volume_ml  status\n")
        for pt in points:
            if pt.get("angle_deg") is None:
                sys.stdout.write(
                    f"{pt['pressure_kPa']:12.4g}  {'-':>9}  {'-':>8}  {'-':>8}  {'-':>15}  {'-':>9}  {pt['status']}\n"
                )
            else:
                sys.stdout.write(
                    f"{pt['pressure_kPa']:12.4g}  {pt['angle_deg']:9.3f}  {pt['tip_x_mm']:8.2f}  "
                    f"{pt['tip_y_mm']:8.2f}  {pt['blocked_force_N']:15.4f}  {pt['volume_m3'] * 1e6:9.4f}  "
                    f"{pt['status']}\n"
                )
        if ca is not None:
            sys.stdout.write(f"C_A at {args.operating_pressure_kPa:g} kPa: {ca:.4g} Pa/m^3 (paper 3.3e11)\n")
    return 0


def _model_dict(d, model):
    md = model.to_dict() if hasattr(model, "to_dict") else {"model": type(model).__name__, "params": model.params}
    md.setdefault("source", d.model_source())
    return md


def _read_table(path):
    from pathlib import Path

    import pandas as pd

    from hea_core.errors import DataFormatError, InputError

    path = Path(path)
    if not path.exists():
        raise InputError("no such file", file=path)
    try:
        if path.suffix.lower() == ".parquet":
            return pd.read_parquet(path)
        if path.suffix.lower() == ".csv":
            return pd.read_csv(path)
    except Exception as exc:
        raise DataFormatError(f"cannot read the sweep table: {exc}", file=path) from None
    raise InputError("expected a .parquet or .csv sweep table", file=path)


def _check_suffix(path, allowed, option) -> None:
    from pathlib import Path

    from hea_core.errors import InputError

    suffix = Path(path).suffix if path is not None else None
    if suffix is not None and suffix.lower() not in allowed:
        raise InputError(
            f"{option}: unsupported format {suffix or '(no suffix)'!r}; expected one of {', '.join(allowed)}",
            file=path,
        )


def _write_table(df, path):
    from pathlib import Path

    from hea_core.errors import InputError

    path = Path(path)
    ext = path.suffix.lower()
    if ext not in (".parquet", ".csv"):
        raise InputError("expected --out ending in .parquet or .csv", file=path)
    from hea_core.atomic import write_table

    write_table(df, path)


def cmd_sweep(args) -> int:
    import time

    import numpy as np

    from actuator_design import sweep
    from hea_core.output import info, print_json

    _check_suffix(args.out, (".parquet", ".csv"), "--out")  # before any work, not after the sweep
    _check_suffix(args.figure, (".png", ".svg", ".pdf"), "--figure")
    tasks = sweep.tasks_from_options(
        args.materials, args.turns, args.pressure_kPa, args.r_in_mm, args.wall_mm, args.length_mm,
        args.winding_stiffening,
    )  # fmt: skip
    materials = [t["material"] for t in tasks]
    n_points = sum(len(t["turns"]) * len(t["pressures_Pa"]) for t in tasks)
    executor = args.scheduler or args.executor
    info(f"sweep: {len(tasks)} task(s), {n_points} points, executor {executor}")
    t0 = time.perf_counter()
    df = sweep.run(tasks, executor, progress=False if args.json else None)
    dt = time.perf_counter() - t0
    _write_table(df, args.out)
    counts = df["status"].value_counts().to_dict()
    doc = {
        "out": str(args.out),
        "n_points": int(len(df)),
        "n_tasks": len(tasks),
        "elapsed_s": dt,
        "executor": "dask" if args.scheduler else args.executor,
        "status_counts": counts,
    }
    if args.figure:
        from actuator_design.report import turns_figure

        sub = df[df["material"] == materials[-1]].rename(columns={"blocked_force_N": "force_straight_N"})
        sub = sub.assign(angle_deg=np.degrees(sub["angle_rad"]), pressure_kPa=sub["pressure_Pa"] / 1e3)
        keep = sorted(set(sub["pressure_kPa"]))
        pick = [keep[len(keep) // 3], keep[-1]] if len(keep) > 1 else keep
        turns_figure(sub[sub["pressure_kPa"].isin(pick)], args.figure)
        doc["figure"] = str(args.figure)
    if args.json:
        print_json(doc)
    else:
        info(f"wrote {args.out}: {len(df)} points in {dt:.3f} s; status {counts}")
    return 0


def cmd_choose(args) -> int:
    from actuator_design import sweep
    from actuator_design.designfile import write_design
    from hea_core.cliargs import check_number
    from hea_core.output import info, print_json

    _check_suffix(args.out, (".json",), "--out")
    check_number(args.operating_pressure_kPa, "--operating-pressure-kPa", "kPa", above=0.0)
    check_number(args.payload_g, "--payload-g", "g", minimum=0.0)
    df = _read_table(args.sweep)
    missing = [c for c in sweep.COLUMNS if c not in df.columns]
    if missing:
        from hea_core.errors import DataFormatError

        raise DataFormatError(f"not a sweep table: missing column(s) {', '.join(missing)}", file=args.sweep)
    summary, choice = sweep.chosen(
        df, args.operating_pressure_kPa * 1e3, args.payload_g * 1e-3, args.rule, sweep_name=args.sweep
    )
    d = sweep.design_of(choice)
    info(f"chosen by {args.rule}: {d.material}, {d.fiber_turns} turns; writing {args.out}")
    if args.n_pressures < 3:
        from hea_core.errors import ParameterError

        raise ParameterError("n-pressures", args.n_pressures, ">= 3")
    doc = write_design(
        args.out,
        d,
        operating_pressure_Pa=args.operating_pressure_kPa * 1e3,
        choice=choice,
        n_pressures=args.n_pressures,
    )
    out = {
        "out": str(args.out),
        "choice": choice,
        "compliance_Pa_per_m3": doc["compliance_Pa_per_m3"],
        "payload_limit": doc["payload_limit"],
    }
    if args.json:
        print_json(out)
    else:
        sys.stdout.write(
            f"{d.material} {d.fiber_turns} turns: angle {choice['angle_op_rad']:.4f} rad, force "
            f"{choice['force_op_N']:.4f} N at {args.operating_pressure_kPa:g} kPa; feasible "
            f"{choice['feasible']}, pareto {choice['pareto']} -> {args.out}\n"
        )
    return 0


def cmd_mesh(args) -> int:
    from pathlib import Path

    from actuator_design import meshes
    from hea_core.output import info, print_json

    ext = Path(args.out).suffix.lower().lstrip(".")
    if ext not in meshes.EXPORT_TYPES:
        from hea_core.errors import InputError

        raise InputError(
            f"unknown mesh format {Path(args.out).suffix!r}; expected one of .{', .'.join(meshes.EXPORT_TYPES)}",
            file=args.out,
        )
    d = _design_from_args(args)
    meshes.check_mesh_size(d, "--design" if args.design else "--turns x --length-mm")
    from hea_core.cliargs import check_number

    check_number(args.pressure_kPa, "--pressure-kPa", "kPa", minimum=0.0)
    check_number(args.payload_g, "--payload-g", "g", minimum=0.0)
    if args.payload_g is not None and args.pressure_kPa is None:
        from hea_core.errors import InputError

        raise InputError("--payload-g needs --pressure-kPa (the shape under pressure and payload)")
    theta, shape = meshes.bent_by(
        d,
        None if args.pressure_kPa is None else args.pressure_kPa * 1e3,
        None if args.payload_g is None else args.payload_g * 1e-3,
    )
    parts = meshes.actuator_meshes(d, theta=theta, shape=shape)
    out = Path(args.out)
    written = meshes.export(parts, out)
    checks = meshes.check_meshes(d, theta=theta, shape=shape)
    if args.mould:
        for name, m in meshes.mould_meshes(d).items():
            written += meshes.export({name: m}, out.with_name(f"{out.stem}_{name}{out.suffix}"))
    # what a slicer or a mesher will see: every file read back from disk
    checks["files"] = meshes.reload_checks(written)
    checks["files_watertight"] = all(f["watertight"] for f in checks["files"].values())
    checks["ok"] = bool(checks["ok"] and checks["files_watertight"])
    doc = {
        "written": [str(w) for w in written],
        "unit": meshes.FILE_UNITS[ext],
        "checks": checks,
        "angle_rad": theta if theta is not None else (shape.angle_rad if shape is not None else 0.0),
    }
    if args.json:
        print_json(doc)
    else:
        info(
            "wrote "
            + ", ".join(f"{w} ({_bodies(checks['files'][str(w)]['bodies'])})" for w in written)
            + f" in {meshes.FILE_UNITS[ext]}; every file read back watertight: {checks['files_watertight']}; "
            f"checks ok: {checks['ok']}"
        )
    return 0 if checks["ok"] else 1


def _bodies(n: int) -> str:
    return f"{n} body" if n == 1 else f"{n} bodies"


def cmd_report(args) -> int:
    from actuator_design.report import write_report
    from hea_core.output import info, print_json

    path = write_report(args.out)
    if args.json:
        print_json({"report": str(path)})
    else:
        info(f"wrote {path}")
    return 0


def cmd_fem(args) -> int:
    from pathlib import Path

    import numpy as np

    from actuator_design.fem import require_felupe, sweep

    require_felupe()  # the optional extra: a one-line error before any work when it is missing
    from elastomers.library import get_material
    from hea_core.errors import InputError
    from hea_core.output import info, print_json

    p = np.asarray(_floats(args.pressure_kPa, "--pressure-kPa", "kPa", minimum=0.0)) * 1e3
    if p.size == 0 or np.any(p > 600e3):
        raise InputError("pressures must be given and at most the 600 kPa supply", column="--pressure-kPa")
    if p.size > MAX_FEM_PRESSURES:
        raise InputError(
            f"--pressure-kPa {args.pressure_kPa!r}: {p.size} pressures; at most {MAX_FEM_PRESSURES} (each is a "
            "load step of the FEM ramp)"
        )
    turns = [int(round(t)) for t in _floats(args.turns, "--turns", None, minimum=0, maximum=MAX_TURNS, integer=True)]
    materials = [m.strip() for m in (args.materials or args.material).split(",") if m.strip()]
    for m in materials:
        get_material(m)
    out = Path(args.out)
    cache = False if args.no_cache else (args.cache or sweep.default_cache_dir())
    if cache is not False:  # before any FEM work or fem.json: a cache that cannot be written fails now
        check_output(cache, folder=True, what="--cache")
    if args.design or args.segments:
        if len(materials) > 1:
            raise InputError("--materials: a sweep takes --turns, not --design or --segments", column="--materials")
        return _fem_one(args, None, None, p, out, cache)
    if len(turns) * len(materials) == 1:
        return _fem_one(args, materials[0], turns[0], p, out, cache)
    if len(materials) * len(turns) * p.size > sweep.MAX_STEPS:  # before a Design for each of them is made
        args.material, args.turns = materials[0], 0  # the mesh hardly depends on the turns
        sweep.check_sweep_size([_design_from_args(args)] * (len(materials) * len(turns)), p.size, args.mesh,
                               args.element, None, "--materials x --turns x --pressure-kPa")  # fmt: skip
    designs = []
    for m in materials:
        for n in turns:
            args.material, args.turns = m, n
            designs.append(_design_from_args(args))
    executor = args.scheduler or ("serial" if args.serial else "dask")
    sweep.check_sweep_size(designs, p.size, args.mesh, args.element, executor, "--materials x --turns x --pressure-kPa")
    tasks = [sweep.make_task(d, p, args.mesh, args.blocked_force, element=args.element) for d in designs]
    info(f"FEM sweep: {len(tasks)} design(s) x {p.size} pressure(s), mesh {args.mesh}, executor {executor}")
    docs = sweep.run(tasks, executor, cache_dir=cache, progress=not args.json)
    import pandas as pd

    from hea_core.atomic import write_table, write_text
    from hea_core.output import dumps

    rows = []
    files = []
    for d, doc in zip(designs, docs):
        f = out / f"fem_{d.material}_{d.fiber_turns}.json"
        write_text(f, dumps(doc) + "\n")
        files.append(str(f))
        for pt in doc["points"]:
            rows.append({"material": d.material, "fiber_turns": d.fiber_turns, "complete": doc["complete"], **pt})
    write_table(pd.DataFrame(rows), out / "fem_summary.csv")
    summary = {
        "out": str(out),
        "files": files,
        "summary_csv": str(out / "fem_summary.csv"),
        "designs": [
            {
                "material": d.material,
                "fiber_turns": d.fiber_turns,
                "complete": doc["complete"],
                "stopped_at_kPa": doc["stopped_at_kPa"],
                "angle_deg_at_top": doc["points"][-1]["angle_deg"] if doc["points"] else None,
            }
            for d, doc in zip(designs, docs)
        ],
    }
    if args.json:
        print_json(summary)
    else:
        for s_ in summary["designs"]:
            sys.stdout.write(
                f"{s_['material']:6s} {s_['fiber_turns']:4d} turns: complete {s_['complete']}, "
                f"angle at the top {s_['angle_deg_at_top']}\n"
            )
        info(f"wrote {out}")
    return 0


def _fem_one(args, material, turns, p, out, cache):
    import sys as _sys

    from actuator_design.fem import export, sweep
    from actuator_design.fem.simulate import simulate
    from hea_core.atomic import write_text
    from hea_core.output import dumps, info, print_json

    if material is not None:
        args.material, args.turns = material, turns
    d = _design_from_args(args)
    _check_fem_size(args, d, p.size + 1, 1)  # the states of every pressure are kept for the XDMF file
    from tqdm import tqdm

    top = float(max(p))
    bar = tqdm(
        total=100,
        desc=f"FEM {d.material} {d.fiber_turns} turns",
        unit="%",
        file=_sys.stderr,
        disable=args.json,
        bar_format="{l_bar}{bar}| {n:.0f}/{total} % of the ramp [{elapsed}]",
    )

    def progress(pn):
        bar.n = 100.0 * pn / top
        bar.refresh()

    try:
        res = simulate(
            d,
            p,
            mesh=args.mesh,
            blocked_force=args.blocked_force,
            progress=progress,
            keep_states=True,
            element=args.element,
        )
    finally:
        bar.close()
    doc = res.to_dict()
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "fem.json", dumps(doc) + "\n")
    if cache is not False and d.material_model is None:
        task = sweep.make_task(d, p, args.mesh, args.blocked_force, element=args.element)
        doc_c = dict(doc, task_key=sweep.task_key(task), task=task)
        from pathlib import Path

        cpath = Path(cache) / f"{sweep.task_key(task)}.json"
        write_text(cpath, dumps(doc_c) + "\n")
    fm = res.model
    export.write_vtu(out / "fem.vtu", fm, res.states[-1][1], res.states[-1][0])
    export.write_xdmf(out / "fem.xdmf", fm, res.states)
    c_a = res.compliance_Pa_per_m3(200e3)
    summary = {
        "out": str(out),
        "fem_json": str(out / "fem.json"),
        "vtu": str(out / "fem.vtu"),
        "xdmf": str(out / "fem.xdmf"),
        "design": doc["design"],
        "mesh": doc["mesh"],
        "solver": doc["solver"],
        "points": doc["points"],
        "compliance_at_200kPa_Pa_per_m3": c_a,
    }
    if args.design:
        from actuator_design.designfile import load_design
        from actuator_design.validation import against_fem

        summary["design_file"] = str(args.design)
        summary["design_file_against_fem"] = against_fem(load_design(args.design), doc)
    if args.json:
        print_json(summary)
    else:
        sys.stdout.write("pressure_kPa  angle_deg  tip_x_mm  tip_y_mm  volume_ml  wall_stretch  bulge/r_o\n")
        for pt in doc["points"]:
            b = pt["bulge_between_turns_per_r_out"]
            sys.stdout.write(
                f"{pt['pressure_kPa']:12.4g}  {pt['angle_deg']:9.3f}  {pt['tip_x_mm']:8.2f}  {pt['tip_y_mm']:8.2f}  "
                f"{pt['volume_added_ml']:9.4f}  {pt['wall_stretch_far_side_max']:12.4f}  "
                f"{'-' if b is None else f'{b:.2e}'}\n"
            )
        if c_a is not None:
            sys.stdout.write(f"C_A at 200 kPa (secant): {c_a:.4g} Pa/m^3 (paper 3.3e11)\n")
        if args.design:
            a = summary["design_file_against_fem"]
            sys.stdout.write(
                f"{args.design} against this FEM: largest |error| angle {_pct(a['max_abs_err_angle'])}, volume "
                f"{_pct(a['max_abs_err_volume'])}, tip RMS {a['tip_rms_mm']:.2f} mm over {a['n_points']} pressures\n"
            )
        info(f"wrote {out}/fem.json, fem.vtu, fem.xdmf in {res.elapsed_s:.1f} s")
    return 0


def _check_fem_size(args, design, n_states, at_once):
    from actuator_design.fem.mesh import check_fem_size

    check_fem_size(
        design,
        args.mesh,
        args.element,
        n_states,
        f"--mesh {args.mesh} --element {args.element} (a {design.length_m * 1e3:g} mm tube)",
        runs_at_once=at_once,
    )


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def cmd_validate(args) -> int:
    from actuator_design.validation import write
    from hea_core.output import info, print_json

    s = write(args.out, args.reference)
    if args.json:
        print_json(s)
    else:
        seg = s.get("segmented")
        for label, part in (("", s), ("segmented ", seg or {})):
            for role in ("calibration", "held-out"):
                if role not in part:
                    continue
                r = part[role]
                extra = (
                    f" (closed form alone: {_pct(r['max_abs_err_angle_closed_form'])}, "
                    f"{_pct(r['max_abs_err_volume_closed_form'])})"
                    if "max_abs_err_angle_closed_form" in r
                    else f", tip {r['max_tip_error_mm']:.1f} mm ({r['n_designs']} tubes)"
                )
                sys.stdout.write(
                    f"{label}{role}: {r['n_points']} points, largest |error| angle {_pct(r['max_abs_err_angle'])}, "
                    f"volume {_pct(r['max_abs_err_volume'])}{extra}\n"
                )
            if part:
                sys.stdout.write(f"{label}points beyond the 5 % goal: {len(part['beyond_goal'])}\n")
        info(f"wrote {s['table']} and {s['figure']}" + (f", {seg['table']} and {seg['figure']}" if seg else ""))
    return 0


def _pop_seconds(pop_size):
    from actuator_design.inverse.search import N_GEN, search_seconds

    return search_seconds(pop_size, N_GEN)


def _gen_seconds(n_gen):
    from actuator_design.inverse.search import POP_SIZE, search_seconds

    return search_seconds(POP_SIZE, n_gen)


def _samples_seconds(samples):
    from actuator_design.inverse.search import samples_seconds

    return samples_seconds(samples)


def _check_seconds(n):
    from actuator_design.inverse.verify import check_seconds

    return check_seconds(n)


def _rounds_seconds(rounds):
    from actuator_design.inverse.verify import check_seconds

    return check_seconds(3 * rounds)


def _register_inverse(sub) -> None:
    i = sub.add_parser(
        "inverse",
        help="inverse design: targets (angles, tips, a path, force, volume) -> a tube, checked by the FEM",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="""examples:
  hea design inverse --target-angle-deg 90 --at-kPa 300 --min-force-N 1 --max-volume-ml 5 --out design.json
  hea design inverse --path tip.csv --segments 1-3 --materials PDMS,NR --out design.json --json
  hea design inverse --targets targets.toml --fits fits.json --out design.json

Units at the edge (kPa, deg, mm, ml, g); a targets file (TOML) holds several angles, tips, poses, a path,
strength and space bounds (actuator_design.inverse.targets). Flags replace the file's values.""",
    )
    a = i.add_argument
    a("--targets", default=None, help="targets file (TOML)")
    a("--target-angle-deg", default=None, help="bending angle(s) to reach (deg), comma list")
    a("--at-kPa", default=None, help="pressure of each target angle (kPa), comma list")
    a("--tip-mm", default=None, help="tip position x,y (mm) or pose x,y,angle_deg, with --tip-at-kPa")
    a("--tip-at-kPa", default=None, help="pressure of --tip-mm (kPa)")
    a("--path", default=None, help="tip path CSV: pressure_kPa, tip_x_mm, tip_y_mm")
    a("--min-force-N", default=None, help="blocked force at least this (N)")
    a("--force-at-kPa", default=None, help="pressure of --min-force-N (kPa; default the largest --at-kPa)")
    a(
        "--force-angle-deg",
        default=None,
        help="tip angle at which the load cell of --min-force-N is met (deg; default 0: the tube held straight)",
    )
    a("--max-volume-ml", default=None, help="fill volume at the operating pressure at most this (ml)")
    a("--operating-pressure-kPa", default=None, help="where the volume is taken (kPa; default the top target)")
    a("--max-pressure-kPa", default=None, help="working pressure limit (kPa; default the top target pressure)")
    a("--payload-g", default=None, help="tip payload to lift (g), with --payload-height-mm and --payload-at-kPa")
    a("--payload-height-mm", default=None, help="tip height the payload must reach (mm)")
    a("--payload-at-kPa", default=None, help="pressure of the payload lift (kPa)")
    a("--strength-fraction", default=None, help="largest wall strain at most this fraction of elongation at break")
    a("--objective", choices=("none", "max-force", "min-volume"), default=None, help="also optimise this")
    a("--segments", default=None, help="segments in series: 1 (default), 2, or a range 1-3")
    a("--materials", default=None, help="library materials to consider (default PUR,TPE,NR,PDMS)")
    a("--fits", default=None, help="fitted materials: `hea bench fit --json` output (95 %% intervals)")
    a("--model-json", action="append", default=[], help="a fitted model [NAME=]FILE (repeatable)")
    a("--turns", default=None, help="turn bounds low:high (default 20:400)")
    a("--wall-mm", default=None, help="wall bounds low:high (mm, default 1.5:4; never below 1.5)")
    a("--r-in-mm", default=None, help="inner radius bounds low:high (mm, default 3:7)")
    a("--length-mm", default=None, help="length bounds low:high (mm, default 80:250)")
    a(
        "--pop-size",
        type=bounded(
            int, minimum=4, maximum=1000, seconds=_pop_seconds, what="a population of {v:g} over 30 generations"
        ),
        default=None,
        help="population of the genetic search (default 30; path/segments 60)",
    )
    a(
        "--generations",
        type=bounded(int, minimum=1, maximum=1000, seconds=_gen_seconds, what="{v:g} generations of 30 designs"),
        default=None,
        help="generations (default 30; path or segments 80)",
    )
    a(
        "--seed",
        type=bounded(int, minimum=0, maximum=2**32 - 1),
        default=1,
        help="random seed of the search and the sampling (default 1)",
    )
    a(
        "--samples",
        type=bounded(int, minimum=2, maximum=10000, seconds=_samples_seconds, what="{v:g} samples of 8 candidates"),
        default=64,
        help="modulus samples for the probabilities (default 64)",
    )
    a(
        "--fem-check",
        type=bounded(int, minimum=0, maximum=16, seconds=_check_seconds, what="{v:g} FEM checks on the coarse mesh"),
        default=3,
        help="FEM-check this many of the best designs (0: none; default 3)",
    )
    a("--fem-mesh", choices=("tiny", "coarse", "default"), default="coarse", help="FEM mesh (default coarse)")
    a(
        "--fem-rounds",
        type=bounded(int, minimum=0, maximum=10, seconds=_rounds_seconds, what="{v:g} rounds of 3 FEM checks"),
        default=4,
        help="output-space-mapping rounds when the FEM misses (default 4)",
    )
    a("--scheduler", default=None, help="Dask scheduler tcp://host:port (default a LocalCluster)")
    a("--serial", action="store_true", help="run the FEM checks in this process")
    a("--cache", default=None, help="FEM cache folder (default $HEA_FEM_CACHE or ~/.cache/hea-toolkit/fem)")
    a("--out", required=True, help="design.json to write (the chosen design)")
    a("--json", action="store_true", help="print one JSON document")
    i.set_defaults(func=cmd_inverse)


def cmd_inverse(args) -> int:
    from actuator_design.inverse.run import run_request
    from hea_core.output import info, print_json

    _check_suffix(args.out, (".json",), "--out")
    opts = {k: getattr(args, k) for k in _INVERSE_OPTIONS}
    doc = run_request(
        opts, args.out, executor=args.scheduler or ("serial" if args.serial else "dask"), cache_dir=args.cache
    )
    if args.json:
        print_json(doc)
    else:
        for line in doc["summary"]:
            sys.stdout.write(line + "\n")
        info(f"wrote {args.out}")
    return 0


_INVERSE_OPTIONS = (
    "targets", "target_angle_deg", "at_kPa", "tip_mm", "tip_at_kPa", "path", "min_force_N", "force_at_kPa",
    "force_angle_deg", "max_volume_ml", "operating_pressure_kPa", "max_pressure_kPa", "payload_g", "payload_height_mm",
    "payload_at_kPa", "strength_fraction", "objective", "segments", "materials", "fits", "model_json", "turns",
    "wall_mm", "r_in_mm", "length_mm", "pop_size", "generations", "seed", "samples", "fem_check", "fem_mesh",
    "fem_rounds",
)  # fmt: skip
