"""Rig: connect to the device (the emulator by default), run an experiment, watch it live, stop it."""

from __future__ import annotations

import plotly.graph_objects as go
from dash import Input, Output, State, dcc, html, no_update

from hea.app import ui
from hea.app.messages import error_line
from hea.app.services import rig as services
from hea_core.errors import HEAError

PATH = "/rig"
REFRESH_MS = 1500
MAX_POINTS = 600
TITLE = "Rig"
ESTOP_STYLE = {
    "position": "fixed",
    "top": "64px",
    "right": "24px",
    "zIndex": 1000,
    "background": "#c62828",
    "color": "white",
    "fontWeight": "bold",
    "fontSize": "18px",
    "padding": "14px 22px",
    "border": "3px solid #7f0000",
    "borderRadius": "8px",
}


def _choice(label: str, id_: str, options, value: str, width_px: int, **kw):
    dropdown = dcc.Dropdown(
        id=id_, options=list(options), value=value, clearable=False, style={"width": f"{width_px}px"}
    )
    return ui.field(label, dropdown, **kw)


def layout(state):
    return html.Div(
        [
            html.H1("Rig: the bench through its device"),
            html.Button("EMERGENCY STOP", id="rig-estop", style=ESTOP_STYLE),
            ui.section(
                "Device",
                html.Div(
                    [
                        ui.field(
                            "port", ui.text_input("rig-port", "emulator", width=220), hint="a serial port or emulator"
                        ),
                        _choice("camera", "rig-camera", services.CAMERAS, "ideal", 120, hint="the emulator's"),
                        html.Button("Connect", id="rig-connect"),
                    ],
                    className="row",
                ),
                html.P(
                    "The emulator runs the device's logic on control's drive model in real time (synthetic data: "
                    "seeded sensor noise, 10-bit ADC), with an ideal camera (tip y plus 0.1 mm noise) or a render "
                    "camera (frames of the tube, 400x300 px, that the host measures: the latest is shown with the "
                    "centreline measured on it); its tip rests on the load cell when the experiment chosen at "
                    "Connect is the force test.",
                    className="hint",
                ),
            ),
            ui.section(
                "Experiment",
                html.Div(
                    [
                        _choice("experiment", "rig-exp", services.EXPERIMENTS, "chirp", 200),
                        ui.field("duration", ui.number_input("rig-duration", 5.0, width=90), "s"),
                        html.Button("Start", id="rig-start"),
                        html.Button("Stop", id="rig-stop"),
                    ],
                    className="row",
                ),
            ),
            ui.message("rig-msg"),
            html.Div(id="rig-status", className="hint"),
            # a refresh slower than its own request: Dash drops a response overtaken by the next request, so a
            # loaded machine would otherwise never show one
            dcc.Interval(id="rig-tick", interval=REFRESH_MS),
            html.Div(
                [
                    ui.graph("rig-fig-p", height=320),
                    ui.graph("rig-fig-v", height=220),
                    ui.graph("rig-fig-tip", height=380),
                ]
            ),
            ui.section("Fault counters", html.Div(id="rig-counters")),
        ]
    )


def _figures(st: dict):
    s = st["series"]
    cut = ui.decimate(len(s["t_s"]), MAX_POINTS)
    s = {k: v[cut] for k, v in s.items()}
    t = s["t_s"]
    fp = go.Figure()
    fp.add_scatter(x=t, y=s["actuator_kPa"], name="actuator", line={"color": ui.colour("actuator", 0)})
    fp.add_scatter(x=t, y=s["supply_kPa"], name="supply", line={"color": ui.colour("supply", 1)})
    ui.layout(fp, "Pressures (device samples, tick means)", "time (s)", "pressure (kPa)", height=320)
    fv = go.Figure()
    fv.add_scatter(x=t, y=s["hp"], name="HP valve", line={"shape": "hv"})
    fv.add_scatter(x=t, y=[v * 0.9 for v in s["lp"]], name="LP valve (x0.9)", line={"shape": "hv"})
    ui.layout(fv, "Valve bits applied by the device", "time (s)", "open", height=220)
    ft = _frame_figure(st["frame"]) if "frame" in st else _tube_figure(st)
    return fp, fv, ft


def _tube_figure(st: dict):
    """The ideal camera: the tube drawn from the measured tip angle."""
    ft = go.Figure()
    if "centreline_mm" in st:
        c = st["centreline_mm"]
        ft.add_scatter(x=c["x"], y=c["y"], name="measured centreline (camera angle)", mode="lines")
        ft.add_scatter(x=[c["x"][-1]], y=[c["y"][-1]], name="tip", mode="markers", marker={"size": 10})
    ty = st.get("tip_y_mm")
    title = f"Tube from the camera (tip y {ty:.1f} mm)" if ty is not None else "Tube from the camera (no frame yet)"
    ui.layout(ft, title, "x along the straight tube (mm)", "y toward the bend (mm)", height=320)
    ft.update_yaxes(scaleanchor="x")
    return ft


def _frame_figure(f: dict):
    """The render camera: its latest frame with the centreline and tip the host measured on it (pixels)."""
    w, h = f["size_px"]
    ft = go.Figure()
    ft.add_trace(go.Image(source=f["src"], name="camera frame", hoverinfo="skip"))
    if f["centreline_px"]:
        u, v = zip(*f["centreline_px"])
        ft.add_scatter(
            x=u, y=v, name="measured centreline", mode="lines", line={"color": "#00e5ff", "width": 1.5}, opacity=0.9
        )
    if f.get("tip_px"):
        ft.add_scatter(x=[f["tip_px"][0]], y=[f["tip_px"][1]], name="measured tip", mode="markers", marker={"size": 11})
    what = "measured" if f["ok"] else f"not measured ({', '.join(f['flags']) or 'no tube found'})"
    ui.layout(ft, f"Camera frame {f['i']} at {f['t_s']:.2f} s, {what}", "u (px)", "v (px)", height=380)
    ft.update_xaxes(range=[-0.5, w - 0.5], showgrid=False)
    ft.update_yaxes(range=[h - 0.5, -0.5], showgrid=False, scaleanchor="x")
    return ft


def register(app, state):
    rig = services.live(state)

    @app.callback(
        Output("rig-msg", "children"),
        Input("rig-connect", "n_clicks"),
        Input("rig-start", "n_clicks"),
        Input("rig-stop", "n_clicks"),
        Input("rig-estop", "n_clicks"),
        State("rig-port", "value"),
        State("rig-exp", "value"),
        State("rig-duration", "value"),
        State("rig-camera", "value"),
        prevent_initial_call=True,
    )
    def _action(_c, _s, _p, _e, port, exp, duration, camera):
        from dash import ctx

        try:
            which = ctx.triggered_id
            if which == "rig-connect":
                fixture = "load-cell" if exp == "force-test" else "free"
                st = rig.connect((port or "emulator").strip(), fixture, camera or "ideal")
            elif which == "rig-start":
                st = rig.start(exp, float(duration or 5.0), state.db)
            elif which == "rig-stop":
                st = rig.stop()
            else:
                st = rig.estop()
                return "emergency stop: " + st["status"]
            return st["status"]
        except HEAError as exc:
            return error_line(exc)
        except (TypeError, ValueError) as exc:
            return f"bad value: {exc}"

    def build(st: dict):
        fp, fv, ft = _figures(st)
        counters = ui.key_values("rig-counters-table", st["counters"] or {"no run yet": ""})
        status = st["status"]
        res = st.get("result")
        if res and res.get("metrics"):
            m = res["metrics"]
            status += " | " + ", ".join(f"{k} {m[k]:.3g}" for k in ("rms_error_kPa", "final_error_mm") if k in m)
        return fp, fv, ft, status, counters

    rig.watch(build)

    @app.callback(
        Output("rig-fig-p", "figure"),
        Output("rig-fig-v", "figure"),
        Output("rig-fig-tip", "figure"),
        Output("rig-status", "children"),
        Output("rig-counters", "children"),
        Input("rig-tick", "n_intervals"),
    )
    def _live(_n):
        view = rig.view
        if view is None or view[0] == "error":
            empty = ui.empty_figure()
            return empty, empty, empty, (view[1] if view else "starting"), no_update
        return view
