"""Materials: the paper's Figs. 2-4 and Shore table from the store, the conclusions, hyperelastic fits."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from dash import Input, Output, State, dcc, html, no_update
from plotly.subplots import make_subplots

from hea.app import ui
from hea.app.services import materials as services
from hea.app.services.store import store_fingerprint
from hea_core import paper

PATH = "/materials"
TITLE = "Materials"
TURNS = paper.CHOSEN_TURNS
ORDER = ("PUR", "TPE", "NR", "PDMS")
_BODY: dict = {}  # the last comparison's page body


def layout(state):
    tensile = services.tensile_tests(state.db)
    opts = [{"label": f"{t['material']} ({t['n_points']} points)", "value": t["test_id"]} for t in tensile]
    ids = [t["test_id"] for t in tensile]
    default = "SRMD:Dragon Skin 30" if "SRMD:Dragon Skin 30" in ids else (ids[0] if ids else None)
    return html.Div(
        [
            html.H1("Materials: comparison and hyperelastic fits"),
            dcc.Store(id="materials-start", data=0),
            ui.job_panel("materials-cmp"),
            ui.message("materials-msg"),
            html.Div(id="materials-cmp-body"),
            ui.section(
                "Hyperelastic fit of a tensile test",
                html.P(
                    "Real uniaxial pull-to-failure curves from the store (Soft Robotics Materials Database, "
                    "engineering strain and stress, cut after the highest stress). The fit is "
                    "`hea materials fit` on the same points: joint least squares, standard errors from the "
                    "Jacobian, Drucker stability over the fitted range.",
                    className="note",
                ),
                html.Div(
                    [
                        ui.field(
                            "tensile test",
                            dcc.Dropdown(id="mat-test", options=opts, value=default, clearable=False),
                            hint=None,
                        ),
                        ui.field(
                            "model",
                            dcc.Dropdown(
                                id="mat-model",
                                options=list(services.MODEL_NAMES),
                                value="yeoh",
                                clearable=False,
                            ),
                        ),
                        ui.field(
                            "terms (Yeoh, Ogden)", ui.number_input("mat-terms", 3, step=1, min=1, max=6, width=80)
                        ),
                        ui.field(
                            "residual",
                            dcc.RadioItems(
                                id="mat-residual", options=["relative", "absolute"], value="relative", inline=True
                            ),
                        ),
                        html.Button("Fit", id="mat-fit", className="primary"),
                    ],
                    className="row",
                ),
                ui.job_panel("mat-fitjob"),
                ui.message("mat-msg"),
                html.Div(id="mat-fit-body"),
                dcc.Download(id="mat-download"),
            ),
        ]
    )


def register(app, state):
    ui.register_job_poll(app, state.jobs, "materials-cmp", "materials-msg")
    ui.register_job_poll(app, state.jobs, "mat-fitjob", "mat-msg")

    @app.callback(
        Output("materials-cmp-job", "data"),
        Output("materials-cmp-tick", "disabled"),
        Output("materials-msg", "children"),
        Input("materials-start", "data"),
    )
    def _start(_):
        fn, kw = comparison_job(state)
        return ui.start_job(state.jobs, "comparison", fn, **kw)

    @app.callback(
        Output("materials-cmp-body", "children"), Input("materials-cmp-done", "data"), prevent_initial_call=True
    )
    def _show(job_id):
        c = state.jobs.result(job_id)
        if c is None:
            return no_update
        # the page of one comparison is the same every visit: build its figures and tables once
        hit = _BODY.get("body") if _BODY.get("of") is c else None
        if hit is None:
            hit = _comparison_body(c)
            _BODY.update(of=c, body=hit)
        return hit

    @app.callback(
        Output("materials-figtab-body", "children"),
        Input("materials-figtabs", "value"),
        State("materials-cmp-done", "data"),
        prevent_initial_call=True,
    )
    def _tab(key, job_id):
        c = state.jobs.result(job_id)
        return no_update if c is None else figure_tab(c, key)

    @app.callback(
        Output("mat-fitjob-job", "data"),
        Output("mat-fitjob-tick", "disabled"),
        Output("mat-msg", "children"),
        Input("mat-fit", "n_clicks"),
        Input("materials-start", "data"),
        State("mat-test", "value"),
        State("mat-model", "value"),
        State("mat-terms", "value"),
        State("mat-residual", "value"),
    )
    def _fit(_n, _start, test_id, model, terms, residual):
        if not test_id:
            return no_update, True, "error: no tensile test in the store"
        key = ("fit", str(state.db), test_id, model, terms, residual)
        return ui.start_job(
            state.jobs,
            f"{model} fit",
            lambda progress: services.fit_tensile(state.db, test_id, model, terms, residual, progress),
            cache_key=key,
        )

    @app.callback(Output("mat-fit-body", "children"), Input("mat-fitjob-done", "data"), prevent_initial_call=True)
    def _fitted(job_id):
        r = state.jobs.result(job_id)
        if r is None:
            return no_update
        return _fit_body(r)

    @app.callback(
        Output("mat-download", "data"),
        Input("mat-model-json", "n_clicks"),
        State("mat-fitjob-done", "data"),
        prevent_initial_call=True,
    )
    def _download(_n, job_id):
        r = state.jobs.result(job_id)
        if r is None:
            return no_update
        name = f"{r['fit']['model']}_model.json"
        return {"content": json.dumps(r["model_json"], indent=2) + "\n", "filename": name}


# ------------------------------------------------------------------------------------------ comparison
def comparison_job(state):
    """(function, cache_key=...) of the comparison job; the server starts it once at start-up too."""
    key = ("comparison", str(state.db), store_fingerprint(state.db))
    return (lambda progress: services.material_comparison(state.db, progress)), {"cache_key": key}


def _ordered(mats):
    mats = list(dict.fromkeys(mats))
    return [m for m in ORDER if m in mats] + sorted(m for m in mats if m not in ORDER)


def _comparison_body(c):
    act = c.actuator_tests
    n_syn = int(act["synthetic"].sum())
    parts = []
    if n_syn:
        parts.append(
            html.P(
                f"SYNTHETIC DATA: {n_syn} of {len(act)} actuator tests are synthetic (generated from the "
                "project's own models); they show what the analysis does, not what the paper's actuators did.",
                className="synthetic",
            )
        )
    parts.append(
        ui.section(
            "Conclusions (computed from the store)",
            html.Ul([html.Li(s) for s in c.conclusions], id="materials-conclusions"),
        )
    )
    # one figure a tab, drawn when its tab is first shown (:func:`figure_tab`): four Plotly figures drawn
    # at once were most of this page's load
    tabs = dcc.Tabs(
        id="materials-figtabs",
        value=FIGURES[0][0],
        children=[dcc.Tab(label=label, value=key) for key, label, _ in FIGURES],
    )
    parts.append(
        ui.section(
            "The paper's Figs. 2-4 from the store",
            tabs,
            html.Div(figure_tab(c, FIGURES[0][0]), id="materials-figtab-body"),
        )
    )
    shown = c.fit_table.copy()
    for col in ("mu_Pa", "mu_ci_low_Pa", "mu_ci_high_Pa", "shore_mu_Pa", "true_mu_Pa"):
        shown[col] = shown[col].astype(float) / 1e6
    shown = shown.rename(columns=lambda k: k.replace("_Pa", "_MPa"))
    parts.append(
        ui.section(
            "Shore A hardness, modulus estimates and fitted moduli (paper Table II)",
            html.P(
                "mu in MPa. Estimates from Shore A (Gent 1958, log-linear, BS 903); fitted: the actuator model "
                "on the loading plateaus, 95 % interval over repeats.",
                className="note",
            ),
            ui.table("materials-shore", c.shore_table),
            html.H3("All actuator-model fits (hea bench fit)"),
            ui.table("materials-fits", shown),
            html.H3("Per-test analysis"),
            ui.table("materials-analysis", c.analysis.drop(columns=["synthetic"], errors="ignore"), page_size=8),
        )
    )
    return parts


def figure_tab(c, key):
    """The graph of one figure tab of comparison ``c`` (built once a comparison and tab)."""
    cache = _BODY.setdefault("tabs", {})
    if cache.get("of") is not c:
        cache.clear()
        cache["of"] = c
    if key not in cache:
        make = next((f for k, _, f in FIGURES if k == key), None)
        if make is None:
            return html.P(f"no figure {key!r}", className="error")
        cache[key] = ui.graph(f"materials-{key}", make(c))
    return cache[key]


def _stats_load(c, tid):
    st = c.stats[tid]
    return st[st["direction"] == "load"].sort_values("step")


def _fig_force(c):
    act = c.actuator_tests
    f = act[(act["kind"] == "force") & (act["fiber_turns"] == TURNS)]
    fig = go.Figure()
    fits = {(g.material, g.kind): g for g in c.fits if g.fiber_turns == TURNS}
    for i, mat in enumerate(_ordered(f["material"])):
        col = ui.colour(mat, i)
        for tid in f[f["material"] == mat]["test_id"]:
            L = _stats_load(c, tid)
            fig.add_trace(
                go.Scatter(
                    x=L["nominal_Pa"] / 1e3,
                    y=L["mean"],
                    error_y={"array": L["std"].fillna(0.0), "visible": True},
                    mode="lines+markers",
                    name=f"{mat} ({tid})",
                    line={"color": col},
                    hovertemplate="%{x:.0f} kPa: %{y:.4g} N<extra>" + mat + "</extra>",
                )
            )
        g = fits.get((mat, "force"))
        if g is not None and g.mu_Pa is not None:
            o = np.argsort(g.pressure_Pa)
            fig.add_trace(
                go.Scatter(
                    x=np.asarray(g.pressure_Pa)[o] / 1e3,
                    y=np.asarray(g.predicted)[o],
                    mode="lines",
                    name=f"{mat} model, mu = {g.mu_Pa / 1e6:.3g} MPa",
                    line={"color": col, "dash": "dash", "width": 1},
                )
            )
    return ui.layout(fig, f"Force vs pressure, {TURNS} turns (paper Fig. 2)", "pressure (kPa)", "tip force (N)")


def _fig_bending(c):
    b = c.bend_top
    b = b[b["fiber_turns"] == TURNS] if len(b) else b
    fig = go.Figure()
    if len(b):
        b = b.set_index("material").loc[_ordered(b["material"])].reset_index()
        fig.add_trace(
            go.Bar(
                x=b["material"],
                y=np.degrees(b["mean"]),
                error_y={"array": np.degrees(b["std"]), "visible": True},
                marker_color=[ui.colour(m, i) for i, m in enumerate(b["material"])],
                hovertemplate="%{x}: %{y:.3g} deg<extra></extra>",
                name="bending",
            )
        )
        tops = ", ".join(f"{t:g}" for t in sorted(set(b["top_Pa"] / 1e3)))
    else:
        tops = "-"
    fig = ui.layout(
        fig,
        f"Bending at the top pressure ({tops} kPa), {TURNS} turns (paper Fig. 3)",
        "elastomer",
        "bending angle (deg)",
    )
    fig.update_layout(showlegend=False)
    return fig


def _fig_turns(c):
    fig = make_subplots(specs=[[{"secondary_y": True}]])
    for df, sec, col, label, scale in (
        (c.force_top, False, "#c44e52", "force (N)", 1.0),
        (c.bend_top, True, "#4c72b0", "bending (deg)", 180.0 / math.pi),
    ):
        if not len(df):
            continue
        p = df[df["material"] == "PDMS"].sort_values("fiber_turns")
        if p.empty:
            continue
        full = np.isclose(p["top_Pa"], p["declared_top_Pa"])
        fig.add_trace(
            go.Scatter(
                x=p["fiber_turns"][full],
                y=p["mean"][full] * scale,
                error_y={"array": p["std"][full] * scale, "visible": True},
                mode="lines+markers",
                name=f"PDMS {label}",
                line={"color": col},
            ),
            secondary_y=sec,
        )
        if (~full).any():
            fig.add_trace(
                go.Scatter(
                    x=p["fiber_turns"][~full],
                    y=p["mean"][~full] * scale,
                    mode="markers",
                    marker={"symbol": "circle-open", "size": 10, "color": col},
                    name=f"{label}: test stopped below the top pressure",
                    text=[f"stopped at {v / 1e3:g} kPa" for v in p["top_Pa"][~full]],
                    hovertemplate="%{text}<extra></extra>",
                ),
                secondary_y=sec,
            )
    ui.layout(
        fig,
        "PDMS: effect of fiber turns at the top pressure (paper Fig. 4)",
        "fiber turns over the length",
        "tip force (N)",
    )
    fig.update_yaxes(title_text="bending angle (deg)", secondary_y=True, showgrid=False, tickmode="auto")
    return fig


def _fig_residuals(c):
    fig = make_subplots(rows=1, cols=2, subplot_titles=("force fits", "bending fits"), horizontal_spacing=0.12)
    for j, (kind, scale) in enumerate((("force", 1.0), ("bending", 180.0 / math.pi)), start=1):
        for i, g in enumerate(x for x in c.fits if x.kind == kind and x.mu_Pa is not None):
            fig.add_trace(
                go.Scatter(
                    x=np.asarray(g.pressure_Pa) / 1e3,
                    y=(np.asarray(g.observed) - np.asarray(g.predicted)) * scale,
                    mode="markers",
                    marker={"size": 5, "color": ui.PALETTE[i % len(ui.PALETTE)]},
                    name=f"{g.material} {g.fiber_turns} {kind}",
                    legendgroup=kind,
                ),
                row=1,
                col=j,
            )
    ui.layout(
        fig, "Residuals (data - model) of each actuator-model fit", "pressure (kPa)", "force residual (N)", height=420
    )
    fig.update_xaxes(title_text="pressure (kPa)", row=1, col=2)
    fig.update_yaxes(title_text="bending residual (deg)", row=1, col=2)
    fig.update_layout(legend={"orientation": "v", "x": 1.02, "y": 1, "yanchor": "top", "font": {"size": 10}})
    fig.update_layout(margin={"r": 150})
    return fig


# ----------------------------------------------------------------------------------------------- fits
def _fit_body(r):
    f = r["fit"]
    data, curve, resid = r["data"], r["curve"], r["residuals"]
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=data["stretch"],
            y=data["nominal_stress_Pa"] / 1e6,
            mode="markers",
            marker={"size": 4, "color": "rgba(76,114,176,0.45)"},
            name="data (uniaxial)",
        )
    )
    fig.add_trace(
        go.Scatter(
            x=curve["stretch"],
            y=curve["nominal_stress_Pa"] / 1e6,
            mode="lines",
            name=f"{f['model']} fit",
            line={"color": "#c44e52", "width": 2.5},
        )
    )
    ui.layout(
        fig,
        f"{f['model']} fit ({f['residual']} residual), {f['n_points']} points",
        "stretch (-)",
        "nominal stress (MPa)",
    )
    rf = go.Figure(
        go.Scatter(
            x=resid["stretch"],
            y=100 * resid["relative_residual"],
            mode="markers",
            marker={"size": 4},
            name="relative residual",
        )
    )
    ui.layout(
        rf, "Relative residual (model - data) / max(|data|, 1 % of the largest)", "stretch (-)", "relative residual (%)"
    )
    rf.update_layout(showlegend=False)
    params = pd.DataFrame(
        [{"parameter": k, "value_SI": v, "std_error_SI": f["std_errors"].get(k)} for k, v in f["params"].items()]
    )
    metrics = pd.DataFrame([{"mode": m, **d} for m, d in f["metrics"].items()])
    st = r["stability"]
    unstable = pd.DataFrame(st.get("unstable", []))
    return [
        html.Div([ui.graph("mat-fit-fig", fig), ui.graph("mat-resid-fig", rf)], className="grid2"),
        html.Div(
            [
                html.Div(
                    [
                        html.H3("Parameters (Pa; Ogden: Ogden 1972 convention)"),
                        ui.table("mat-params", params),
                        html.P(f"initial shear modulus mu0 = {f['mu0_Pa'] / 1e3:.4g} kPa", id="mat-mu0"),
                        html.H3("Goodness of fit"),
                        ui.table("mat-metrics", metrics),
                    ]
                ),
                html.Div(
                    [
                        html.H3("Drucker stability"),
                        html.P(f["stability"], id="mat-stability", className="ok" if f["stable"] else "error"),
                        ui.table("mat-unstable", unstable)
                        if len(unstable)
                        else html.P("No unstable interval.", className="note"),
                        html.Ul([html.Li(w) for w in f["warnings"]], className="warnings") if f["warnings"] else None,
                        html.Button("Download model JSON", id="mat-model-json", className="primary"),
                        html.Small(" the {model, params} file `hea design --model-json` reads", className="hint"),
                    ]
                ),
            ],
            className="grid2",
        ),
    ]


#: the figure tabs: (key, tab label, builder); the first is drawn with the page
FIGURES = (
    ("fig2", "Fig. 2: force vs pressure", _fig_force),
    ("fig3", "Fig. 3: bending at the top pressure", _fig_bending),
    ("fig4", "Fig. 4: PDMS, effect of the turns", _fig_turns),
    ("residuals", "fit residuals", _fig_residuals),
)
