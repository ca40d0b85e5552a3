"""Bench: upload and validate bench files, the tests in the store, a test's curves."""

from __future__ import annotations

import math
import threading
from pathlib import Path

import pandas as pd
import plotly.graph_objects as go
from dash import ALL, Input, Output, State, ctx, dcc, html, no_update

from hea.app import ui
from hea.app.messages import error_line
from hea.app.services import bench as services
from hea_core.errors import InputError

PATH = "/bench"
TITLE = "Bench"
#: ingests of this page run one at a time, in the order they were uploaded, so when the last of several
#: quick uploads is done the earlier ones are too and all of them are shown
_INGEST_LOCK = threading.Lock()
#: earlier uploads listed under the last one
MAX_EARLIER = 10
_RECENT_LOCK = threading.Lock()


def layout(state):
    tests = pd.DataFrame(services.list_tests(state.db)["tests"])
    return html.Div(
        [
            html.H1("Bench data"),
            html.P(_store_info(state, tests), id="bench-store-info", className="lead"),
            # the tests grid and the first curves are built once the upload box is on screen: with the first
            # layout, parsing AG Grid's and Plotly's bundles held the whole page (3.0 s cold, perf/RESULTS.md)
            ui.after_paint("bench-painted", "#bench-upload"),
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
                # re-draws the result while an earlier upload of a quick succession is still being ingested
                dcc.Interval(id="bench-earlier-tick", interval=500, disabled=True),
            ),
            ui.section(
                "Map a lab file's channels (sidecar)",
                html.P(
                    [
                        "A LabVIEW LVM/TDMS or CSV file whose channels are not bench columns (",
                        html.Code("Pressure (bar)"),
                        ", ",
                        html.Code("Load"),
                        ") is refused until a sidecar maps them. Upload the file here, pick a quantity and unit "
                        "for each channel, the material, turns and steps: the page writes the sidecar ",
                        html.Code("<name>.yaml"),
                        " (as ",
                        html.Code("hea bench sidecar FILE --map CHANNEL=COLUMN ..."),
                        ") and checks the file with it. Guide: ",
                        html.Code("docs/bench_files.md"),
                        ".",
                    ],
                    className="note",
                ),
                ui.upload_box("bench-map-upload", "one .lvm, .tdms or .csv file", multiple=False),
                dcc.Store(id="bench-map-batch"),
                dcc.Store(id="bench-map-file"),
                dcc.Store(id="bench-map-ingested"),
                ui.message("bench-map-msg"),
                html.Div(id="bench-map-form"),
                html.Div(id="bench-map-preview"),
                dcc.Download(id="bench-map-download"),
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
                html.Div(html.P("Loading the curves ...", className="note"), id="bench-curves-box"),
                html.Div(id="bench-test-tables"),
            ),
        ]
    )


def _store_info(state, tests):
    counts = {k: int((tests["kind"] == k).sum()) if len(tests) else 0 for k in ("force", "bending", "tensile")}
    return [
        f"Store {state.db}: {counts['force']} force and {counts['bending']} bending tests, "
        f"{counts['tensile']} tensile tests. ",
        "The bundled actuator tests are SYNTHETIC (data/bench, scripts/make_bench_reference.py, seed "
        "20161); the tensile tests are real measurements (Soft Robotics Materials Database).",
    ]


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
    ui.register_after_paint(app, "bench-painted")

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
        jid, tick, msg = ui.start_job(state.jobs, "ingest", _ingest_job, state, b)
        # kept on the server: of two uploads in quick succession the browser may drop the first call's
        # outputs (a newer call of the same callback supersedes it), and with them the first job's id
        with _RECENT_LOCK:
            state.recent_ingests = [*state.recent_ingests, jid][-(MAX_EARLIER + 1) :]
        return jid, tick, msg

    @app.callback(
        Output("bench-ingest-result", "children"),
        Output("bench-earlier-tick", "disabled"),
        Input("bench-ingest-done", "data"),
        Input("bench-earlier-tick", "n_intervals"),
        prevent_initial_call=True,
    )
    def _ingested(job_id, _n):
        res = state.jobs.result(job_id)
        if res is None:
            return no_update, True
        others = [j for j in reversed(state.recent_ingests) if j != job_id]
        pending = any(_running(state, j) for j in others)
        if ctx.triggered_id == "bench-earlier-tick" and pending:
            return no_update, False
        earlier = [_earlier(state, j) for j in others]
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
            out.append(
                html.P(
                    "A file refused for its channel names gets in with a sidecar: map its channels in the next "
                    "section (or hea bench sidecar; guide docs/bench_files.md).",
                    className="note",
                )
            )
            out += [
                html.H3("Every problem (file:row)"),
                html.Ul([html.Li(p) for p in problems[:500]], id="bench-problems", className="problems"),
            ]
        if any(earlier):
            out += [html.H3("Earlier uploads"), html.Ul([e for e in earlier if e], id="bench-earlier")]
        return out, not pending

    _register_map(app, state)

    @app.callback(
        Output("bench-tests-box", "children"),
        Output("bench-test", "options"),
        Output("bench-store-info", "children"),
        Output("bench-f-material", "options"),
        Output("bench-f-turns", "options"),
        Output("bench-f-kind", "options"),
        Input("bench-painted", "data"),
        Input("bench-f-material", "value"),
        Input("bench-f-turns", "value"),
        Input("bench-f-kind", "value"),
        # an upload's ingest and the sidecar form's ingest: the list shows what they stored at once
        Input("bench-ingest-done", "data"),
        Input("bench-map-ingested", "data"),
        prevent_initial_call=True,
    )
    def _tests(_painted, materials, turns, kinds, _done, _mapped):
        df = all_tests = pd.DataFrame(services.list_tests(state.db)["tests"])
        if len(df):
            if materials:
                df = df[df["material"].isin(materials)]
            if turns:
                df = df[df["fiber_turns"].isin(turns)]
            if kinds:
                df = df[df["kind"].isin(kinds)]
        options = [_opts(all_tests, c) for c in ("material", "fiber_turns", "kind")]
        return _tests_box(df), list(df["test_id"]) if len(df) else [], _store_info(state, all_tests), *options

    @app.callback(
        Output("bench-curves-box", "children"),
        Output("bench-test-tables", "children"),
        Output("bench-msg", "children", allow_duplicate=True),
        Input("bench-test", "value"),
        Input("bench-painted", "data"),
        prevent_initial_call=True,
    )
    def _curves(test_id, _painted):
        fig, tables, msg = _curves_of(test_id)
        return ui.graph("bench-curves", fig), tables, msg

    def _curves_of(test_id):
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
        progress(None, "waiting for the previous upload")
        with _INGEST_LOCK:
            res = services.ingest(
                state.db, batch.files, display_root=batch.folder, source_names=batch.source_names, progress=progress
            )
        res["names"] = [Path(f).name for f in batch.files]
        return res
    finally:
        state.uploads.discard(batch.token)


def _running(state, job_id) -> bool:
    st = state.jobs.status(job_id)
    return st is not None and st["state"] not in ("done", "error")


def _earlier(state, job_id):
    """One line for an earlier upload of this page: its files and what became of them."""
    st = state.jobs.status(job_id)
    if st is None:
        return None
    if st["state"] == "error":
        return html.Li(f"an upload stopped: {st['error']}", className="error")
    res = state.jobs.result(job_id) if st["state"] == "done" else None
    if res is None:
        return html.Li("an upload still being ingested (shown when it is done)")
    rep = res["report"]
    names = ", ".join(res.get("names", []))
    text = f"{names}: {rep['ingested']} ingested, {rep['duplicates']} already in the store, {rep['rejected']} rejected"
    if res["message"]:
        text += f" ({res['message']})"
    return html.Li(text, className="error" if rep["rejected"] else "ok")


def _register_map(app, state):
    """The sidecar form: upload one file, map its channels, write and check the sidecar, ingest."""
    ui.register_upload_check(app, "bench-map-upload", "bench-map-batch", "bench-map-msg")

    @app.callback(
        Output("bench-map-file", "data"),
        Output("bench-map-form", "children"),
        Output("bench-map-preview", "children", allow_duplicate=True),
        Output("bench-map-msg", "children", allow_duplicate=True),
        Input("bench-map-batch", "data"),
        prevent_initial_call=True,
    )
    def _mapupload(batch):
        if not batch:
            return no_update, no_update, no_update, no_update
        try:
            b = state.uploads.save(batch["contents"], batch["names"])
            info = services.inspect(b.files[0], display_root=b.folder)
        except InputError as exc:
            return None, [], [], error_line(exc)
        return {"token": b.token, "name": b.files[0].name}, _map_form(info), _inspect_preview(info), ""

    @app.callback(
        Output("bench-map-preview", "children"),
        Output("bench-map-msg", "children", allow_duplicate=True),
        Input("bench-map-write", "n_clicks"),
        State("bench-map-file", "data"),
        State({"type": "bench-map-q", "index": ALL}, "value"),
        State({"type": "bench-map-u", "index": ALL}, "value"),
        State({"type": "bench-map-q", "index": ALL}, "id"),
        State("bench-map-channels", "data"),
        State("bench-map-material", "value"),
        State("bench-map-turns", "value"),
        State("bench-map-steps", "value"),
        State("bench-map-steps-unit", "value"),
        prevent_initial_call=True,
    )
    def _write(_n, f, quantities, units, ids, channels, material, turns, steps, steps_unit):
        if not _n:  # Dash calls this when the form's button appears: only a click writes
            return no_update, no_update
        if not f:
            return no_update, "error: upload a file first"
        mapping = {}
        for q, u, i in zip(quantities, units, ids):
            ch = channels[i["index"]]
            mapping[ch] = None if q in (None, "", "ignore") else (q, (u or "").strip())
        try:
            b = state.uploads.get(f["token"])
            res = services.map_channels(
                b.files[0],
                mapping,
                material=material,
                fiber_turns=turns,
                steps=(steps, steps_unit or "kPa") if steps else None,
                display_root=b.folder,
            )
        except InputError as exc:
            return no_update, error_line(exc)
        return _map_preview(res, f["name"]), ""

    @app.callback(
        Output("bench-map-msg", "children", allow_duplicate=True),
        Output("bench-map-ingested", "data"),
        Input("bench-map-ingest", "n_clicks"),
        State("bench-map-file", "data"),
        prevent_initial_call=True,
    )
    def _ingest(_n, f):
        if not _n or not f:
            return no_update, no_update
        try:
            b = state.uploads.get(f["token"])
            with _INGEST_LOCK:
                res = services.ingest(state.db, [b.files[0]], display_root=b.folder, source_names=b.source_names)
        except InputError as exc:
            return error_line(exc), no_update
        rep = res["report"]
        line = f"{f['name']} with its sidecar: {rep['ingested']} ingested, {rep['duplicates']} already in the store"
        return res["message"] or line, {"file": f["name"], "ingested": rep["ingested"], "n": _n}

    @app.callback(
        Output("bench-map-download", "data"),
        Input("bench-map-dl", "n_clicks"),
        State("bench-map-file", "data"),
        prevent_initial_call=True,
    )
    def _download(_n, f):
        if not f:
            return no_update
        side = state.uploads.get(f["token"]).files[0].with_suffix(".yaml")
        if not side.exists():
            return no_update
        return {"content": side.read_text(), "filename": Path(f["name"]).with_suffix(".yaml").name}


def _guess(name: str, unit: str | None) -> tuple[str, str]:
    """A first guess of a channel's quantity and unit from its name and unit (the user checks it)."""
    low = name.lower()
    for q, words in (
        ("pressure", ("press", "druck", "pressão")),
        ("force", ("force", "load", "kraft")),
        ("angle", ("angle", "winkel")),
        ("tip_x", ("tip x", "tip_x", " x ")),
        ("tip_y", ("tip y", "tip_y", " y ")),
        ("time", ("time", "zeit", "x_value")),
    ):
        if any(w in low for w in words):
            units = services.MAP_QUANTITIES[q]
            return q, unit if unit in units else units[0]
    return "ignore", unit or ""


def _map_form(info):
    channels = [c["name"] for c in info["channels"]]
    rows = []
    steps_unit = "kPa"
    for i, c in enumerate(info["channels"]):
        q, u = _guess(c["name"], c.get("unit"))
        if q == "pressure":
            steps_unit = u  # the steps are usually declared in the pressure channel's unit
        rows.append(
            html.Div(
                [
                    html.Code(c["name"], className="flabel", style={"minWidth": "220px"}),
                    dcc.Dropdown(
                        id={"type": "bench-map-q", "index": i},
                        options=["ignore", *services.MAP_QUANTITIES],
                        value=q,
                        clearable=False,
                        style={"width": "140px"},
                    ),
                    ui.text_input({"type": "bench-map-u", "index": i}, u, width=80),
                    html.Small(f"unit in the file: {c.get('unit') or '-'}; {c['samples']} samples", className="hint"),
                ],
                className="row",
            )
        )
    return [
        dcc.Store(id="bench-map-channels", data=channels),
        html.H3(f"{Path(info['path']).name}: {len(channels)} channels -> quantity and unit"),
        *rows,
        html.Div(
            [
                ui.field("material", ui.text_input("bench-map-material", "", width=110)),
                ui.field("fiber turns", ui.number_input("bench-map-turns", None, step=1, width=90)),
                ui.field("steps START:STOP:STEP", ui.text_input("bench-map-steps", "", width=120)),
                ui.field(
                    "steps unit",
                    dcc.Dropdown(
                        id="bench-map-steps-unit",
                        options=list(services.MAP_QUANTITIES["pressure"]),
                        value=steps_unit,
                        clearable=False,
                        style={"width": "90px"},
                    ),
                ),
                html.Button("Write sidecar and check", id="bench-map-write", className="primary"),
            ],
            className="row",
        ),
    ]


def _inspect_preview(info):
    b = info.get("bench") or {}
    verdict = (
        "ingestible as it is"
        if b.get("ingestible")
        else f"not ingestible as it is: {b['problems'][0]}"
        if b.get("problems")
        else ""
    )
    return [
        html.H3("First rows as written (check the decimal separator)"),
        html.Pre("\n".join(info.get("first_rows") or []), id="bench-map-rows"),
        html.P(verdict, className="ok" if b.get("ingestible") else "error"),
    ]


def _map_preview(res, name):
    b = res["bench"] or {}
    ok = bool(b.get("ingestible"))
    what = (
        ", ".join(f"{t['test_id']} ({t['kind']}, {t['n_points']} points)" for t in b.get("tests", []))
        if ok
        else f"{b.get('n_problems', 0)} problem(s); first: {(b.get('problems') or [''])[0]}"
    )
    return [
        html.H3(f"Sidecar of {name}"),
        html.Pre(res["yaml"], id="bench-map-yaml"),
        html.P(
            ("ingestible with this sidecar: " if ok else "not ingestible yet: ") + what,
            id="bench-map-verdict",
            className="ok" if ok else "error",
        ),
        html.Div(
            [
                html.Button("Ingest with this sidecar", id="bench-map-ingest", className="primary", disabled=not ok),
                html.Button("Download the sidecar (.yaml)", id="bench-map-dl"),
            ],
            className="row buttons",
        ),
    ]
