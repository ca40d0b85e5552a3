"""Drive: run one of the paper's experiments on the digital hydraulic drive simulator."""

from __future__ import annotations

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from dash import ALL, Input, Output, State, dcc, html, no_update
from plotly.subplots import make_subplots

from control.scenarios.registry import SCENARIOS
from hea.app import ui
from hea.app.messages import error_line
from hea.app.services import drive as services
from hea_core import paper
from hea_core.errors import InputError

PATH = "/drive"
TITLE = "Drive"
DESCRIPTIONS = {
    "chirp": "Model-based open-loop pressure control of a 150-250 kPa chirp, 0 -> 1 Hz (simulation figure).",
    "chirp-mismatch": "Plant flow factors +8 % (HP) and +58 % (LP) over the controller's; identified from the log, "
    "then the chirp again with the corrected controller.",
    "position": "Switching position control (100 ms period, the chosen valve modulated by a schedule), each run from "
    "the depressurised state: statistics over runs to random targets with their own camera-noise seeds (the "
    "default 50 runs of 8 s take about 0.25 s of simulation, measured on 2 cores), or, with the runs field blank, "
    "the two fixed targets.",
    "loaded": "The switching control with a 10 g tip payload, beside the unloaded run.",
    "hysteresis": "Pressure staircases in different orders: the tip at equal pressure depends on the path.",
    "cascade": "PI position loop over the model-based pressure loop (no pressure sensor), vision feedback.",
    "fusion": "The cascade on the Kalman-fused estimate of delayed vision and the pressure model.",
}
# the names come from control's registry (tests/app/test_services.py: each has a description here)


def _design_options(state):
    opts = [{"label": "the paper's linear C_A = 3.3e11 Pa/m^3", "value": "paper"}]
    if state.demo_design_path.is_file():
        opts.append({"label": f"make demo's design ({state.demo_design_path})", "value": "demo"})
    if state.app_design_path.is_file():
        opts.append({"label": f"the Design page's design ({state.app_design_path})", "value": "app"})
    return opts


def layout(state):
    return html.Div(
        [
            html.H1("Drive: the digital hydraulic drive in simulation"),
            ui.section(
                "Scenario",
                html.Div(
                    [
                        ui.field(
                            "scenario",
                            dcc.Dropdown(
                                id="drv-scenario",
                                options=list(SCENARIOS),
                                value="chirp",
                                clearable=False,
                                style={"width": "200px"},
                            ),
                        ),
                        ui.field(
                            "actuator",
                            dcc.RadioItems(id="drv-design", options=_design_options(state), value="paper"),
                        ),
                        ui.field(
                            "simulated time per run",
                            ui.number_input("drv-duration", None, placeholder="default", width=170),
                            "s",
                        ),
                        html.Button("Run", id="drv-run", className="primary"),
                    ],
                    className="row",
                ),
                html.P(id="drv-description", className="note"),
                html.Div(id="drv-options", className="row"),
                ui.job_panel("drv-sim"),
                ui.message("drv-msg"),
            ),
            html.Div(id="drv-results"),
        ]
    )


def register(app, state):
    ui.register_job_poll(app, state.jobs, "drv-sim", "drv-msg")

    @app.callback(
        Output("drv-options", "children"), Output("drv-description", "children"), Input("drv-scenario", "value")
    )
    def _options(name):
        return [_option_field(opt) for opt in services.SCENARIO_OPTIONS.get(name, [])], DESCRIPTIONS.get(name, "")

    @app.callback(
        Output("drv-sim-job", "data"),
        Output("drv-sim-tick", "disabled"),
        Output("drv-msg", "children"),
        Input("drv-run", "n_clicks"),
        State("drv-scenario", "value"),
        State("drv-design", "value"),
        State("drv-duration", "value"),
        State({"type": "drv-opt", "key": ALL}, "value"),
        State({"type": "drv-opt", "key": ALL}, "id"),
    )
    def _run(_n, name, design, duration, values, ids):
        vals = {}
        for i, v in zip(ids or [], values or []):
            vals[i["key"]] = (bool(v) if isinstance(v, list) else v) if v is not None else None
        try:
            options = services.scenario_options(name, vals, duration)
            path = {"paper": None, "demo": state.demo_design_path, "app": state.app_design_path}[design or "paper"]
        except (InputError, KeyError) as exc:
            return (
                no_update,
                True,
                error_line(exc) if isinstance(exc, InputError) else "error: unknown actuator",
            )
        key = ("sim", name, str(path), duration, tuple(sorted(options.items())), _mtime(path))

        def job(progress):
            return services.simulate(name, path, duration, options, progress)

        return ui.start_job(state.jobs, name, job, cache_key=key)

    @app.callback(Output("drv-results", "children"), Input("drv-sim-done", "data"), prevent_initial_call=True)
    def _done(job_id):
        r = state.jobs.result(job_id)
        if r is None:
            return no_update
        doc, res = r
        return _results(doc, res)


def _option_field(opt):
    """One option's field: numbers as text (so "abc" gets a message, not a silent default), units in the
    label, what a blank field means as a hint."""
    oid = {"type": "drv-opt", "key": opt.key}
    if opt.kind == "bool":
        ctl = dcc.Checklist(id=oid, options=[{"label": "yes", "value": "yes"}], value=["yes"] if opt.default else [])
    elif opt.kind == "choice":
        ctl = dcc.Dropdown(
            id=oid, options=list(opt.choices), value=opt.default, clearable=False, style={"width": "120px"}
        )
    else:
        value = "" if opt.default is None else f"{opt.default:g}"
        ctl = ui.text_input(oid, value, width=110, placeholder=opt.blank or None, inputMode="decimal")
    hint = None
    if opt.kind == "int" and opt.high is not None:
        hint = f"{opt.low:g} to {opt.high:g}"
    if opt.blank:
        hint = (f"{hint}; " if hint else "") + f"blank: {opt.blank}"
    return ui.field(opt.label, ctl, opt.unit or None, hint)


def _shown(v):
    """A metric as one cell: lists and {level: value} maps joined, numbers to 6 digits."""
    if isinstance(v, dict):
        return "; ".join(f"{k}: {_shown(x)}" for k, x in v.items())
    if isinstance(v, list):
        return ", ".join(_shown(x) for x in v)
    if isinstance(v, float):
        return f"{v:.6g}"
    return v


def _mtime(path):
    try:
        return path.stat().st_mtime if path is not None else None
    except OSError:
        return None


def _results(doc, res):
    name = doc["scenario"]
    if "runs" in res.tables:
        return _statistics_results(doc, res)
    figs = _figures(name, res.log, res.tables)
    metrics = _metrics_table(doc)
    blocks = [
        ui.section(f"{name}: results (simulation)", *[ui.graph(f"drv-fig-{i}", f) for i, f in enumerate(figs)]),
    ]
    vs = _paper_table(doc)
    tables = []
    if vs is not None:
        tables += [html.H3("Against the paper's numbers"), ui.table("drv-paper", vs)]
    if "errors" in doc:
        tables += [
            html.H3("Position errors per desired point (paper: Table I)"),
            ui.table("drv-errors", pd.DataFrame(doc["errors"])),
        ]
    if "holds" in doc:
        tables += [html.H3("Tip at the end of each pressure level"), ui.table("drv-holds", pd.DataFrame(doc["holds"]))]
    tables += [
        html.H3("Every figure of hea control simulate --json"),
        html.P(doc.get("actuator", ""), className="note"),
        ui.table("drv-metrics", metrics, page_size=30),
    ]
    blocks.append(ui.section("Numbers", *tables))
    return blocks


def _metrics_table(doc):
    rows = [
        {"metric": k, "value": v if isinstance(v, (int, float, str, bool)) else _shown(v)}
        for k, v in doc.items()
        if k not in ("errors", "holds", "scenario")
    ]
    return pd.DataFrame(rows)


def statistics_rows(doc) -> pd.DataFrame:
    """The statistics of a ``repeats`` run as the page shows them: (quantity, simulation, paper)."""
    paper_errs = ", ".join(f"{e:g}" for e in doc["paper_final_error_mm"])
    settled = (doc["settled_final_error_mm_p50"], doc["settled_final_error_mm_p95"])
    rows = [
        ("runs (random targets, one noise seed each)", doc["repeats"], None),
        ("final position error, median (mm)", doc["final_error_mm_p50"], f"{paper_errs} (two runs)"),
        ("final position error, 95th percentile (mm)", doc["final_error_mm_p95"], None),
        ("settled fraction (no valve switch in the last 0.5 s)", doc["settled_fraction"], None),
        ("settled runs: final error, median (mm)", settled[0], None),
        ("settled runs: final error, 95th percentile (mm)", settled[1], None),
        ("tip ended inside the dead band (fraction)", doc["in_dead_band_fraction"], None),
        ("dead band (mm)", doc["threshold_mm"], None),
        ("tip step of one controller period near the targets (mm)", _shown(doc["tip_step_per_period_mm"]), None),
    ]
    return pd.DataFrame(rows, columns=["quantity", "simulation", "paper"])


def _statistics_results(doc, res):
    """A ``repeats`` run: median / p95 and the settled fraction, the noise model stated, the first runs."""
    runs = res.tables["runs"]
    n = doc["repeats"]
    notes = [html.P(f"Noise model: {doc['noise_model']}.", id="drv-noise-model", className="note")]
    notes.append(html.P(f"Modulation: {doc['modulation']}. Run time: {doc['sim_wall_s']:.2f} s.", className="note"))
    if doc.get("settling_by_luck"):
        step = float(np.median(doc["tip_step_per_period_mm"]))
        notes.append(
            html.P(
                f"One controller period moves the tip about {abs(step):.2g} mm, more than twice the "
                f"{doc['threshold_mm']:g} mm dead band: a run stops only by landing in the band by chance, so a "
                "small final error is luck, not resolution.",
                className="warning",
            )
        )
    if not doc.get("enough_runs_for_findings"):
        notes.append(html.P(f"{n} runs are too few for findings (50 or more).", className="warning"))
    blocks = [
        ui.section(
            f"{doc['scenario']}: statistics over {n} runs (simulation)",
            *notes,
            ui.table("drv-stats", statistics_rows(doc), page_size=20),
            ui.graph("drv-fig-hist", _fig_final_errors(runs, doc)),
            ui.graph("drv-fig-0", _fig_position(doc["scenario"], res.log)),
        ),
        ui.section(
            "Numbers",
            html.H3("Every run (download as CSV)"),
            ui.table("drv-runs", runs, page_size=10),
            html.H3("Every figure of hea control simulate --repeats N --json"),
            html.P(doc.get("actuator", ""), className="note"),
            ui.table("drv-metrics", _metrics_table(doc), page_size=40),
        ),
    ]
    return blocks


def _fig_final_errors(runs, doc):
    fig = go.Figure()
    err = runs["final_error_mm"].to_numpy(float)
    top = max(float(err.max()), doc["threshold_mm"]) * 1.05 + 1e-9
    bins = {"start": 0.0, "end": top, "size": top / 25}
    for label, sel, c in (
        ("settled", runs["settled"], ui.PALETTE[0]),
        ("still switching", ~runs["settled"], ui.PALETTE[3]),
    ):
        fig.add_trace(go.Histogram(x=err[sel.to_numpy()], xbins=bins, name=label, marker={"color": c}, opacity=0.8))
    fig.update_layout(barmode="overlay")
    for x, label, dash, where in (
        (doc["final_error_mm_p50"], "median", "solid", "top right"),
        (doc["final_error_mm_p95"], "95th percentile", "dash", "top left"),
        (doc["threshold_mm"], "dead band", "dot", "bottom right"),
    ):
        fig.add_vline(
            x=x, line={"color": "#111", "dash": dash, "width": 1}, annotation_text=label, annotation_position=where
        )
    ui.layout(
        fig,
        f"Final position error over {doc['repeats']} runs: median {doc['final_error_mm_p50']:.3g} mm, "
        f"p95 {doc['final_error_mm_p95']:.3g} mm, settled {doc['settled_fraction']:.0%} (simulation)",
        "final error, mean |target - tip| over the last 0.5 s (mm)",
        "runs",
        height=420,
    )
    return fig


def _paper_table(doc):
    name = doc["scenario"]
    rows = []
    if name == "chirp":
        rows = [
            ("shortest valve command (ms)", doc["min_command_ms"], paper.MIN_VALVE_COMMAND_S * 1e3),
            ("controller tolerance (kPa)", doc["tolerance_kPa"], paper.MBC_TOLERANCE_PA / 1e3),
            ("open-loop RMS pressure error (kPa)", doc["rms_error_kPa"], None),
        ]
    elif name == "chirp-mismatch":
        rows = [
            ("Kv_HP factor: identified / paper's", doc["identified_factor_hp"], paper.KV_HP_FACTOR),
            ("Kv_LP factor: identified / paper's", doc["identified_factor_lp"], paper.KV_LP_FACTOR),
            ("RMS error, presumed Kv (kPa)", doc["rms_error_before_kPa"], None),
            ("RMS error, identified Kv (kPa)", doc["rms_error_after_kPa"], None),
        ]
    elif "final_error_mm" in doc:
        errs = doc["final_error_mm"]
        rows = [
            (f"final position error, desired point {i + 1} (mm)", e, p * 1e3)
            for i, (e, p) in enumerate(zip(errs, paper.FINAL_ERRORS_M))
        ]
        if "valve_capacity_fraction" in doc:
            lo, hi = paper.MODULATION_RANGE
            rows.append(("valve capacity used (fraction)", doc["valve_capacity_fraction"], f"{lo:g}-{hi:g}"))
    if not rows:
        return None
    return pd.DataFrame(rows, columns=["quantity", "simulation", "paper"])


def _figures(name, log, tables):
    if name in ("chirp", "chirp-mismatch"):
        return [_fig_pressure(name, log)]
    if name == "hysteresis":
        return [_fig_hysteresis(log, tables.get("holds"))]
    return [_fig_position(name, log)]


def _fig_pressure(name, log):
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=[0.68, 0.32], vertical_spacing=0.06)
    phases = list(log.groupby("phase")) if "phase" in log else [("plant", log)]
    for i, (phase, g) in enumerate(phases):
        s = ui.decimate(len(g))
        fig.add_trace(
            go.Scatter(
                x=g["time_s"].iloc[s],
                y=g["pressure_kPa"].iloc[s],
                name=f"tube pressure ({phase})",
                line={"width": 1.2, "color": ui.PALETTE[i]},
            ),
            row=1,
            col=1,
        )
    g0 = phases[0][1]
    s = ui.decimate(len(g0))
    fig.add_trace(
        go.Scatter(
            x=g0["time_s"].iloc[s],
            y=g0["p_ref_kPa"].iloc[s],
            name="reference",
            line={"width": 1, "color": "#111", "dash": "dash"},
        ),
        row=1,
        col=1,
    )
    for col, sign, label, c in (("u_hp", 1, "u_HP", "#55a868"), ("u_lp", -1, "-u_LP", "#8172b3")):
        t, u = ui.changes(g0["time_s"].to_numpy(), g0[col].to_numpy())
        fig.add_trace(
            go.Scatter(
                x=t,
                y=sign * u,
                name=label + (f" ({phases[0][0]})" if "phase" in log else ""),
                line={"shape": "hv", "width": 1, "color": c},
            ),
            row=2,
            col=1,
        )
    ui.layout(fig, f"{name}: model-based open-loop pressure control (simulation)", "", "pressure (kPa)", height=520)
    fig.update_xaxes(title_text="time (s)", row=2, col=1)
    fig.update_yaxes(title_text="valve command", row=2, col=1, tickvals=[-1, 0, 1])
    return fig


def _fig_position(name, log):
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=[0.6, 0.4], vertical_spacing=0.07)
    keys = ["payload_kg", "run"] if "payload_kg" in log else ["run"]
    for i, (key, g) in enumerate(log.groupby(keys)):
        key = key if isinstance(key, tuple) else (key,)
        label = f"run {key[-1]}" + (f", payload {key[0] * 1e3:g} g" if len(key) > 1 else "")
        c = ui.PALETTE[i % len(ui.PALETTE)]
        s = ui.decimate(len(g))
        fig.add_trace(
            go.Scatter(
                x=g["time_s"].iloc[s], y=g["tip_y_mm"].iloc[s], name=f"tip y, {label}", line={"color": c, "width": 1.4}
            ),
            row=1,
            col=1,
        )
        fig.add_trace(
            go.Scatter(
                x=g["time_s"].iloc[s],
                y=g["target_mm"].iloc[s],
                name=f"target, {label}",
                line={"color": c, "dash": "dot", "width": 1},
                showlegend=False,
            ),
            row=1,
            col=1,
        )
        if name == "fusion" and "tip_y_fused_mm" in g:
            fig.add_trace(
                go.Scatter(
                    x=g["time_s"].iloc[s],
                    y=g["tip_y_fused_mm"].iloc[s],
                    name=f"fused estimate, {label}",
                    line={"color": c, "dash": "dash", "width": 1},
                ),
                row=1,
                col=1,
            )
        fig.add_trace(
            go.Scatter(
                x=g["time_s"].iloc[s],
                y=g["pressure_kPa"].iloc[s],
                name=f"pressure, {label}",
                line={"color": c, "width": 1},
                showlegend=False,
            ),
            row=2,
            col=1,
        )
    ui.layout(fig, f"{name}: tip position control (simulation; dotted: targets)", "", "tip y (mm)", height=540)
    fig.update_xaxes(title_text="time (s)", row=2, col=1)
    fig.update_yaxes(title_text="tube pressure (kPa)", row=2, col=1)
    return fig


def _fig_hysteresis(log, holds):
    fig = make_subplots(rows=1, cols=2, column_widths=[0.55, 0.45], horizontal_spacing=0.12)
    s = ui.decimate(len(log))
    fig.add_trace(
        go.Scatter(x=log["pressure_kPa"].iloc[s], y=log["tip_y_mm"].iloc[s], name="tip vs pressure", line={"width": 1}),
        row=1,
        col=1,
    )
    if holds is not None:
        fig.add_trace(
            go.Scatter(
                x=holds["pressure_kPa"],
                y=holds["tip_y_mm"],
                mode="markers",
                marker={"size": 8},
                name="end of each level",
                text=[f"level {v:g} kPa" for v in holds["level_kPa"]],
            ),
            row=1,
            col=1,
        )
    fig.add_trace(
        go.Scatter(x=log["time_s"].iloc[s], y=log["pressure_kPa"].iloc[s], name="pressure", line={"width": 1}),
        row=1,
        col=2,
    )
    fig.add_trace(
        go.Scatter(
            x=log["time_s"].iloc[s],
            y=log["p_ref_kPa"].iloc[s],
            name="reference",
            line={"width": 1, "dash": "dash", "color": "#111"},
        ),
        row=1,
        col=2,
    )
    ui.layout(
        fig,
        "System hysteresis (simulation; Prandtl-Ishlinskii, assumed weights)",
        "tube pressure (kPa)",
        "tip y (mm)",
        height=460,
    )
    fig.update_xaxes(title_text="time (s)", row=1, col=2)
    fig.update_yaxes(title_text="pressure (kPa)", row=1, col=2)
    return fig
