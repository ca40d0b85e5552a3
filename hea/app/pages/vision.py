"""Vision: a camera calibration (rig, JSON or chessboard images), a frame or a video, the measurement."""

from __future__ import annotations

import json
import os

import pandas as pd
import plotly.graph_objects as go
from dash import Input, Output, State, dcc, html, no_update

from hea.app import ui
from hea.app.messages import error_line, one_line
from hea.app.services import vision as services
from hea_core.errors import HEAError, InputError

PATH = "/vision"
TITLE = "Vision"
IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm"}
RIG = "rig"


def layout(state):
    r = services.rig()
    return html.Div(
        [
            html.H1("Vision: tip, angle and curvature from a calibrated camera"),
            dcc.Store(id="vis-calib", data=RIG),
            dcc.Store(id="vis-frame", data={"kind": "render", "angle_deg": 60.0, "seed": 0}),
            ui.section(
                "Camera",
                dcc.RadioItems(
                    id="vis-calsrc",
                    options=[
                        {
                            "label": "the synthetic rig's camera (vision.rig: 800x600, documented, not measured)",
                            "value": "rig",
                        },
                        {
                            "label": "upload a calibration JSON (hea vision calibrate --out) or chessboard images",
                            "value": "upload",
                        },
                    ],
                    value="rig",
                ),
                html.Div(
                    [
                        ui.upload_box(
                            "vis-cal-upload", "a calibration .json, or several chessboard images", multiple=True
                        ),
                        html.Div(
                            [
                                ui.field(
                                    "inner corners",
                                    ui.text_input("vis-pattern", "9x6", width=80),
                                    hint="columns x rows",
                                ),
                                ui.field("square", ui.number_input("vis-square", 25.0, width=90), "mm"),
                            ],
                            className="row",
                        ),
                    ],
                    id="vis-cal-box",
                    style={"display": "none"},
                ),
                dcc.Store(id="vis-cal-batch"),
                ui.job_panel("vis-caljob"),
                ui.message("vis-cal-msg"),
                html.Div(id="vis-cal-summary"),
                html.Button("Download calibration JSON", id="vis-cal-dl"),
                dcc.Download(id="vis-cal-download"),
            ),
            ui.section(
                "Frame or video",
                html.Div(
                    [
                        ui.field(
                            "render a synthetic frame of the rig at",
                            ui.number_input("vis-angle", 60.0, width=90),
                            "deg",
                        ),
                        ui.field("noise seed", ui.number_input("vis-seed", 0, step=1, width=70)),
                        html.Button("Render", id="vis-render"),
                        html.Span(" or ", className="or"),
                        ui.upload_box(
                            "vis-frame-upload", "an image, or a short video (any format OpenCV reads)", multiple=False
                        ),
                    ],
                    className="row",
                ),
                dcc.Store(id="vis-frame-batch"),
                html.Div(
                    [
                        ui.field(
                            "clamp position X,Y",
                            ui.text_input("vis-base", f"{r.base_mm[0]:g},{r.base_mm[1]:g}", width=100),
                            "board mm",
                        ),
                        ui.field("straight tube's direction", ui.number_input("vis-axis", r.axis_deg, width=80), "deg"),
                        ui.field(
                            "axis in front of the board",
                            ui.number_input("vis-offset", r.plane_offset_mm, width=80),
                            "mm",
                        ),
                        ui.field("tube length", ui.number_input("vis-length", r.length_mm, width=80), "mm"),
                        ui.field("tube radius", ui.number_input("vis-radius", r.radius_mm, width=70), "mm"),
                        ui.field("video frame rate", ui.number_input("vis-fps", 30.0, width=70), "1/s"),
                        html.Button("Measure", id="vis-measure", className="primary"),
                    ],
                    className="row",
                ),
                ui.job_panel("vis-meas"),
                ui.message("vis-msg"),
            ),
            html.Div(id="vis-results"),
        ]
    )


def register(app, state):
    ui.register_job_poll(app, state.jobs, "vis-caljob", "vis-cal-msg")
    ui.register_job_poll(app, state.jobs, "vis-meas", "vis-msg")
    ui.register_upload_check(app, "vis-cal-upload", "vis-cal-batch", "vis-cal-msg")
    ui.register_upload_check(app, "vis-frame-upload", "vis-frame-batch", "vis-msg")

    @app.callback(
        Output("vis-cal-box", "style"),
        Output("vis-calib", "data", allow_duplicate=True),
        Input("vis-calsrc", "value"),
        prevent_initial_call=True,
    )
    def _src(src):
        if src == "rig":
            return {"display": "none"}, RIG
        return {"display": "block"}, no_update

    @app.callback(
        Output("vis-calib", "data", allow_duplicate=True),
        Output("vis-caljob-job", "data"),
        Output("vis-caljob-tick", "disabled"),
        Output("vis-cal-msg", "children", allow_duplicate=True),
        Input("vis-cal-batch", "data"),
        State("vis-pattern", "value"),
        State("vis-square", "value"),
        prevent_initial_call=True,
    )
    def _cal_upload(batch, pattern, square):
        if not batch:
            return no_update, no_update, no_update, no_update
        try:
            b = state.uploads.save(batch["contents"], batch["names"])
        except InputError as exc:
            return no_update, no_update, True, error_line(exc)
        if len(b.files) == 1 and b.files[0].suffix.lower() == ".json":
            try:
                calib = services.calibration_from_file(b.files[0])
            except HEAError as exc:
                return no_update, no_update, True, _shown(error_line(exc), b)
            finally:
                state.uploads.discard(b.token)
            return state.objects.put(calib), no_update, True, ""
        try:
            pat = services.parse_pair(pattern, "pattern")
            pat = (int(pat[0]), int(pat[1]))
        except InputError as exc:
            state.uploads.discard(b.token)
            return no_update, no_update, True, error_line(exc)

        def job(progress):
            try:
                c = services.calibrate(b.files, pat, square, display_root=b.folder, progress=progress)
            except InputError as exc:
                # named by the user's file names, not the server's temporary folder
                raise InputError(_shown(one_line(exc), b)) from None
            finally:
                state.uploads.discard(b.token)
            return state.objects.put(c)

        jid, tick, msg = ui.start_job(state.jobs, "calibration", job)
        return no_update, jid, tick, msg

    @app.callback(
        Output("vis-calib", "data", allow_duplicate=True), Input("vis-caljob-done", "data"), prevent_initial_call=True
    )
    def _cal_done(job_id):
        tok = state.jobs.result(job_id)
        return tok if tok is not None else no_update

    @app.callback(Output("vis-cal-summary", "children"), Input("vis-calib", "data"))
    def _cal_summary(token):
        try:
            c = _calib(state, token)
        except InputError as exc:
            return html.P(error_line(exc), className="error")
        used = sum(1 for v in c.views if v.get("used"))
        rows = [
            ("source", c.source or "-", ""),
            ("image size", f"{c.image_size[0]} x {c.image_size[1]}", "px"),
            ("fx, fy", f"{c.fx:.2f}, {c.fy:.2f}", "px"),
            ("principal point", f"{c.principal_point[0]:.1f}, {c.principal_point[1]:.1f}", "px"),
            ("distortion k1, k2, p1, p2, k3", ", ".join(f"{v:.4g}" for v in c.dist_coeffs), ""),
            ("RMS reprojection error", f"{c.rms_px:.4f}", "px"),
            ("views used", f"{used} of {len(c.views)}" if c.views else "-", ""),
            ("board", f"{c.pattern[0]}x{c.pattern[1]} inner corners of {c.square_mm:g} mm", ""),
        ]
        out = [ui.table("vis-cal-table", pd.DataFrame(rows, columns=["quantity", "value", "unit"]), page_size=20)]
        if c.views:
            views = pd.DataFrame([{k: v for k, v in x.items() if not isinstance(v, (list, dict))} for x in c.views])
            out += [html.H3("Views"), ui.table("vis-views", views, page_size=8)]
        return out

    @app.callback(
        Output("vis-cal-download", "data"),
        Input("vis-cal-dl", "n_clicks"),
        State("vis-calib", "data"),
        prevent_initial_call=True,
    )
    def _cal_dl(_n, token):
        c = _calib(state, token)
        return {"content": json.dumps(c.to_dict(), indent=2) + "\n", "filename": "cam.json"}

    @app.callback(
        Output("vis-frame", "data", allow_duplicate=True),
        Output("vis-msg", "children", allow_duplicate=True),
        Input("vis-frame-batch", "data"),
        prevent_initial_call=True,
    )
    def _frame_upload(batch):
        if not batch:
            return no_update, no_update
        try:
            b = state.uploads.save(batch["contents"], batch["names"])
        except InputError as exc:
            return no_update, error_line(exc)
        path = b.files[0]
        kind = "image" if path.suffix.lower() in IMAGE_SUFFIXES else "video"
        return {"kind": kind, "upload": b.token, "name": path.name}, ""

    @app.callback(
        Output("vis-frame", "data", allow_duplicate=True),
        Input("vis-render", "n_clicks"),
        State("vis-angle", "value"),
        State("vis-seed", "value"),
        prevent_initial_call=True,
    )
    def _render(_n, angle, seed):
        return {"kind": "render", "angle_deg": angle, "seed": seed or 0}

    @app.callback(
        Output("vis-meas-job", "data"),
        Output("vis-meas-tick", "disabled"),
        Output("vis-msg", "children", allow_duplicate=True),
        Output("vis-results", "children", allow_duplicate=True),
        Input("vis-frame", "data"),
        Input("vis-calib", "data"),
        Input("vis-measure", "n_clicks"),
        State("vis-base", "value"),
        State("vis-axis", "value"),
        State("vis-offset", "value"),
        State("vis-length", "value"),
        State("vis-radius", "value"),
        State("vis-fps", "value"),
        prevent_initial_call="initial_duplicate",
    )
    def _measure(frame, token, _n, base, axis, offset, length, radius, fps):
        try:
            calib = _calib(state, token)
            params = {
                "base_mm": services.parse_pair(base, "base-mm"),
                "axis_deg": _num(axis, "axis-deg"),
                "plane_offset_mm": _num(offset, "plane-offset-mm"),
                "length_mm": _num(length, "length-mm"),
                "radius_mm": _num(radius, "radius-mm"),
            }
            fps = _num(fps, "fps")
            batch = state.uploads.get(frame["upload"]) if frame and frame.get("kind") in ("image", "video") else None
        except InputError as exc:
            # the last result goes too: a "measurement ok" left beside this error would describe other inputs
            return no_update, True, error_line(exc), []
        key = None
        if frame and frame.get("kind") == "render":
            key = ("vision", json.dumps(frame, sort_keys=True), token, json.dumps(params, sort_keys=True))
        # a render uses the chosen camera (as `hea vision render --calib`), the rig's when none is uploaded
        render_calib = None if token == RIG else calib

        def job(progress):
            return _measure_job(progress, frame, batch, calib, params, fps, render_calib)

        # the previous result is cleared while this one runs (and stays cleared if it fails)
        return *ui.start_job(state.jobs, "measurement", job, cache_key=key), []

    @app.callback(Output("vis-results", "children"), Input("vis-meas-done", "data"), prevent_initial_call=True)
    def _done(job_id):
        r = state.jobs.result(job_id)
        if r is None:
            return no_update
        return _results(r)


def _num(v, name):
    if v is None or v == "":
        raise InputError(f"parameter {name}: a number is needed", column=name)
    return float(v)


def _calib(state, token):
    if token == RIG:
        return services.rig().calib
    return state.objects.get(token, "calibration")


def _shown(line: str, batch) -> str:
    """A message naming an uploaded file by its name, as the CLI run beside the file names it."""
    return line.replace(str(batch.folder) + os.sep, "")


def _measure_job(progress, frame, batch, calib, params, fps, render_calib=None):
    kind = frame.get("kind") if frame else None
    out = {"kind": kind, "truth": None}
    if kind == "render":
        camera = "the rig's camera" if render_calib is None else "the uploaded calibration's camera"
        progress(None, f"rendering the tube at {frame['angle_deg']} deg with {camera} (ray-cast, 3x3 supersampling)")
        img, truth = services.render_frame(
            frame["angle_deg"], int(frame.get("seed") or 0), calib=render_calib, placement=params
        )
        out["truth"] = truth
        out["name"] = (
            f"rendered at {float(frame['angle_deg']):g} deg, seed {int(frame.get('seed') or 0)}, {camera} "
            f"({img.shape[1]}x{img.shape[0]} px)"
        )
        progress(None, "measuring")
        m, overlay = services.measure_image(img, calib, where="rendered frame", **params)
        out.update(measurement=m.to_dict(), overlay=overlay)
        return out
    if batch is None:
        raise InputError("no frame: render one or upload an image or a video")
    path = batch.files[0]
    out["name"] = path.name
    try:
        if kind == "image":
            m, overlay = services.measure_image(path, calib, where=path.name, **params)
            out.update(measurement=m.to_dict(), overlay=overlay)
        else:
            doc, df, stats, overlay = services.track_video(path, calib, fps=fps, progress=progress, **params)
            out.update(frames=doc, stats=stats, overlay=overlay)
    except InputError as exc:
        raise InputError(_shown(one_line(exc), batch)) from None
    return out


def _results(r):
    blocks = []
    title = f"Overlay: centreline (green), fitted arc (blue), tip (red) - {r['name']}"
    fig = (
        ui.image_figure(r["overlay"], title, height=620)
        if r.get("overlay") is not None
        else ui.empty_figure("no frame")
    )
    blocks.append(ui.section("Frame", html.P(f"frame: {r['name']}", id="vis-frame-name"), ui.graph("vis-overlay", fig)))
    if "measurement" in r:
        m = r["measurement"]
        rows = [
            {"quantity": "tip x", "unit": "board mm", "measured": m["tip_x_mm"]},
            {"quantity": "tip y", "unit": "board mm", "measured": m["tip_y_mm"]},
            {"quantity": "bending angle", "unit": "deg", "measured": m["angle_deg"]},
            {"quantity": "curvature", "unit": "1/m", "measured": m["curvature_1_per_m"]},
            {"quantity": "arc length", "unit": "mm", "measured": m["arc_length_mm"]},
        ]
        t = r.get("truth")
        if t:
            keys = ("tip_x_mm", "tip_y_mm", "angle_deg", "curvature_1_per_m", "arc_length_mm")
            for row, k in zip(rows, keys):
                row["truth (renderer)"] = t.get(k)
                row["error"] = None if row["measured"] is None or t.get(k) is None else row["measured"] - t[k]
        df = pd.DataFrame(rows)
        ok = "ok" if m["ok"] else "NOT ok: " + ", ".join(m["flags"])
        blocks.append(
            ui.section(
                "Measurement (hea vision measure --json)",
                html.P(
                    f"measurement {ok}" + (f"; flags: {', '.join(m['flags'])}" if m["flags"] and m["ok"] else ""),
                    id="vis-status",
                    className="ok" if m["ok"] else "error",
                ),
                ui.table("vis-measurement", df),
                html.P(
                    "Truth: the renderer's own ground truth of the same synthetic frame (a self-consistency check of "
                    "renderer and measurer, not a validation).",
                    className="note",
                )
                if t
                else None,
            )
        )
    if "frames" in r:
        df = pd.DataFrame(r["frames"])
        st = r["stats"]
        fig = go.Figure()
        ok = df["ok"].astype(bool)
        fig.add_trace(go.Scatter(x=df["time_s"], y=df["angle_deg"].where(ok), mode="lines+markers", name="angle (deg)"))
        ui.layout(fig, f"Per frame: {st['frames']} frames, {st['ok_frames']} ok", "time (s)", "bending angle (deg)")
        blocks.append(
            ui.section(
                "Per frame (hea vision measure VIDEO --json)",
                ui.graph("vis-track-fig", fig),
                ui.table("vis-frames", df, page_size=15),
                html.P(
                    f"{st['frames']} frames, {st['ok_frames']} ok; "
                    + (f"{st['fps']:.1f} frames/s measured after the first" if st.get("fps") else "no timing"),
                    className="note",
                ),
            )
        )
    return blocks
