"""Design: sweep turns x materials x wall, the Pareto front, the choice, the chosen design and its files."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from dash import Input, Output, State, ctx, dcc, html, no_update

from hea.app import ui
from hea.app.messages import error_line
from hea.app.services import design as services
from hea.app.services import inverse as inverse_services
from hea.app.services.common import records
from hea_core.errors import HEAError, InputError
from hea_core.output import dumps

PATH = "/design"
TITLE = "Design"
DEFAULTS = {
    "materials": ["PUR", "TPE", "NR", "PDMS"],
    "turns": "0:400:20",
    "wall": "3",
    "r_in": "5",
    "length": "170",
    "pressure": "0:600:10",
    "op": 200.0,
    "payload": 30.0,
    "rule": "max-angle",
}


def _mesh_trace(name, vertices, faces, color, opacity):
    """One body of a 3-D view (vertices in mm, triangle faces) as a named, hoverable Mesh3d trace."""
    return go.Mesh3d(
        x=vertices[:, 0],
        y=vertices[:, 1],
        z=vertices[:, 2],
        i=faces[:, 0],
        j=faces[:, 1],
        k=faces[:, 2],
        color=color,
        opacity=opacity,
        flatshading=False,
        name=name,
        showlegend=True,
        hoverinfo="name",
    )


def layout(state):
    names = services.material_names()
    return html.Div(
        [
            html.H1("Design: sweep, Pareto front and the chosen design"),
            ui.section(
                "Sweep",
                html.Div(
                    [
                        ui.field(
                            "materials",
                            dcc.Checklist(id="des-materials", options=names, value=DEFAULTS["materials"], inline=True),
                        ),
                    ],
                    className="row",
                ),
                html.Div(
                    [
                        ui.field(
                            "fiber turns",
                            ui.text_input("des-turns", DEFAULTS["turns"]),
                            hint="start:stop:step or a list",
                        ),
                        ui.field("wall thickness", ui.text_input("des-wall", DEFAULTS["wall"], width=90), "mm"),
                        ui.field("inner radius", ui.text_input("des-rin", DEFAULTS["r_in"], width=90), "mm"),
                        ui.field("length", ui.text_input("des-length", DEFAULTS["length"], width=90), "mm"),
                        ui.field("pressures", ui.text_input("des-pressure", DEFAULTS["pressure"]), "kPa"),
                        ui.field(
                            "",
                            dcc.Checklist(id="des-stiff", options=["winding stiffening"], value=[]),
                        ),
                        html.Button("Run sweep", id="des-run", className="primary"),
                    ],
                    className="row",
                ),
                html.Div(
                    [
                        ui.field("operating pressure", ui.number_input("des-op", DEFAULTS["op"]), "kPa"),
                        ui.field("required payload", ui.number_input("des-payload", DEFAULTS["payload"]), "g"),
                        ui.field(
                            "choice rule",
                            dcc.Dropdown(
                                id="des-rule",
                                options=["max-angle", "max-force", "paper"],
                                value=DEFAULTS["rule"],
                                clearable=False,
                                style={"width": "160px"},
                            ),
                        ),
                    ],
                    className="row",
                ),
                ui.job_panel("des-sweep"),
                ui.message("des-msg"),
            ),
            dcc.Store(id="des-choice"),
            html.Div(id="des-results"),
            ui.section(
                "The chosen design",
                html.Div(id="des-choice-box"),
                # the 3-D view is built when its tab is first shown (and again for a new pressure or design): its
                # mesh is computed on the server, sent as some 10^4 triangles and drawn with WebGL
                dcc.Tabs(
                    id="des-views",
                    value="curves",
                    children=[
                        dcc.Tab(label="Bending and force vs pressure", value="curves", id="des-tab-curves"),
                        dcc.Tab(label="3-D view (mesh)", value="3d", id="des-tab-3d"),
                    ],
                ),
                html.Div(ui.graph("des-curves"), id="des-curves-view"),
                html.Div(
                    [
                        # in the layout from the start (a callback's input must exist); a choice sets its range
                        ui.field(
                            "pressure of the 3-D view",
                            dcc.Slider(
                                id="des-p3d",
                                min=0,
                                max=600,
                                value=None,
                                step=10,
                                tooltip={"placement": "bottom", "always_visible": False},
                            ),
                            "kPa",
                        ),
                        ui.graph("des-mesh"),
                        dcc.Store(id="des-mesh-drawn"),
                    ],
                    id="des-3d-view",
                    style={"display": "none"},
                ),
                html.Div(
                    [
                        html.Button("Compute design.json", id="des-make-json", className="primary"),
                        html.Small(
                            " the model tables the Drive page and `hea control simulate --design` read (bending, "
                            "force, volume and payload tables: several seconds, as `hea design choose`)",
                            className="hint",
                        ),
                    ],
                    className="row",
                ),
                ui.job_panel("des-json"),
                ui.message("des-json-msg"),
                html.Div(id="des-json-box"),
                html.Div(
                    [
                        html.Button("design.json", id="des-dl-json", disabled=True),
                        html.Button(
                            "STL in mm (bent at the 3-D view's pressure; zip, one body a file)", id="des-dl-stl"
                        ),
                        html.Button("GLB in metres (glTF's unit; named parts)", id="des-dl-glb"),
                        html.Button("Casting mould (STL in mm, zip)", id="des-dl-mould"),
                    ],
                    className="row buttons",
                ),
                dcc.Download(id="des-download"),
                ui.message("des-dl-msg"),
            ),
            _inverse_section(names),
        ]
    )


def register(app, state):
    _register_inverse(app, state)
    ui.register_job_poll(app, state.jobs, "des-sweep", "des-msg")
    ui.register_job_poll(app, state.jobs, "des-json", "des-json-msg")

    @app.callback(
        Output("des-sweep-job", "data"),
        Output("des-sweep-tick", "disabled"),
        Output("des-msg", "children"),
        Input("des-run", "n_clicks"),
        State("des-materials", "value"),
        State("des-turns", "value"),
        State("des-pressure", "value"),
        State("des-rin", "value"),
        State("des-wall", "value"),
        State("des-length", "value"),
        State("des-stiff", "value"),
    )
    def _run(_n, materials, turns, pressure, r_in, wall, length, stiff):
        args = (tuple(materials or ()), turns or "", pressure or "", r_in or "", wall or "", length or "", bool(stiff))
        if not args[0]:
            return no_update, True, "error: choose at least one material"

        def job(progress):
            return services.run_sweep(*args, progress=progress)

        label = f"sweep ({', '.join(args[0])}; turns {args[1]}; wall {args[4]} mm)"
        return ui.start_job(state.jobs, label, job, cache_key=("sweep",) + args)

    @app.callback(
        Output("des-results", "children"),
        Output("des-choice", "data"),
        Output("des-msg", "children", allow_duplicate=True),
        Input("des-sweep-done", "data"),
        Input("des-op", "value"),
        Input("des-payload", "value"),
        Input("des-rule", "value"),
        prevent_initial_call=True,
    )
    def _choose(job_id, op, payload, rule):
        df = state.jobs.result(job_id)
        if df is None:
            return no_update, no_update, no_update
        try:
            summary, choice = services.choose(df, op, payload, rule)
        except InputError as exc:
            return [], None, error_line(exc)
        token = state.objects.put({"choice": choice, "sweep": df})
        return _results(df, summary, choice), token, ""

    @app.callback(
        Output("des-choice-box", "children"),
        Output("des-curves", "figure"),
        Output("des-p3d", "max"),
        Output("des-p3d", "marks"),
        Output("des-p3d", "value"),
        Output("des-json-box", "children", allow_duplicate=True),
        Output("des-dl-json", "disabled", allow_duplicate=True),
        Input("des-choice", "data"),
        prevent_initial_call=True,
    )
    def _chosen(token):
        if not token:
            return [], ui.empty_figure(), no_update, no_update, None, [], True
        obj = state.objects.get(token, "chosen design")
        choice, df = obj["choice"], obj["sweep"]
        curves = services.design_curves(df, choice)
        ok = curves["status"].isin(["ok", "no-bending"])
        p_max = float(curves["pressure_Pa"][ok].max()) / 1e3 if ok.any() else 0.0
        p0 = min(float(choice["operating_pressure_Pa"]) / 1e3, p_max)
        contact = services.self_contact_Pa(curves)
        marks = {int(v): f"{v:g}" for v in np.linspace(0, p_max, 5).round(-1)}
        if contact is not None:
            marks = {k: v for k, v in marks.items() if abs(k - contact / 1e3) > 0.08 * p_max}
            marks[round(contact / 1e3, 1)] = {"label": "self-contact", "style": {"color": "#b30000"}}
        return _choice_box(choice), _fig_curves(curves, choice, contact), p_max, marks, p0, [], True

    @app.callback(
        Output("des-json-job", "data"),
        Output("des-json-tick", "disabled"),
        Output("des-json-msg", "children"),
        Input("des-make-json", "n_clicks"),
        State("des-choice", "data"),
        prevent_initial_call=True,
    )
    def _make_json(_n, token):
        if not token:
            return no_update, True, "error: run a sweep first"
        choice = state.objects.get(token, "chosen design")["choice"]
        key = ("design.json", json.dumps(records(pd.DataFrame([choice]))[0], sort_keys=True, default=str))
        return ui.start_job(
            state.jobs, "design.json", lambda progress: services.design_json(choice, progress=progress), cache_key=key
        )

    app.clientside_callback(
        "function(v) { var on = {display: 'block'}, off = {display: 'none'}; "
        "return v === '3d' ? [off, on] : [on, off]; }",
        Output("des-curves-view", "style"),
        Output("des-3d-view", "style"),
        Input("des-views", "value"),
    )

    @app.callback(
        Output("des-mesh", "figure"),
        Output("des-mesh-drawn", "data"),
        Output("des-dl-msg", "children", allow_duplicate=True),
        Input("des-p3d", "value"),
        Input("des-views", "value"),
        State("des-choice", "data"),
        State("des-mesh-drawn", "data"),
        prevent_initial_call="initial_duplicate",
    )
    def _mesh(p_kPa, view_tab, token, drawn):
        key = [token, p_kPa]
        if view_tab != "3d" or not token or p_kPa is None or drawn == key:
            return no_update, no_update, no_update
        try:
            d = services.chosen_design(state.objects.get(token, "chosen design")["choice"])
            view = services.mesh_view(d, float(p_kPa) * 1e3)
        except HEAError as exc:
            return ui.empty_figure(error_line(exc)), None, ""
        return _fig_mesh(view, d, float(p_kPa)), key, ""

    @app.callback(
        Output("des-json-box", "children"),
        Output("des-dl-json", "disabled"),
        Input("des-json-done", "data"),
        prevent_initial_call=True,
    )
    def _json_done(job_id):
        doc = state.jobs.result(job_id)
        if doc is None:
            return no_update, no_update
        path = services.write_design_json(doc, state.app_design_path)
        pl = doc.get("payload_limit") or {}
        rows = [
            {
                "quantity": "compliance C_A at the operating pressure (secant)",
                "value": doc["compliance_Pa_per_m3"],
                "unit": "Pa/m^3",
                "paper": 3.3e11,
            },
            {"quantity": "mass", "value": doc["mass_kg"] * 1e3, "unit": "g", "paper": None},
            {"quantity": "bore volume V0", "value": doc["bore_volume_m3"] * 1e6, "unit": "ml", "paper": None},
            {
                "quantity": "table ends at",
                "value": doc["tables"]["pressure_Pa"][-1] / 1e3,
                "unit": "kPa",
                "paper": None,
            },
        ]
        for k, v in pl.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                rows.append({"quantity": f"payload limit: {k}", "value": v, "unit": "", "paper": None})
        return [
            html.P(
                [
                    "design.json written to ",
                    html.Code(str(path)),
                    f" (table to {doc['pressure_limit']}); the Drive page and ",
                    html.Code(f"hea control simulate --design {path}"),
                    " use it.",
                ],
                className="ok",
            ),
            ui.table("des-json-table", pd.DataFrame(rows)),
        ], False

    @app.callback(
        Output("des-download", "data"),
        Output("des-dl-msg", "children", allow_duplicate=True),
        Input("des-dl-json", "n_clicks"),
        Input("des-dl-stl", "n_clicks"),
        Input("des-dl-glb", "n_clicks"),
        Input("des-dl-mould", "n_clicks"),
        State("des-choice", "data"),
        State("des-json-done", "data"),
        State("des-p3d", "value"),
        prevent_initial_call=True,
    )
    def _download(_a, _b, _c, _d, token, json_job, p_kPa):
        which = ctx.triggered_id
        if not token:
            return no_update, "error: run a sweep first"
        try:
            choice = state.objects.get(token, "chosen design")["choice"]
            d = services.chosen_design(choice)
            if which == "des-dl-json":
                doc = state.jobs.result(json_job)
                if doc is None:
                    return no_update, "error: design.json is still being computed"
                return {"content": dumps(doc) + "\n", "filename": "design.json"}, ""
            if which == "des-dl-mould":
                name, data = services.mesh_file(d, "stl", mould=True)
            else:
                fmt = "stl" if which == "des-dl-stl" else "glb"
                name, data = services.mesh_file(d, fmt, None if p_kPa is None else float(p_kPa) * 1e3)
        except HEAError as exc:
            return no_update, error_line(exc)
        return dcc.send_bytes(data, name), ""


def _results(df, summary, choice):
    fig = _fig_pareto(summary, choice)
    s = summary.copy()
    s["angle_op_deg"] = np.degrees(s["angle_op_rad"])
    s["volume_op_ml"] = s["volume_op_m3"] * 1e6
    s["wall_mm"] = s["wall_thickness_m"] * 1e3
    s["r_in_mm"] = s["r_in_m"] * 1e3
    s["length_mm"] = s["length_m"] * 1e3
    s["buckling_payload_g"] = s["buckling_payload_kg"] * 1e3
    cols = [
        "material",
        "fiber_turns",
        "wall_mm",
        "r_in_mm",
        "length_mm",
        "angle_op_deg",
        "force_op_N",
        "volume_op_ml",
        "compliance_op_Pa_per_m3",
        "buckling_payload_g",
        "in_model",
        "winding_fits",
        "payload_ok",
        "feasible",
        "pareto",
    ]
    counts = df["status"].value_counts().to_dict()
    return ui.section(
        "Pareto front at the operating pressure",
        html.P(
            f"{len(summary)} designs, {int(summary['feasible'].sum())} feasible, {int(summary['pareto'].sum())} on the "
            f"Pareto front (max angle, max force, min fill volume); {len(df)} points, status {counts}.",
            id="des-sweep-summary",
        ),
        ui.graph("des-pareto", fig),
        html.P(
            "The front is over three objectives: bending (max), blocked force (max) and fill volume (min: the "
            "valves fill a smaller volume faster). The blocked force is the straight tube's, p Q / L "
            "(actuator_design.force): it hardly depends on the elastomer or the turns, so the designs differ "
            "in bending and fill volume, plotted here on a log axis. Hover a point for its design.",
            className="note",
        ),
        html.H3("Every design (objectives at the operating pressure, constraints)"),
        ui.table("des-summary", s[cols], page_size=10),
    )


def _fig_pareto(summary, choice):
    """Bending against fill volume (the front's two objectives that differ between designs; the straight
    blocked force, the third, is nearly equal for all and is in the hover)."""
    fig = go.Figure()
    inf = summary[~summary["feasible"]]
    if len(inf):
        fig.add_trace(
            go.Scatter(
                x=inf["volume_op_m3"] * 1e6,
                y=np.degrees(inf["angle_op_rad"]),
                mode="markers",
                marker={"symbol": "x", "size": 6, "color": "#bbb"},
                name="infeasible",
                text=[_hover(r) for r in inf.to_dict(orient="records")],
                hovertemplate="%{text}<extra>infeasible</extra>",
            )
        )
    feas = summary[summary["feasible"]]
    for i, (mat, g) in enumerate(feas.groupby("material", sort=False)):
        col = ui.colour(mat, i)
        fig.add_trace(
            go.Scatter(
                x=g["volume_op_m3"] * 1e6,
                y=np.degrees(g["angle_op_rad"]),
                mode="markers",
                marker={
                    "size": np.where(g["pareto"], 11, 7),
                    "color": col,
                    "line": {"width": np.where(g["pareto"], 1.5, 0), "color": "#111"},
                },
                name=f"{mat} (outlined: Pareto front)",
                text=[_hover(r) for r in g.to_dict(orient="records")],
                hovertemplate="%{text}<extra>" + mat + "</extra>",
            )
        )
    fig.add_trace(
        go.Scatter(
            x=[choice["volume_op_m3"] * 1e6],
            y=[math.degrees(choice["angle_op_rad"])],
            mode="markers",
            marker={"symbol": "star", "size": 18, "color": "gold", "line": {"width": 1.5, "color": "#111"}},
            name=f"chosen ({choice['rule']}): {choice['material']}, {choice['fiber_turns']} turns",
            hovertemplate=_hover(choice) + "<extra>chosen</extra>",
        )
    )
    op = choice["operating_pressure_Pa"] / 1e3
    f = summary["force_op_N"]
    title = f"Designs at {op:g} kPa: bending vs fill volume (feasible: blocked force {f.min():.3g}-{f.max():.3g} N)"
    fig = ui.layout(fig, title, "fill volume at the operating pressure (ml)", "bending angle (deg)", height=480)
    fig.update_xaxes(type="log", dtick="D2")
    return fig


def _hover(r):
    return (
        f"{r['material']}, {int(r['fiber_turns'])} turns<br>wall {r['wall_thickness_m'] * 1e3:g} mm, r_in "
        f"{r['r_in_m'] * 1e3:g} mm, L {r['length_m'] * 1e3:g} mm<br>angle {math.degrees(r['angle_op_rad']):.1f} deg, "
        f"force {r['force_op_N']:.3f} N, fill {r['volume_op_m3'] * 1e6:.2f} ml<br>feasible {bool(r['feasible'])}, "
        f"Pareto {bool(r['pareto'])}"
    )


def _choice_box(choice):
    rows = [
        ("rule", choice["rule"], ""),
        ("material", choice["material"], ""),
        ("fiber turns", choice["fiber_turns"], ""),
        ("wall thickness", choice["wall_thickness_m"] * 1e3, "mm"),
        ("inner radius", choice["r_in_m"] * 1e3, "mm"),
        ("length", choice["length_m"] * 1e3, "mm"),
        ("bending at the operating pressure", math.degrees(choice["angle_op_rad"]), "deg"),
        ("blocked force at the operating pressure", choice["force_op_N"], "N"),
        ("fill volume at the operating pressure", choice["volume_op_m3"] * 1e6, "ml"),
        ("feasible designs in the sweep", choice["n_feasible"], ""),
        ("on the Pareto front", bool(choice["pareto"]), ""),
    ]
    df = pd.DataFrame(rows, columns=["quantity", "value", "unit"])
    return [html.P(choice["rule_text"], className="note"), ui.table("des-choice-table", df, page_size=20)]


def _fig_curves(curves, choice, contact_Pa=None):
    """Bending and blocked force against pressure; where the bend reaches a full turn (the tube touches
    itself, and the model beyond passes it through itself) a dashed line and the shaded rest say so."""
    from plotly.subplots import make_subplots

    ok = curves["status"].isin(["ok", "no-bending"])
    c = curves[ok]
    fig = make_subplots(specs=[[{"secondary_y": True}]])
    fig.add_trace(
        go.Scatter(
            x=c["pressure_Pa"] / 1e3,
            y=np.degrees(c["angle_rad"]),
            name="bending angle (deg)",
            line={"color": "#4c72b0"},
        ),
        secondary_y=False,
    )
    fig.add_trace(
        go.Scatter(
            x=c["pressure_Pa"] / 1e3,
            y=c["blocked_force_N"],
            name="blocked force, straight (N)",
            line={"color": "#c44e52"},
        ),
        secondary_y=True,
    )
    if contact_Pa is not None:
        pc = contact_Pa / 1e3
        fig.add_vrect(x0=pc, x1=float(c["pressure_Pa"].max()) / 1e3, fillcolor="#b30000", opacity=0.07, line_width=0)
        fig.add_vline(x=pc, line={"color": "#b30000", "dash": "dash", "width": 1.5})
        fig.add_annotation(
            x=pc,
            y=1.0,
            yref="paper",
            text=f"self-contact from {pc:.0f} kPa (360 deg):<br>beyond, the model passes the tube through itself",
            showarrow=False,
            xanchor="right",
            yanchor="top",
            align="right",
            font={"color": "#b30000", "size": 11},
        )
    bad = curves[~ok]
    title = f"{choice['material']}, {choice['fiber_turns']} turns: bending and force vs pressure"
    if len(bad):
        title += f" (model range ends: {bad['status'].iloc[0]} from {bad['pressure_Pa'].iloc[0] / 1e3:g} kPa)"
    ui.layout(fig, title, "pressure (kPa)", "bending angle (deg)", height=440)
    fig.update_yaxes(title_text="blocked force (N)", secondary_y=True, showgrid=False, tickmode="auto")
    return fig


def _fig_mesh(view, design, p_kPa):
    colours = {"tube": "#e8893a", "hoop fiber": "#333333", "strain-limiting fiber": "#1f5fa8"}
    fig = go.Figure()
    for name, (v, f) in view["parts"].items():
        fig.add_trace(_mesh_trace(name, v, f, colours.get(name, "#888"), 0.55 if name == "tube" else 1.0))
    title = f"Bent at {p_kPa:g} kPa: {math.degrees(view['angle_rad']):.1f} deg (mesh)"
    if view.get("self_contact"):
        # the mesh bends past a full turn: drawn as the model gives it, said plainly
        title += "<br><span style='color:#b30000'>past a full turn: a real tube touches itself here</span>"
    return _scene_layout(fig, title, 560, top=70 if view.get("self_contact") else 50)


def _scene_layout(fig, title, height, top=50):
    """The 3-D views' layout: the bending plane facing the viewer, equal axes in mm.

    The axes' ratio is given scaled to the longest extent: Plotly's ``aspectmode="data"`` scales the box to
    the extents' geometric mean, so a long, thin tube (170 x 100 x 16 mm) reached out of the view."""
    spans = [
        np.ptp(np.concatenate([np.asarray(t[a], dtype=float) for t in fig.data if t[a] is not None] or [[0.0]]))
        for a in ("x", "y", "z")
    ]
    longest = max(max(spans), 1e-9)
    ratio = dict(zip("xyz", (max(s / longest, 0.02) for s in spans)))
    fig.update_layout(
        template="plotly_white",
        title={"text": title, "x": 0.01, "font": {"size": 15}},
        height=height,
        margin={"l": 0, "r": 0, "t": top, "b": 0},
        legend={"orientation": "h", "y": -0.02},
        scene={
            "aspectmode": "manual",
            "aspectratio": ratio,
            "xaxis_title": "x (mm)",
            "yaxis_title": "y (mm)",
            "zaxis_title": "z (mm)",
            "camera": {"eye": {"x": 0.15, "y": -0.56, "z": 1.5}, "up": {"x": 0, "y": 1, "z": 0}},
        },
    )
    return fig


# --- the Inverse panel: targets in, candidate designs with their FEM check and probabilities out ------------
INVERSE_DEFAULTS = {
    "angle": "90",
    "at": "300",
    "force": "1",
    "force_angle": "0",
    "volume": "5",
    "payload": "",
    "payload_height": "",
    "payload_at": "",
    "segments": "1",
    "materials": ["TPE", "NR", "PDMS"],
    "fem": 2,
    "mesh": "coarse",
    "length": "80:250",
    "wall": "1.5:4",
    "r_in": "3:7",
}


def _inverse_section(names):
    d = INVERSE_DEFAULTS
    return ui.section(
        "Inverse design: from targets to a tube",
        html.P(
            "Give what the tube must do; the search (pymoo's mixed-variable genetic algorithm, then a scipy "
            "polish) proposes designs on the reduced model, scores them under the material's modulus "
            "uncertainty (the spread of the Shore-A relations) and checks the best by the FEM, as "
            "`hea design inverse` does. The chosen design's design.json goes to the Drive page.",
            className="note",
        ),
        html.Div(
            [
                ui.field("target angle", ui.text_input("inv-angle", d["angle"], width=80), "deg", hint="list"),
                ui.field("at", ui.text_input("inv-at", d["at"], width=80), "kPa", hint="one a target"),
                ui.field("blocked force at least", ui.text_input("inv-force", d["force"], width=70), "N"),
                ui.field(
                    "load cell met at",
                    ui.text_input("inv-force-angle", d["force_angle"], width=60),
                    "deg",
                    hint="0: held straight",
                ),
                ui.field("fill volume at most", ui.text_input("inv-volume", d["volume"], width=70), "ml"),
                ui.field(
                    "segments",
                    dcc.RadioItems(id="inv-segments", options=["1", "1-2", "1-3"], value=d["segments"], inline=True),
                ),
                ui.field("length bounds", ui.text_input("inv-length", d["length"], width=90), "mm"),
                ui.field("wall bounds", ui.text_input("inv-wall", d["wall"], width=80), "mm", hint=">= 1.5"),
                ui.field("inner radius bounds", ui.text_input("inv-rin", d["r_in"], width=80), "mm"),
            ],
            className="row",
        ),
        html.Div(
            [
                ui.field(
                    "payload to lift (optional)",
                    ui.text_input("inv-payload", d["payload"], width=70),
                    "g",
                    hint="the elastica, with self-weight",
                ),
                ui.field("to a tip height of", ui.text_input("inv-payload-h", d["payload_height"], width=70), "mm"),
                ui.field("at", ui.text_input("inv-payload-at", d["payload_at"], width=70), "kPa"),
            ],
            className="row",
        ),
        html.Div(
            [
                ui.field(
                    "materials", dcc.Checklist(id="inv-materials", options=names, value=d["materials"], inline=True)
                ),
                ui.field(
                    "",
                    dcc.Checklist(
                        id="inv-fits", options=["also the store's bench fits (95 % intervals)"], value=[], inline=True
                    ),
                ),
            ],
            className="row",
        ),
        html.Div(
            [
                ui.field(
                    "tip path (optional)",
                    dcc.Textarea(
                        id="inv-path",
                        placeholder="pressure_kPa, tip_x_mm, tip_y_mm (one point a line)",
                        style={"width": "330px", "height": "64px"},
                    ),
                ),
                ui.field("FEM check of the best", ui.number_input("inv-fem", d["fem"], step=1, width=70), "designs"),
                ui.field(
                    "FEM mesh",
                    dcc.RadioItems(id="inv-mesh", options=["tiny", "coarse", "default"], value=d["mesh"], inline=True),
                ),
                html.Button("Find designs", id="inv-run", className="primary"),
            ],
            className="row",
        ),
        ui.job_panel("inv"),
        ui.message("inv-msg"),
        html.Div(id="inv-results"),
    )


def _register_inverse(app, state):
    ui.register_job_poll(app, state.jobs, "inv", "inv-msg")

    @app.callback(
        Output("inv-job", "data"),
        Output("inv-tick", "disabled"),
        Output("inv-msg", "children"),
        Input("inv-run", "n_clicks"),
        State("inv-angle", "value"),
        State("inv-at", "value"),
        State("inv-force", "value"),
        State("inv-force-angle", "value"),
        State("inv-volume", "value"),
        State("inv-payload", "value"),
        State("inv-payload-h", "value"),
        State("inv-payload-at", "value"),
        State("inv-segments", "value"),
        State("inv-length", "value"),
        State("inv-wall", "value"),
        State("inv-rin", "value"),
        State("inv-materials", "value"),
        State("inv-fits", "value"),
        State("inv-path", "value"),
        State("inv-fem", "value"),
        State("inv-mesh", "value"),
        prevent_initial_call=True,
    )
    def _run(
        _n, angle, at, force, force_angle, volume, payload, payload_h, payload_at, segments, length, wall, r_in,
        materials, fits, path, fem, mesh,
    ):  # fmt: skip
        if not materials:
            return no_update, True, "error: choose at least one material"
        opts = {
            "target_angle_deg": angle or None,
            "at_kPa": at or None,
            "min_force_N": force or None,
            # a contact angle only with a force (0, the default, is the straight stop either way)
            "force_angle_deg": (force_angle or None) if force else None,
            "max_volume_ml": volume or None,
            "payload_g": payload or None,
            "payload_height_mm": payload_h or None,
            "payload_at_kPa": payload_at or None,
            "segments": segments,
            "length_mm": length or None,
            "wall_mm": wall or None,
            "r_in_mm": r_in or None,
            "materials": list(materials),
            "fem_check": int(fem or 0),
            "fem_mesh": mesh,
        }
        out = state.app_design_path
        executor = "dask" if opts["fem_check"] > 1 else "serial"

        db = state.db if fits else None

        def job(progress):
            return inverse_services.inverse(opts, out, path or "", executor=executor, progress=progress, fits_db=db)

        key = ("inverse", json.dumps(opts, sort_keys=True), path or "", bool(fits))
        return ui.start_job(state.jobs, "inverse design", job, cache_key=key)

    @app.callback(
        Output("inv-results", "children"),
        Input("inv-done", "data"),
        prevent_initial_call=True,
    )
    def _done(job_id):
        doc = state.jobs.result(job_id)
        if doc is None:
            return no_update
        try:
            view = inverse_services.chosen_view(doc["out"], max(t["pressure_kPa"] for t in _target_points(doc)) * 1e3)
        except HEAError as exc:
            view = {"error": error_line(exc)}
        return _inverse_results(doc, view)


def _target_points(doc):
    """Every target point of the answer: (pressure_kPa, x_mm, y_mm) of tips and the path; angles alone
    have no position and give (pressure_kPa, None, None)."""
    t = doc["targets"]
    pts = [{"pressure_kPa": a["pressure_kPa"], "x": None, "y": None} for a in t["angles"]]
    pts += [{"pressure_kPa": a["pressure_kPa"], "x": a["tip_x_mm"], "y": a["tip_y_mm"]} for a in t["tips"]]
    if t["path"]:
        p = t["path"]
        pts += [{"pressure_kPa": a, "x": b, "y": c} for a, b, c in zip(p["pressure_kPa"], p["tip_x_mm"], p["tip_y_mm"])]
    if t.get("min_force"):
        pts.append({"pressure_kPa": t["min_force"]["pressure_kPa"], "x": None, "y": None})
    return pts


def _inverse_results(doc, view):
    ch = doc["chosen"]
    fem = ch.get("fem") or {}
    rows = []
    for j, lab in enumerate(doc["target_labels"]):
        fe = (fem.get("errors") or [None] * (j + 1))[j] if fem else None
        rows.append(
            {"target or limit": lab, "model (of tolerance)": ch["model"]["target_errors"][j], "FEM (of tolerance)": fe}
        )
    for lab in doc["limit_labels"]:
        rows.append({"target or limit": lab, "model (of tolerance)": None, "FEM (of tolerance)": None})
    probs = ch.get("probabilities") or {}
    me = fem.get("model_error") or {}
    facts = [
        ("material", ch["material"], ""),
        (
            "segments",
            " + ".join(f"{s['kind']} {s['length_mm']:.1f} mm, {s['fiber_turns']} turns" for s in ch["segments"]),
            "",
        ),
        ("inner radius", ch["r_in_mm"], "mm"),
        ("wall", ch["wall_mm"], "mm"),
        ("blocked force (model)", ch["model"]["force_N"], "N"),
        ("fill volume (model)", ch["model"]["volume_ml"], "ml"),
        ("probability of meeting every target", probs.get("all"), f"{probs.get('n_samples', 0)} modulus samples"),
        ("largest wall strain", ch["strength"]["max_wall_strain_pct"], "%"),
        ("strength", ch["strength"]["verdict"], ""),
        (
            "model against the FEM, angle",
            None if me.get("largest_angle_rel") is None else 100 * me["largest_angle_rel"],
            "%",
        ),
        ("FEM mesh", fem.get("mesh"), ""),
    ]
    facts_df = pd.DataFrame(facts, columns=["quantity", "value", "unit"])
    return ui.section(
        "Inverse design: the answer",
        html.P(doc["verdict"], id="inv-verdict", className="ok" if doc.get("chosen_fem_confirmed") else "note"),
        html.P(f"Rule: {doc['rule']}.", className="note"),
        html.Div(
            [
                html.Div(
                    [ui.table("inv-chosen-targets", pd.DataFrame(rows)), ui.table("inv-chosen", facts_df, page_size=20)]
                ),
                ui.graph("inv-3d", _fig_inverse_3d(doc, view)),
            ],
            className="grid2",
        ),
        html.H3("Candidate designs (ranked: meeting every target in the model, then by probability)"),
        ui.table("inv-candidates", pd.DataFrame(inverse_services.candidate_rows(doc)), page_size=10),
        html.P(
            [
                "design.json written to ",
                html.Code(doc["out"]),
                "; the Drive page and ",
                html.Code(f"hea control simulate --design {doc['out']}"),
                " use it.",
            ],
            className="ok",
        ),
    )


def _fig_inverse_3d(doc, view):
    """The chosen design bent at the top target pressure, its model tip path over the ramp, the FEM's tips
    and the target points, in the mesh frame (mm; tip-frame curves shifted by r_o)."""
    fig = go.Figure()
    off = view.get("layer_offset_mm", doc["chosen"]["r_out_mm"])
    for name, (v, f) in (view.get("parts") or {}).items():
        fig.add_trace(
            _mesh_trace(name, v, f, "#e8893a" if name == "tube" else "#1f5fa8", 0.45 if name == "tube" else 1.0)
        )
    cur = doc["chosen"]["curves"]
    tp = cur["tip_path"]
    fig.add_trace(
        go.Scatter3d(
            x=tp["tip_x_mm"],
            y=[y + off for y in tp["tip_y_mm"]],
            z=[0.0] * len(tp["tip_x_mm"]),
            mode="lines",
            line={"color": "#4c72b0", "width": 6},
            name="tip path, model (0 to the top target pressure)",
        )
    )
    pts = [p for p in _target_points(doc) if p["x"] is not None]
    if pts:
        fig.add_trace(
            go.Scatter3d(
                x=[p["x"] for p in pts],
                y=[p["y"] + off for p in pts],
                z=[0.0] * len(pts),
                mode="markers",
                marker={"size": 5, "color": "#c44e52", "symbol": "diamond"},
                name="target tip points",
                text=[f"{p['pressure_kPa']:g} kPa" for p in pts],
            )
        )
    fem = doc["chosen"].get("fem") or {}
    fr = fem.get("responses") or {}
    fx, fy = [], []
    for r in fr.get("tip_m") or []:
        if r is not None:
            fx.append(r[0] * 1e3)
            fy.append(r[1] * 1e3 + off)
    if fr.get("path_m"):
        fx += [v * 1e3 for v in fr["path_m"][0]]
        fy += [v * 1e3 + off for v in fr["path_m"][1]]
    if fx:
        fig.add_trace(
            go.Scatter3d(
                x=fx,
                y=fy,
                z=[0.0] * len(fx),
                mode="markers",
                marker={"size": 4, "color": "#2ca02c"},
                name=f"FEM tip ({fem.get('mesh')} mesh)",
            )
        )
    title = f"Chosen: {doc['chosen']['material']} at {cur['layer_line']['pressure_kPa']:g} kPa, tip path on the targets"
    if view.get("error"):
        title += f" ({view['error']})"
    return _scene_layout(fig, title, 480)
