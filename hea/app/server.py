"""The Dash application: the shell (top navigation, routing) and serving it on a local address.

:func:`create_app` builds the app over a store and an output folder; :func:`make_server` binds it
(a threaded WSGI server, one thread per request; port 0 picks a free one) and :func:`serve` runs until
Ctrl-C. No debug mode, no hot reload, no code evaluation: Dash's dev tools stay off, every page callback
calls :mod:`hea.app.services` with parsed numbers, and uploads are files in a temporary folder.
"""

from __future__ import annotations

import ipaddress
import logging
import signal
import socket
import sys
import threading
from pathlib import Path

from dash import Dash, Input, Output, State, dcc, html, no_update

from hea.app import compression, plotlyjs, ui, uploads
from hea.app.jobs import JobRunner
from hea.app.messages import error_line
from hea.app.pages import bench, design, drive, materials, rig, vision
from hea.app.services.vision import rig_scene
from hea.app.state import AppState
from hea.app.uploads import DEFAULT_LIMIT_MB, Uploads
from hea_core.errors import HEAError, InputError

PAGES = (bench, materials, design, drive, vision, rig)
SHOWN: dict = {}
HIDDEN = {"display": "none"}
ASSETS = Path(__file__).resolve().parent / "assets"


def _slot(page) -> str:
    return f"page-{page.TITLE.lower()}"


#: class of a page that failed to build (its slot is built again on the next visit)
PAGE_ERROR = "page-error"


def _is_error(children) -> bool:
    return isinstance(children, dict) and (children.get("props") or {}).get("className") == PAGE_ERROR


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) is this machine only."""
    if host in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            return all(ipaddress.ip_address(a[4][0]).is_loopback for a in socket.getaddrinfo(host, None))
        except (OSError, ValueError):
            return False


def create_app(db, out="out", max_upload_mb: float = DEFAULT_LIMIT_MB, workers: int = 2) -> tuple[Dash, AppState]:
    """The Dash app over the store ``db`` (which must exist) and the output folder ``out``."""
    db, out = Path(db), Path(out)
    if db.is_dir():
        raise InputError("the store path is a folder, expected a database file", file=db)
    if not db.is_file():
        raise InputError("the bench store does not exist (hea app creates it on first start)", file=db)
    state = AppState(db=db, out=out, jobs=JobRunner(workers=workers), uploads=Uploads(max_upload_mb))
    try:
        app = _build(db, state)
    except BaseException:  # a start that fails leaves no upload folder behind
        state.close()
        raise
    return app, state


def _build(db, state: AppState) -> Dash:
    """The Dash app, its layout and its pages' callbacks, over ``state``."""
    app = Dash(
        __name__,
        title="hea-toolkit",
        assets_folder=str(ASSETS),
        suppress_callback_exceptions=True,
        update_title=None,
        serve_locally=True,
    )
    compression.enable(app.server)
    plotlyjs.enable(app.server, app.config.requests_pathname_prefix)
    # a request larger than a batch at the limit is refused by its length, before it is read and parsed
    uploads.guard(app.server, state.uploads)
    app.layout = html.Div(
        [
            dcc.Location(id="url"),
            dcc.Store(id="upload-limit", data=state.uploads.limit_bytes),
            html.Header(
                [html.Span("hea-toolkit", className="brand")]
                + [dcc.Link(p.TITLE, href=p.PATH, id=f"nav-{p.TITLE.lower()}") for p in PAGES]
                + [html.Span(f"store: {db}", className="store")],
                className="nav",
            ),
            html.Main(
                [html.Div(id=_slot(p), style=HIDDEN) for p in PAGES] + [html.Div(id="page-none", style=HIDDEN)],
                id="page",
            ),
        ]
    )

    # Every page has its own slot, filled on its first visit and then only shown or hidden: a page keeps
    # its inputs, uploads and last results when the user goes to another page and back (rebuilding the
    # layout on each visit lost them), and a visit after the first costs no server work.
    @app.callback(
        *[Output(_slot(p), "children") for p in PAGES],
        *[Output(_slot(p), "style") for p in PAGES],
        Output("page-none", "children"),
        Output("page-none", "style"),
        *[Output(f"nav-{p.TITLE.lower()}", "className") for p in PAGES],
        Input("url", "pathname"),
        *[State(_slot(p), "children") for p in PAGES],
    )
    def _route(path, *filled):
        page = next((p for p in PAGES if p.PATH == path), bench if path in (None, "", "/") else None)
        children = [no_update] * len(PAGES)
        styles = [SHOWN if p is page else HIDDEN for p in PAGES]
        classes = ["active" if p is page else "" for p in PAGES]
        if page is None:
            none = html.Div([html.H1("No such page"), html.P(f"{path}: the pages are listed above.")])
            return *children, *styles, none, SHOWN, *classes
        i = PAGES.index(page)
        if not filled[i] or _is_error(filled[i]):
            try:
                children[i] = page.layout(state)
            except HEAError as exc:
                # not kept: the next visit tries again (the store may have been fixed meanwhile)
                children[i] = html.Div(
                    [html.H1(page.TITLE), html.P(error_line(exc), className="msg")], className=PAGE_ERROR
                )
        return *children, *styles, [], HIDDEN, *classes

    ui.register_tables(app)
    ui.warm_up()
    for p in PAGES:
        p.register(app, state)
    # the material comparison fits every group once (cached in the store afterwards): start it now, so the
    # Materials page finds it done or under way
    fn, kw = materials.comparison_job(state)
    state.jobs.submit("comparison", fn, **kw)
    # the rig camera's ray map, used by the Vision page's first render
    state.jobs.submit("camera ray map", lambda progress: rig_scene(), cache_key=("rig scene",))
    return app


def make_server(app: Dash, host: str = "127.0.0.1", port: int = 8050):
    """A threaded WSGI server for ``app`` bound to ``host:port`` (port 0: a free port); InputError when the
    address cannot be bound."""
    from werkzeug.serving import make_server as _make

    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    try:
        return _make(host, int(port), app.server, threaded=True)
    except OSError as exc:
        hint = f" (try --port {int(port) + 1})" if exc.errno in (98, 48) else ""
        raise InputError(f"cannot serve on {host}:{port}: {exc.strerror}{hint}") from None
    except SystemExit:  # werkzeug prints and exits on any bind failure: ask the address for the reason
        raise InputError(_bind_problem(host, port) or f"cannot serve on {host}:{port}: the address refused") from None


def check_address(host: str, port: int) -> None:
    """Fail before any work when ``host:port`` cannot be bound (InputError, as :func:`make_server` says it):
    creating the store and building the app take seconds to minutes."""
    problem = _bind_problem(host, port)
    if problem:
        raise InputError(problem)


def _bind_problem(host: str, port: int) -> str | None:
    """Why ``host:port`` cannot be bound, in the operating system's words, or None (port 0 binds a free one)."""
    import socket

    try:
        infos = socket.getaddrinfo(host, int(port), type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError) as exc:
        why = getattr(exc, "strerror", None) or exc
        return f"cannot serve on {host}:{port}: --host is not an address of this machine ({why})"
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as werkzeug binds
        try:
            s.bind(addr)
        except OSError as exc:
            hint = f" (try --port {int(port) + 1})" if exc.errno in (98, 48) else ""
            return f"cannot serve on {host}:{port}: {exc.strerror}{hint}"
    return None


def url_of(server) -> str:
    host = server.host
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{server.port}/"


def serve(app: Dash, state: AppState, host: str = "127.0.0.1", port: int = 8050, say=None) -> None:
    """Serve until Ctrl-C or SIGTERM, then stop the workers and remove the uploads; a server that cannot
    start removes them too."""
    say = say or (lambda m: (sys.stderr.write(m + "\n"), sys.stderr.flush()))
    srv = None
    previous = signal.getsignal(signal.SIGTERM)
    try:
        srv = make_server(app, host, port)
        # SIGTERM (a service manager, `kill`) ends the server as Ctrl-C does, so the cleanup below runs
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, _interrupt)
        print(url_of(srv), flush=True)
        say("serving until Ctrl-C")
        srv.serve_forever()
    except KeyboardInterrupt:
        say("stopping")
    finally:
        if srv is not None:
            srv.server_close()
        state.close()
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame):
    raise KeyboardInterrupt
