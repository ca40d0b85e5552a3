"""Building blocks the pages share: tables with CSV export, figures with units, job progress, uploads."""

from __future__ import annotations

import base64
import json
import math

import dash_ag_grid as dag
import numpy as np
import pandas as pd
import plotly.graph_objects as go
from dash import MATCH, ClientsideFunction, Input, Output, State, dcc, html, no_update

#: colours of the paper's four elastomers (and others), the same on every page
MATERIAL_COLOURS = {"PUR": "#4c72b0", "TPE": "#dd8452", "NR": "#55a868", "PDMS": "#c44e52"}
PALETTE = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c", "#ccb974"]
GRAPH_CONFIG = {
    "displaylogo": False,
    "toImageButtonOptions": {"format": "png", "scale": 2},
    "modeBarButtonsToRemove": ["lasso2d", "select2d"],
}


def colour(name: str, i: int = 0) -> str:
    return MATERIAL_COLOURS.get(str(name), PALETTE[i % len(PALETTE)])


def _cell(v):
    if isinstance(v, (list, tuple)):
        return "; ".join(str(x) for x in v)
    if isinstance(v, dict):
        return json.dumps(v)
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if v is pd.NA:
        return None
    return v


#: a column's width from its text: pixels a character of the grid's 14 px sans-serif (Arial's and Liberation
#: Sans' digits are 7.8 px, lower-case letters 3-8 px), the cell's padding (16 px a side) and, in the header,
#: the filter icon
CHAR_PX, CELL_PAD_PX, HEADER_ICONS_PX = 7.8, 34, 32
MIN_WIDTH_PX, MAX_WIDTH_PX = 70, 900
#: header height of one line of text, and each further line of a wrapped header
HEADER_PX, HEADER_LINE_PX = 34, 17


def shown_text(v, digits: int) -> str:
    """``v`` as the tables show it: assets/app.js ``heaSig`` (``digits`` significant digits) in Python."""
    if v is None or v == "":
        return ""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    if float(v).is_integer() and abs(v) < 1e9:
        return str(int(v))
    if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e6):
        m, e = f"{v:.{digits - 1}e}".split("e")
        return f"{m.rstrip('0').rstrip('.')}e{int(e):+d}"
    return f"{float(f'{v:.{digits}g}'):g}" if abs(v) < 1e16 else str(v)


def column_width(header: str, texts) -> int:
    """Pixels of a column that fits its longest shown value and its header's longest word (headers wrap).

    Computed here rather than by AG Grid's ``autoSize``, which measured every column's cells in the page
    and then re-measured every header's height: the longest main-thread task of a cold load (0.2-0.9 s a
    page with tables, perf/RESULTS.md, "cold page loads").
    """
    cells = max((len(t) for t in texts), default=0) * CHAR_PX + CELL_PAD_PX
    head = max((len(w) for w in str(header).split()), default=0) * CHAR_PX + CELL_PAD_PX + HEADER_ICONS_PX
    return int(min(max(cells, head, MIN_WIDTH_PX), MAX_WIDTH_PX))


def header_lines(header: str, width: int) -> int:
    """Lines of ``header`` wrapped at word boundaries in a column ``width`` pixels wide (AG Grid's
    ``wrapHeaderText``); the grid's header height follows from it instead of being measured in the page."""
    room = max(1, int((width - CELL_PAD_PX - HEADER_ICONS_PX) // CHAR_PX))
    lines, used = 1, 0
    for w in str(header).split():
        if used and used + 1 + len(w) > room:
            lines, used = lines + 1, len(w)
        else:
            used += len(w) + (1 if used else 0)
    return lines


def table(id_: str, df, page_size: int = 12, digits: int = 4, **kw):
    """A sortable, filterable table (AG Grid) with a "Download CSV" button; numbers shown to ``digits``
    significant digits, the CSV has the full-precision values and the same column names (units in the names).
    Column widths come from the shown text (:func:`column_width`); the user can still resize them.
    """
    df = pd.DataFrame(df) if not isinstance(df, pd.DataFrame) else df
    data = [{str(k): _cell(v) for k, v in rec.items()} for rec in df.to_dict(orient="records")]
    cols = []
    for c in df.columns:
        col = {
            "field": str(c),
            "headerName": str(c),
            "width": column_width(str(c), (shown_text(r[str(c)], digits) for r in data)),
            "useValueFormatterForExport": False,
            "valueFormatter": {"function": f"heaSig(params.value, {int(digits)})"},
        }
        if pd.api.types.is_numeric_dtype(df[c]) and not pd.api.types.is_bool_dtype(df[c]):
            col["type"] = "rightAligned"
            col["filter"] = "agNumberColumnFilter"
        cols.append(col)
    grid = dag.AgGrid(
        id={"type": "hea-grid", "name": id_},
        rowData=data,
        columnDefs=cols,
        defaultColDef={
            "sortable": True,
            "filter": True,
            "resizable": True,
            "wrapHeaderText": True,
        },
        csvExportParams={"fileName": f"{id_.removeprefix('bench-').removeprefix('des-')}.csv"},
        dashGridOptions={
            "pagination": len(data) > page_size,
            "paginationPageSize": page_size,
            "paginationPageSizeSelector": False,
            "domLayout": "autoHeight",
            "suppressColumnVirtualisation": True,
            "enableCellTextSelection": True,
            "rowHeight": 30,
            "headerHeight": HEADER_PX
            + HEADER_LINE_PX * (max((header_lines(c["headerName"], c["width"]) for c in cols), default=1) - 1),
        },
        style={"width": "100%"},
        className="ag-theme-quartz",
        **kw,
    )
    button = html.Button("Download CSV", id={"type": "hea-csv", "name": id_}, className="csv")
    return html.Div([button, grid], id=id_, className="table")


def register_tables(app) -> None:
    """One callback for every table's "Download CSV" button (AG Grid exports its rows in the browser)."""
    app.clientside_callback(
        "function(n) { return n ? true : window.dash_clientside.no_update; }",
        Output({"type": "hea-grid", "name": MATCH}, "exportDataAsCsv"),
        Input({"type": "hea-csv", "name": MATCH}, "n_clicks"),
        prevent_initial_call=True,
    )


def graph(id_: str, fig: go.Figure | None = None, height: int | None = None):
    style = {"height": f"{height}px"} if height else None
    return dcc.Graph(id=id_, figure=fig if fig is not None else empty_figure(), config=GRAPH_CONFIG, style=style)


def layout(fig: go.Figure, title: str, x: str, y: str, height: int = 400, **kw) -> go.Figure:
    """House style: white template, a title, axis titles with units, legend below the plot."""
    fig.update_layout(
        template="plotly_white",
        title={"text": title, "x": 0.01, "xanchor": "left", "font": {"size": 15}},
        height=height,
        margin={"l": 70, "r": 24, "t": 56, "b": 60},
        legend={"orientation": "h", "yanchor": "top", "y": -0.2, "x": 0, "font": {"size": 12}},
        font={"size": 13},
        hoverlabel={"namelength": -1},
        **kw,
    )
    fig.update_xaxes(title_text=x, showline=True, linecolor="#888", mirror=False, zeroline=False)
    fig.update_yaxes(title_text=y, showline=True, linecolor="#888", mirror=False, zeroline=False)
    return fig


def empty_figure(text: str = "") -> go.Figure:
    fig = go.Figure()
    fig.update_layout(
        template="plotly_white",
        height=120 if not text else 300,
        xaxis={"visible": False},
        yaxis={"visible": False},
        margin={"l": 10, "r": 10, "t": 10, "b": 10},
        annotations=[{"text": text, "showarrow": False, "font": {"size": 14, "color": "#666"}}] if text else [],
    )
    return fig


def image_figure(bgr: np.ndarray, title: str, height: int = 520) -> go.Figure:
    """An image as an interactive figure (zoom, hover shows the pixel), axes in pixels."""
    import cv2

    ok, buf = cv2.imencode(".png", bgr)
    src = "data:image/png;base64," + base64.b64encode(buf.tobytes()).decode()
    h, w = bgr.shape[:2]
    fig = go.Figure(go.Image(source=src, x0=0, y0=0, dx=1, dy=1, hovertemplate="x %{x} px, y %{y} px<extra></extra>"))
    layout(fig, title, "image x (px)", "image y (px)", height=height)
    fig.update_xaxes(range=[0, w], autorange=False, constrain="domain")
    fig.update_yaxes(range=[h, 0], autorange=False, scaleanchor="x", constrain="domain")
    # a new image is a new view: without its own revision the graph kept the previous frame's zoom and axes
    fig.update_layout(uirevision=f"{w}x{h}:{hash(src)}")
    return fig


def message(id_: str):
    return html.Div(id=id_, className="msg", role="alert")


def upload_box(id_: str, text: str, multiple: bool = True, accept: str | None = None):
    kw = {"accept": accept} if accept else {}
    return dcc.Upload(
        id=id_,
        multiple=multiple,
        className="upload",
        children=html.Div(
            [html.Strong("Drop files here"), " or ", html.A("choose files"), html.Br(), html.Small(text)]
        ),
        **kw,
    )


def job_panel(prefix: str):
    """The hidden state of a background job and its progress bar (``<prefix>-job``, ``-tick``, ``-done``)."""
    return html.Div(
        [
            dcc.Store(id=f"{prefix}-job"),
            dcc.Store(id=f"{prefix}-done"),
            dcc.Interval(id=f"{prefix}-tick", interval=200, disabled=True),
            html.Div(
                [html.Progress(id=f"{prefix}-bar", max=100), html.Span(id=f"{prefix}-status", className="status")],
                id=f"{prefix}-progress",
                className="progress idle",
            ),
        ]
    )


def register_job_poll(app, jobs, prefix: str, msg_id: str) -> None:
    """Poll the job of ``prefix``: progress bar, status text; on the end its id goes to ``-done`` (or the
    error line to ``msg_id``) and the polling stops."""

    @app.callback(
        Output(f"{prefix}-bar", "value"),
        Output(f"{prefix}-status", "children"),
        Output(f"{prefix}-progress", "className"),
        Output(f"{prefix}-tick", "disabled", allow_duplicate=True),
        Output(f"{prefix}-done", "data"),
        Output(msg_id, "children", allow_duplicate=True),
        Input(f"{prefix}-tick", "n_intervals"),
        Input(f"{prefix}-job", "data"),
        prevent_initial_call=True,
    )
    def _poll(_n, job_id):
        # also called when a job is set, so one that is already done (a cached result) shows at once
        st = jobs.status(job_id)
        if st is None:
            return None, "", "progress idle", True, no_update, no_update
        if st["state"] == "done":
            return 100, f"{st['label']}: done in {st['elapsed_s']:.1f} s", "progress done", True, job_id, ""
        if st["state"] == "error":
            return 0, f"{st['label']}: stopped", "progress idle", True, no_update, st["error"]
        frac = st["fraction"]
        text = f"{st['label']}: {st['text']} ({st['elapsed_s']:.1f} s)"
        return (None if frac is None else round(100 * frac)), text, "progress running", False, no_update, no_update


def start_job(jobs, label, fn, *args, cache_key=None, **kwargs):
    """Submit and return the outputs of a start callback: (job id, tick enabled, message cleared)."""
    jid = jobs.submit(label, fn, *args, cache_key=cache_key, **kwargs)
    return jid, False, ""


def section(title: str, *children, id_: str | None = None):
    kw = {"id": id_} if id_ else {}
    return html.Section([html.H2(title), *children], className="card", **kw)


def field(label: str, control, unit: str | None = None, hint: str | None = None):
    return html.Label(
        [html.Span(label + (f" ({unit})" if unit else ""), className="flabel"), control]
        + ([html.Small(hint, className="hint")] if hint else []),
        className="field",
    )


def number_input(id_: str, value, step="any", width: int = 110, **kw):
    return dcc.Input(id=id_, type="number", value=value, step=step, debounce=True, style={"width": f"{width}px"}, **kw)


def text_input(id_: str, value, width: int = 150, **kw):
    return dcc.Input(id=id_, type="text", value=value, debounce=True, style={"width": f"{width}px"}, **kw)


def decimate(n: int, max_points: int = 4000) -> slice:
    """Every k-th sample so a trace has at most ``max_points`` points (display only; tables use all)."""
    return slice(None, None, max(1, int(math.ceil(n / max_points))))


def changes(t, u):
    """A 0/1 command as its change points (a step plot with ``line_shape='hv'`` draws it exactly)."""
    t = np.asarray(t)
    u = np.asarray(u)
    if u.size == 0:
        return t, u
    keep = np.r_[True, u[1:] != u[:-1]]
    keep[-1] = True
    return t[keep], u[keep]


def register_upload_check(app, upload_id: str, store_id: str, msg_id: str) -> None:
    """Check an upload's size in the browser (assets/app.js) before it is sent; over the limit the files
    stay in the browser and ``msg_id`` says why; otherwise they go to ``store_id`` for a server callback."""
    app.clientside_callback(
        ClientsideFunction(namespace="heaApp", function_name="checkUpload"),
        Output(store_id, "data"),
        Output(msg_id, "children", allow_duplicate=True),
        Output(upload_id, "contents"),
        Input(upload_id, "contents"),
        State(upload_id, "filename"),
        State("upload-limit", "data"),
        prevent_initial_call=True,
    )


def after_paint(id_: str, selector: str):
    """Two stores: ``id_`` receives ``True`` once the element ``selector`` is painted (assets/app.js).

    A page's heavy parts (an AG Grid, a Plotly figure) hang on it: their bundles (AG Grid 0.9 MB, Plotly
    4.8 MB) are fetched and parsed on the browser's one main thread, and when they came with the first layout
    the page's controls (lazily loaded components too) were drawn only after them.
    Register the callback once per page with :func:`register_after_paint`.
    """
    return html.Div([dcc.Store(id=f"{id_}-selector", data=selector), dcc.Store(id=id_)], style={"display": "none"})


def register_after_paint(app, id_: str) -> None:
    app.clientside_callback(
        ClientsideFunction(namespace="heaApp", function_name="afterPaint"),
        Output(id_, "data"),
        Input(f"{id_}-selector", "data"),
    )


def key_values(id_: str, doc: dict, digits: int = 4):
    """A one-record document as a two-column table (name, value); the CSV keeps every digit."""
    rows = [{"name": k, "value": _cell(v)} for k, v in doc.items()]
    return table(id_, pd.DataFrame(rows, columns=["name", "value"]), page_size=max(len(rows), 1), digits=digits)


def warm_up() -> None:
    """Build one figure of every trace type the pages use: Plotly loads its validators on first use (about
    a second), which would otherwise fall on the first page a user opens."""
    fig = go.Figure([go.Scatter(x=[0, 1], y=[0, 1]), go.Bar(x=["a"], y=[1])])
    fig.add_trace(go.Mesh3d(x=[0, 1, 0], y=[0, 0, 1], z=[0, 0, 0], i=[0], j=[1], k=[2]))
    fig.add_trace(go.Image(z=np.zeros((2, 2, 3), dtype=np.uint8)))
    layout(fig, "warm-up", "x (-)", "y (-)")
    fig.update_layout(scene={"aspectmode": "data"})
    from plotly.subplots import make_subplots

    make_subplots(rows=1, cols=2, specs=[[{"secondary_y": True}, {}]]).to_plotly_json()
    fig.to_plotly_json()
