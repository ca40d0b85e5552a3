"""The partial plotly.js bundle the app serves: it has every trace type the pages build, and it is served."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import plotly.graph_objects as go
from plotly.basedatatypes import BaseTraceType
from plotly.offline import get_plotlyjs_version

from hea.app import plotlyjs

ROOT = Path(__file__).resolve().parents[2]
#: a trace module as esbuild minifies it: `moduleType:"trace",name:"bar"`
REGISTERED = re.compile(rb'moduleType:"trace",name:"(\w+)"')


def _trace_types_built_by_the_app() -> set[str]:
    """Every plotly trace type named as ``go.<Class>`` or ``make_subplots`` spec type in hea/app's sources."""
    types = set()
    for path in (ROOT / "hea" / "app").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "go":
                cls = getattr(go, node.attr, None)
                if isinstance(cls, type) and issubclass(cls, BaseTraceType):
                    types.add(cls().type)
            # a trace given as a dict ({"type": "scatter", ...}) or a subplot spec of a trace type
            if isinstance(node, ast.Dict):
                for k, v in zip(node.keys, node.values):
                    if isinstance(k, ast.Constant) and k.value == "type" and isinstance(v, ast.Constant):
                        if isinstance(v.value, str) and hasattr(go, v.value.capitalize()):
                            types.add(v.value)
    return types


def test_the_pages_build_only_trace_types_the_bundle_has():
    used = _trace_types_built_by_the_app()
    # the walk finds the figures the pages are known to draw (a broken walk would find nothing)
    assert {"scatter", "bar", "histogram", "image", "mesh3d", "scatter3d"} <= used
    assert used <= set(plotlyjs.TRACES)


def test_the_bundle_registers_its_trace_types_only_and_is_the_python_packages_release():
    data, _ = plotlyjs.bundle_bytes()
    head = data[:400].decode()
    assert f"v{plotlyjs.VERSION}" in head and "Licensed under the MIT license" in head
    # the figures' JSON is written by the plotly Python package for its own plotly.js release
    assert plotlyjs.VERSION == get_plotlyjs_version()
    assert "partial bundle: " + ",".join(plotlyjs.TRACES) in head
    registered = set(m.decode() for m in REGISTERED.findall(data))
    assert registered == set(plotlyjs.TRACES)
    # the 3-D traces are registered on first use, from the wrapper of scripts/plotly_bundle/entry.js
    for t in plotlyjs.ON_FIRST_USE:
        assert re.search(rb"%s:function\(\)\{return \w+\(\)\}" % t.encode(), data), t


def test_dash_s_plotly_address_serves_the_bundle():
    from flask import Flask

    server = Flask(__name__)
    plotlyjs.enable(server, "/app/")
    client = server.test_client()
    r = client.get("/app/" + plotlyjs.DASH_PATH)
    assert r.status_code == 200 and r.mimetype == "application/javascript"
    assert r.data == plotlyjs.bundle_bytes()[0]
    again = client.get("/app/" + plotlyjs.DASH_PATH, headers={"If-None-Match": r.headers["ETag"]})
    assert again.status_code == 304 and not again.data
    fingerprinted = "/app/" + plotlyjs.DASH_PATH.replace(".min.js", ".v4_1_1m1797943815.min.js")
    assert client.get(fingerprinted).data == r.data
    # other addresses are left to the app (here: none)
    assert client.get("/" + plotlyjs.DASH_PATH).status_code == 404
    assert client.get("/app/" + plotlyjs.DASH_PATH + "x").status_code == 404
