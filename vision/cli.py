"""``hea vision calibrate | measure | render``."""

from __future__ import annotations

import sys
from pathlib import Path

from hea_core.cliargs import bounded, output_file
from hea_core.errors import InputError, ParameterError
from hea_core.tablefile import read_csv_table


def _pair(text: str, name: str, typ=float):
    try:
        a, b = (typ(v) for v in text.replace("x", ",").split(","))
    except ValueError:
        raise ParameterError(name, text, "two numbers, e.g. 9x6 or 70,50") from None
    return a, b


IMAGE_OUT = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm")
TABLE_OUT = (".csv", ".parquet")
JSON_OUT = (".json",)


def _check_suffix(path, allowed, option: str) -> None:
    """Refuse an output whose suffix no writer here supports, before any work is done."""
    if path is None:
        return
    suffix = Path(path).suffix
    if suffix.lower() not in allowed:
        raise InputError(
            f"{option}: unsupported format {suffix or '(no suffix)'!r}; expected one of {', '.join(allowed)}",
            file=path,
        )


def _bgr(text: str) -> tuple:
    try:
        bgr = tuple(int(v) for v in text.split(","))
    except ValueError:
        bgr = ()
    if len(bgr) != 3 or not all(0 <= v <= 255 for v in bgr):
        raise ParameterError("--color-bgr", text, "three integers 0-255, B,G,R, e.g. 40,110,230")
    return bgr


CALIBRATE_EXAMPLES = """examples:
  hea vision calibrate ../shared/data/opencv-chessboard/left*.jpg --pattern 9x6 --square-mm 25 --out cam.json
  hea vision calibrate board*.png --pattern 9x6 --square-mm 20 --reference clamp_view.png --out cam.json --json
A calibration whose RMS error exceeds 1 px, whose fx/fy is off 1 by more than 10 % or whose principal point
lies outside the image is refused (exit 2; --force writes it, marked): usually a wrong --pattern.
"""
MEASURE_EXAMPLES = """examples:
  hea vision measure frame.png --calib cam.json --base-mm 70,50 --axis-deg 0 --plane-offset-mm 20 --json
  hea vision measure run.mp4 --calib cam.json --base-mm 70,50 --axis-deg 0 --plane-offset-mm 20 --out track.csv
  hea vision measure frames/ --fps 60 --calib cam.json --base-mm 70,50 --axis-deg 0 --plane-offset-mm 20 \\
      --overlay first.png --out track.parquet
"""
RENDER_EXAMPLES = """examples:
  hea vision render --angle-deg 60 --out frame.png --truth truth.json --write-calib cam.json
  hea vision render --calib cam.json --angle-deg 90 --noise-dn 0 --jpeg-quality 0 --out clean.png --json
  hea vision render --centreline shape.csv --out bent.png      (x_m,y_m base frame or x_mm,y_mm board frame)
Images are synthetic (ray-cast) and say so in their ground truth; |angle| must stay below 360 deg.
"""


def _scene_bytes(supersample):
    from vision.render import scene_bytes

    return scene_bytes(800, 600, supersample)


def register(subparsers) -> None:
    import argparse

    raw = argparse.RawDescriptionHelpFormatter
    p = subparsers.add_parser(
        "vision",
        help="camera calibration, tube measurement, ground-truth renderer",
        description="Camera calibration, tube measurement, ground-truth renderer.",
    )
    sub = p.add_subparsers(dest="vision_command", metavar="SUBCOMMAND")

    c = sub.add_parser(
        "calibrate",
        help="calibrate the camera on chessboard images; write cam.json",
        epilog=CALIBRATE_EXAMPLES,
        formatter_class=raw,
    )
    c.add_argument("images", nargs="+", help="chessboard images")
    c.add_argument("--pattern", default="9x6", help="inner corners COLSxROWS (default 9x6)")
    c.add_argument(
        "--square-mm", type=bounded(above=0, maximum=1000, unit="mm"), default=25.0, help="square side, mm (default 25)"
    )
    c.add_argument("--reference", help="image giving the board pose (default: the first used view)")
    c.add_argument("--out", type=output_file(*JSON_OUT), required=True, help="calibration JSON to write")
    c.add_argument(
        "--reject-px",
        type=bounded(above=0, maximum=1000, unit="px"),
        default=1.0,
        help="drop views whose RMS reprojection error exceeds max(this, 3 x median) px",
    )
    c.add_argument("--fix-aspect", action="store_true", help="fx = fy (cv2.CALIB_FIX_ASPECT_RATIO)")
    c.add_argument(
        "--force",
        action="store_true",
        help="write a calibration that fails its checks (RMS > 1 px, fx/fy off 1 by > 10 %%, principal point "
        "outside the image), marked with its problems",
    )
    c.add_argument("--json", action="store_true", help="print the result as one JSON document")
    c.set_defaults(func=_calibrate)

    m = sub.add_parser(
        "measure",
        help="tip, bending angle and curvature from an image, a video or a folder",
        epilog=MEASURE_EXAMPLES,
        formatter_class=raw,
    )
    m.add_argument("source", help="image, video file or folder of images")
    m.add_argument("--calib", required=True, help="calibration JSON (hea vision calibrate)")
    m.add_argument("--base-mm", required=True, help="clamp position X,Y in board mm")
    m.add_argument(
        "--axis-deg",
        type=bounded(minimum=-360, maximum=360, unit="deg"),
        required=True,
        help="straight tube's direction, deg from board +x",
    )
    m.add_argument(
        "--plane-offset-mm",
        type=bounded(minimum=-1000, maximum=1000, unit="mm"),
        required=True,
        help="D: the tube's axis lies D mm in front of the board (plane z = -D)",
    )
    m.add_argument(
        "--length-mm",
        type=bounded(above=0, maximum=2000, unit="mm"),
        default=170.0,
        help="tube length, mm (default 170)",
    )
    m.add_argument(
        "--radius-mm",
        type=bounded(above=0, maximum=200, unit="mm"),
        default=8.0,
        help="tube outer radius, mm (default 8)",
    )
    g = m.add_mutually_exclusive_group()
    g.add_argument(
        "--color", help="tube HSV range H1,S1,V1:H2,S2,V2 (OpenCV: H 0-179); default: any strongly coloured pixel"
    )
    g.add_argument("--background", help="a frame without the tube; segment by difference from it")
    m.add_argument(
        "--fps",
        type=bounded(above=0, maximum=10000, unit="frames/s"),
        default=30.0,
        help="frame rate of a folder of images (default 30)",
    )
    m.add_argument("--out", type=output_file(*TABLE_OUT), help="track file for videos/folders: .csv or .parquet")
    m.add_argument(
        "--overlay",
        type=output_file(*IMAGE_OUT),
        help="PNG with centreline, arc and tip drawn (first frame for videos)",
    )
    m.add_argument("--json", action="store_true", help="print one JSON document (object or list)")
    m.set_defaults(func=_measure)

    r = sub.add_parser(
        "render",
        help="render a synthetic frame of the tube with its ground truth",
        epilog=RENDER_EXAMPLES,
        formatter_class=raw,
    )
    r.add_argument("--calib", help="calibration JSON; default: the synthetic rig's camera (vision.rig)")
    r.add_argument(
        "--angle-deg",
        type=bounded(unit="deg"),  # its range is the tube's (check_bend_angle, with the length)
        help="constant-curvature bending angle, deg",
    )
    r.add_argument(
        "--centreline", help="CSV centreline from clamp to tip: x_m,y_m (base frame) or x_mm,y_mm[,z_mm] (board frame)"
    )
    r.add_argument("--base-mm", help="clamp X,Y in board mm (default: the rig's 70,50)")
    r.add_argument(
        "--axis-deg",
        type=bounded(minimum=-360, maximum=360, unit="deg"),
        help="straight tube's direction (default: the rig's 0)",
    )
    r.add_argument(
        "--plane-offset-mm", type=bounded(minimum=-1000, maximum=1000, unit="mm"), help="D (default: the rig's 20)"
    )
    r.add_argument("--length-mm", type=bounded(above=0, maximum=2000, unit="mm"), default=170.0)
    r.add_argument("--radius-mm", type=bounded(above=0, maximum=200, unit="mm"), default=8.0)
    r.add_argument("--color-bgr", default="40,110,230", help="tube albedo B,G,R 0-255")
    r.add_argument(
        "--blur-px",
        type=bounded(minimum=0, maximum=50, unit="px"),
        default=0.8,
        help="Gaussian blur sigma, px (default 0.8)",
    )
    r.add_argument(
        "--noise-dn", type=bounded(minimum=0, maximum=255, unit="DN"), default=2.0, help="noise sigma, DN (default 2)"
    )
    r.add_argument(
        "--jpeg-quality",
        type=bounded(int, minimum=0, maximum=100),
        default=92,
        help="JPEG quality, 0 for none (default 92)",
    )
    r.add_argument(
        "--supersample",
        type=bounded(
            int,
            minimum=1,
            maximum=6,
            unit="rays per pixel per axis",
            memory=_scene_bytes,
            what="the rig's 800x600 image at {v:g}x{v:g} rays a pixel",
        ),
        default=3,
        help="rays per pixel per axis (default 3)",
    )
    r.add_argument("--seed", type=bounded(int, maximum=2**32 - 1), default=0)  # >= 0: vision.render.check_seed
    r.add_argument(
        "--out",
        type=output_file(*IMAGE_OUT),
        required=True,
        help="image to write (PNG keeps the JPEG round trip's pixels)",
    )
    r.add_argument("--truth", type=output_file(*JSON_OUT), help="ground-truth JSON to write")
    r.add_argument(
        "--write-calib", type=output_file(*JSON_OUT), help="also write the calibration used (e.g. the rig's) as JSON"
    )
    r.add_argument("--json", action="store_true", help="print the ground truth as one JSON document")
    r.set_defaults(func=_render)
    p.set_defaults(func=lambda args: (p.print_help(sys.stderr), 2)[1])


def _calibrate(args) -> int:
    import cv2

    from hea_core.output import info, print_json
    from vision.calibration import calibrate

    _check_suffix(args.out, JSON_OUT, "--out")
    pattern = _pair(args.pattern, "--pattern", int)
    flags = cv2.CALIB_FIX_ASPECT_RATIO if args.fix_aspect else 0
    calib = calibrate(args.images, pattern, args.square_mm, args.reference, reject_px=args.reject_px, flags=flags)
    used = sum(1 for v in calib.views if v["used"])
    if calib.problems:
        what = (
            f"calibration with pattern {pattern[0]}x{pattern[1]} ({used} of {len(calib.views)} views used) fails "
            f"its checks: {'; '.join(calib.problems)}. A wrong --pattern (it counts inner corners, e.g. 9x6) "
            "fits a sub-grid of the board"
        )
        if not args.force:
            raise InputError(what + "; nothing written (--force writes it anyway)")
        info(f"WARNING: {what}; written to {args.out} anyway (--force), with its problems recorded in the file")
    calib.save(args.out)
    if args.json:
        print_json({**calib.to_dict(), "out": str(args.out)})
    else:
        print(
            f"rms {calib.rms_px:.4f} px, fx {calib.fx:.2f} fy {calib.fy:.2f} px, principal point "
            f"({calib.principal_point[0]:.1f}, {calib.principal_point[1]:.1f}) px, {used} of "
            f"{len(calib.views)} views -> {args.out}"
        )
    info(f"calibration written to {args.out}")
    return 0


def _measure(args) -> int:
    from hea_core.output import info, print_json
    from vision.calibration import load_calibration
    from vision.measure import draw_overlay, measure
    from vision.video import is_image_path, read_image, track, write_track

    _check_suffix(args.overlay, IMAGE_OUT, "--overlay")
    _check_suffix(args.out, TABLE_OUT, "--out")
    calib = load_calibration(args.calib)
    base = _pair(args.base_mm, "--base-mm")
    bg = read_image(args.background) if args.background else None
    src = Path(args.source)
    kw = dict(color=args.color, background=bg)
    if src.is_file() and is_image_path(src):
        img = read_image(src)
        m = measure(
            img, calib, base, args.axis_deg, args.plane_offset_mm, args.length_mm, args.radius_mm, where=str(src), **kw
        )
        if args.overlay:
            _write_image(args.overlay, draw_overlay(img, m, calib, args.plane_offset_mm))
        if args.out:
            import pandas as pd

            from vision.video import COLUMNS

            d = m.to_dict()
            write_track(
                pd.DataFrame([{"frame": 0, "time_s": 0.0, **d, "flags": ";".join(d["flags"])}], columns=COLUMNS),
                args.out,
            )
        if args.json:
            print_json(m.to_dict())
        else:
            d = m.to_dict()
            print(
                f"tip ({d['tip_x_mm']}, {d['tip_y_mm']}) mm, angle {d['angle_deg']} deg, curvature "
                f"{d['curvature_1_per_m']} 1/m, arc {d['arc_length_mm']} mm, ok={d['ok']} "
                f"flags={','.join(d['flags']) or '-'}"
            )
        return 0
    df, ms, stats = track(
        src,
        calib,
        base,
        args.axis_deg,
        args.plane_offset_mm,
        args.length_mm,
        args.radius_mm,
        fps=args.fps,
        progress=not args.json,
        **kw,
    )
    if args.out:
        write_track(df, args.out)
    if args.overlay and ms:
        from vision.video import frames

        for _, _, img, _ in frames(src, args.fps):
            if img is not None:
                _write_image(args.overlay, draw_overlay(img, ms[0], calib, args.plane_offset_mm))
            break
    fps = stats["fps"]
    info(
        f"{stats['frames']} frames, {stats['ok_frames']} ok, "
        + (f"{fps:.1f} frames/s measured after the first frame" if fps else "no timing")
    )
    if args.json:
        print_json(
            [{"frame": int(r.frame), "time_s": float(r.time_s), **m.to_dict()} for r, m in zip(df.itertuples(), ms)]
        )
    else:
        print(f"{stats['frames']} frames, {stats['ok_frames']} ok" + (f" -> {args.out}" if args.out else ""))
    return 0


def _write_image(path, img, synthetic: dict | None = None) -> None:
    """Encode by suffix and write atomically; a ``synthetic`` dict (generator and parameters) is written
    into PNG text chunks or a JPEG comment (:func:`hea_core.imagetext.mark_synthetic`)."""
    import cv2

    from hea_core.atomic import write_bytes
    from hea_core.imagetext import mark_synthetic

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ok, buf = cv2.imencode(path.suffix or ".png", img)
    if not ok:
        raise InputError("cannot encode an image with this suffix", file=path)
    data = buf.tobytes()
    if synthetic is not None:
        meta = dict(synthetic)
        data = mark_synthetic(data, path.suffix or ".png", str(meta.pop("generator")), meta)
    write_bytes(path, data)


def _render(args) -> int:
    import json

    import numpy as np

    from hea_core.output import dumps, print_json
    from vision.calibration import load_calibration
    from vision.render import Scene, check_seed
    from vision.rig import Rig, check_bend_angle, synthetic_rig

    _check_suffix(args.out, IMAGE_OUT, "--out")
    _check_suffix(args.truth, JSON_OUT, "--truth")
    _check_suffix(args.write_calib, JSON_OUT, "--write-calib")
    check_seed(args.seed, "--seed")
    for name, v in (("--length-mm", args.length_mm), ("--radius-mm", args.radius_mm)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, v, "> 0")
    if not args.radius_mm < args.length_mm:
        raise ParameterError("--radius-mm", args.radius_mm, f"< --length-mm = {args.length_mm:g}")
    if args.angle_deg is not None:
        check_bend_angle(np.radians(args.angle_deg), args.length_mm, args.radius_mm, name="--angle-deg")
    rig0 = synthetic_rig()
    calib = load_calibration(args.calib) if args.calib else rig0.calib
    base = _pair(args.base_mm, "--base-mm") if args.base_mm else rig0.base_mm
    rig = Rig(
        calib,
        base,
        rig0.axis_deg if args.axis_deg is None else args.axis_deg,
        rig0.plane_offset_mm if args.plane_offset_mm is None else args.plane_offset_mm,
        args.length_mm,
        args.radius_mm,
        _bgr(args.color_bgr),
    )
    if (args.angle_deg is None) == (args.centreline is None):
        raise InputError("give exactly one of --angle-deg and --centreline")
    opts = dict(
        blur_px=args.blur_px,
        noise_dn=args.noise_dn,
        jpeg_quality=None if args.jpeg_quality == 0 else args.jpeg_quality,
        seed=args.seed,
        color_bgr=rig.color_bgr,
    )
    # the centreline file is read before the scene's ray map (seconds) is built
    P = None if args.centreline is None else _read_centreline(args.centreline, rig)
    scene = Scene(calib, args.supersample)
    if args.angle_deg is not None:
        P, T = rig.arc_centreline(np.radians(args.angle_deg))
        img, truth = scene.render(P, rig.radius_mm, tangents=T, **opts)
    else:
        img, truth = scene.render(P, rig.radius_mm, **opts)
    truth.update(
        {
            "generator": "hea vision render (vision.render, ray-cast)",
            "seed": args.seed,
            "image": str(args.out),
            "options": {k: v for k, v in opts.items() if k != "color_bgr"},
        }
    )
    shape = {"angle_deg": args.angle_deg} if args.angle_deg is not None else {"centreline": str(args.centreline)}
    _write_image(
        args.out,
        img,
        synthetic={
            "generator": truth["generator"],
            "seed": args.seed,
            **shape,
            "base_mm": list(rig.base_mm),
            "axis_deg": rig.axis_deg,
            "plane_offset_mm": rig.plane_offset_mm,
            "length_mm": rig.length_mm,
            "radius_mm": rig.radius_mm,
            "color_bgr": list(rig.color_bgr),
            "supersample": args.supersample,
            "options": truth["options"],
            "camera": calib.source or (str(args.calib) if args.calib else ""),
        },
    )
    if args.truth:
        from hea_core.atomic import write_text

        write_text(args.truth, dumps(truth) + "\n")
    if args.write_calib:
        calib.save(args.write_calib)
    if args.json:
        print_json(truth)
    else:
        print(json.dumps({k: truth[k] for k in ("tip_x_mm", "tip_y_mm", "angle_deg", "curvature_1_per_m")}))
    return 0


def _read_centreline(path, rig):
    import numpy as np
    import pandas as pd

    df = read_csv_table(path, "centreline", comment=None)
    for c in ("x_m", "y_m", "x_mm", "y_mm", "z_mm"):
        if c in df:
            v = pd.to_numeric(df[c], errors="coerce")
            bad = np.flatnonzero(v.isna().to_numpy() & df[c].notna().to_numpy())
            if bad.size:
                raise InputError(f"not a number: {df[c].iloc[bad[0]]!r}", file=path, row=int(bad[0]) + 2, column=c)
            df[c] = v
    if {"x_m", "y_m"} <= set(df.columns):
        x, y = df["x_m"].to_numpy(float), df["y_m"].to_numpy(float)
        P = rig.to_board(x, y)
    elif {"x_mm", "y_mm"} <= set(df.columns):
        z = df["z_mm"].to_numpy(float) if "z_mm" in df else np.full(len(df), -rig.plane_offset_mm)
        P = np.column_stack([df["x_mm"].to_numpy(float), df["y_mm"].to_numpy(float), z])
    else:
        raise InputError("expected columns x_m,y_m (base frame) or x_mm,y_mm[,z_mm] (board frame)", file=path)
    if len(P) < 2 or not np.all(np.isfinite(P)):
        bad = int(np.argmax(~np.all(np.isfinite(P), axis=1))) + 2 if len(P) else 1
        raise InputError("need >= 2 finite points", file=path, row=bad)
    return P
