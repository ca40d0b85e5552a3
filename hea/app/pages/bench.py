"""Bench: upload and validate bench files, the tests in the store, a test's curves."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import plotly.graph_objects as go
from dash import Input, Output, dcc, html, no_update

from hea.app import ui
from hea.app.messages import error_line
from hea.app.services import bench as services
from hea.app.services.store import store_counts
from hea_core.errors import InputError

PATH = "/bench"
TITLE = "Bench"


def layout(state):
    tests = pd.DataFrame(services.list_tests(state.db)["tests"])
    counts = {k: int((tests["kind"] == k).sum()) if len(tests) else 0 for k in ("force", "bending", "tensile")}
    return html.Div(
        [
            html.H1("Bench data"),
            html.P(
                [
                    f"Store {state.db}: {counts['force']} force and {counts['bending']} bending tests, "
                    f"{counts['tensile']} tensile tests. ",
                    "The bundled actuator tests are SYNTHETIC (data/bench, scripts/make_bench_reference.py, seed "
                    "20161); the tensile tests are real measurements (Soft Robotics Materials Database).",
                ],
                id="bench-store-info",
                className="lead",
            ),
            ui.section(
                "Upload bench files",
                ui.upload_box(
                    "bench-upload",
                    "CSV, LabVIEW LVM or TDMS bench files and SRMD tensile CSV; a sidecar <name>.yaml or .json "
                    "goes with its data file. Each file is validated as `hea bench ingest` does; a file with "
                    "any problem stores nothing.",
                ),
                dcc.Store(id="bench-upload-batch"),
                ui.job_panel("bench-ingest"),
                ui.message("bench-msg"),
                html.Div(id="bench-ingest-result"),
            ),
            ui.section(
                "Tests in the store",
                html.Div(
                    [
                        ui.field(
                            "material",
                            dcc.Dropdown(id="bench-f-material", multi=True, options=_opts(tests, "material")),
                        ),
                        ui.field(
                            "fiber turns",
                            dcc.Dropdown(id="bench-f-turns", multi=True, options=_opts(tests, "fiber_turns")),
                        ),
                        ui.field("kind", dcc.Dropdown(id="bench-f-kind", multi=True, options=_opts(tests, "kind"))),
                    ],
                    className="row filters",
                ),
                # filled by the table callback right after the page is on screen: the grid is the page's
                # heaviest part to draw, and the upload box should not wait for it
                html.Div(html.P("Loading the tests ...", className="note"), id="bench-tests-box"),
            ),
            ui.section(
                "A test's curves",
                ui.field(
                    "test",
                    dcc.Dropdown(
                        id="bench-test",
                        options=list(tests["test_id"]) if len(tests) else [],
                        value=_default_test(tests),
                        clearable=False,
                    ),
                ),
                ui.graph("bench-curves"),
                html.Div(id="bench-test-tables"),
            ),
        ]
    )


def _tests_box(df):
    if len(df):
        df = df.assign(source=[Path(s).name for s in df["source"]])
    note = html.P(f"{len(df)} tests shown (source: file name; full paths in `hea bench list`).", className="note")
    return [note, ui.table("bench-tests", df, page_size=10)]


def _opts(df, col):
    if not len(df):
        return []
    vals = sorted({v for v in df[col] if v is not None and not (isinstance(v, float) and math.isnan(v))}, key=str)
    return [{"label": str(v), "value": v} for v in vals]


def _default_test(tests):
    if not len(tests):
        return None
    act = tests[tests["kind"] == "force"]
    return str((act if len(act) else tests)["test_id"].iloc[0])


def register(app, state):
    ui.register_job_poll(app, state.jobs, "bench-ingest", "bench-msg")
    ui.register_upload_check(app, "bench-upload", "bench-upload-batch", "bench-msg")

    @app.callback(
        Output("bench-ingest-job", "data"),
        Output("bench-ingest-tick", "disabled"),
        Output("bench-msg", "children", allow_duplicate=True),
        Input("bench-upload-batch", "data"),
        prevent_initial_call=True,
    )
    def _start(batch):
        if not batch:
            return no_update, no_update, no_update
        try:
            b = state.uploads.save(batch["contents"], batch["names"])
        except InputError as exc:
            return no_update, True, error_line(exc)
        return ui.start_job(state.jobs, "ingest", _ingest_job, state, b)

    @app.callback(
        Output("bench-ingest-result", "children"),
        Output("bench-store-info", "children"),
        Input("bench-ingest-done", "data"),
        prevent_initial_call=True,
    )
    def _ingested(job_id):
        res = state.jobs.result(job_id)
        if res is None:
            return no_update, no_update
        rep = res["report"]
        rows = [
            {
                "file": f["path"],
                "status": f["status"],
                "tests": ", ".join(f["test_ids"]),
                "points": f["n_points"],
                "problems": len(f["problems"]) if f["status"] == "rejected" else 0,
                "first problem": f["problems"][0] if f["problems"] else "",
                "warnings": "; ".join(f.get("warnings", [])),
            }
            for f in rep["files"]
        ]
        problems = [p for f in rep["files"] if f["status"] == "rejected" for p in f["problems"]]
        out = [
            html.P(
                f"{rep['ingested']} ingested, {rep['duplicates']} already in the store, {rep['rejected']} rejected.",
                id="bench-ingest-summary",
                className="error" if rep["rejected"] else "ok",
            ),
        ]
        if res["message"]:
            out.append(html.P(res["message"], id="bench-ingest-message", className="error"))
        out.append(ui.table("bench-ingest-table", pd.DataFrame(rows)))
        if problems:
            out += [
                html.H3("Every problem (file:row)"),
                html.Ul([html.Li(p) for p in problems[:500]], id="bench-problems", className="problems"),
            ]
        counts = store_counts(state.db)
        info = (
            f"Store {state.db}: {counts['force']} force and {counts['bending']} bending tests, "
            f"{counts['tensile']} tensile tests."
        )
        return out, info

    @app.callback(
        Output("bench-tests-box", "children"),
        Output("bench-test", "options"),
        Input("bench-f-material", "value"),
        Input("bench-f-turns", "value"),
        Input("bench-f-kind", "value"),
        Input("bench-ingest-done", "data"),
    )
    def _tests(materials, turns, kinds, _done):
        df = pd.DataFrame(services.list_tests(state.db)["tests"])
        if len(df):
            if materials:
                df = df[df["material"].isin(materials)]
            if turns:
                df = df[df["fiber_turns"].isin(turns)]
            if kinds:
                df = df[df["kind"].isin(kinds)]
        return _tests_box(df), list(df["test_id"]) if len(df) else []

    @app.callback(
        Output("bench-curves", "figure"),
        Output("bench-test-tables", "children"),
        Output("bench-msg", "children", allow_duplicate=True),
        Input("bench-test", "value"),
        prevent_initial_call="initial_duplicate",
    )
    def _curves(test_id):
        if not test_id:
            return ui.empty_figure("No test selected."), [], ""
        try:
            doc, pts = services.show_test(state.db, test_id)
        except InputError as exc:
            return ui.empty_figure(), [], error_line(exc)
        if doc["test"]["kind"] == "tensile":
            fig = go.Figure(
                go.Scatter(
                    x=pts["strain"] * 100, y=pts["stress_Pa"] / 1e6, mode="lines", name=test_id, line={"width": 1.5}
                )
            )
            ui.layout(
                fig, f"{test_id}: uniaxial tension (real measurement)", "engineering strain (%)", "nominal stress (MPa)"
            )
            return fig, [html.H3("Summary (hea bench show --json)"), ui.key_values("bench-summary", doc["summary"])], ""
        return _actuator_figure(doc, pts), _actuator_tables(doc), ""


def _actuator_figure(doc, pts):
    col = doc["summary"]["value_column"]
    force = col == "force_N"
    scale, ylab = (1.0, "tip force (N)") if force else (180.0 / math.pi, "bending angle (deg)")
    t = doc["test"]
    fig = go.Figure()
    for i, (rep, g) in enumerate(pts.groupby("repeat")):
        c = ui.PALETTE[i % len(ui.PALETTE)]
        for d, dash in (("load", "solid"), ("unload", "dot")):
            s = g[g["direction"] == d]
            if s.empty:
                continue
            fig.add_trace(
                go.Scatter(
                    x=s["pressure_Pa"] / 1e3,
                    y=s[col] * scale,
                    mode="markers+lines",
                    name=f"repeat {rep} {d}",
                    marker={"size": 5, "color": c, "symbol": "circle" if d == "load" else "circle-open"},
                    line={"color": c, "dash": dash, "width": 1},
                    hovertemplate="%{x:.1f} kPa, %{y:.4g}<extra>" + f"repeat {rep} {d}</extra>",
                )
            )
    steps = pd.DataFrame(doc.get("steps", []))
    for d, dash in (("load", "solid"), ("unload", "dash")):
        s = steps[steps["direction"] == d] if len(steps) else steps
        if len(s):
            fig.add_trace(
                go.Scatter(
                    x=s["nominal_Pa"] / 1e3,
                    y=s["mean"] * scale,
                    error_y={"array": s["std"].fillna(0.0) * scale, "visible": True, "thickness": 1},
                    mode="lines",
                    name=f"{d}: mean over repeats (+-1 sd)",
                    line={"color": "#222", "dash": dash, "width": 2.5},
                )
            )
    syn = " SYNTHETIC" if t.get("synthetic") else ""
    title = f"{t['test_id']}: {t['material']}, {t['fiber_turns']} turns, {t['kind']} test{syn}"
    return ui.layout(fig, title, "pressure (kPa)", ylab, height=440)


def _actuator_tables(doc):
    steps = pd.DataFrame(doc.get("steps", []))
    return [
        html.H3("Summary (hea bench show --json, SI)"),
        ui.key_values("bench-summary", doc["summary"]),
        html.H3("Per step: mean, standard deviation and count over repeats (SI)"),
        ui.table("bench-steps", steps, page_size=10),
    ]


def _ingest_job(progress, state, batch):
    try:
        return services.ingest(
            state.db, batch.files, display_root=batch.folder, source_names=batch.source_names, progress=progress
        )
    finally:
        state.uploads.discard(batch.token)
