"""The plotly.js the app serves: plotly.js 4.1.1 with the trace types of the app's pages only.

Dash's graphs load plotly.js from one fixed address (``_dash-component-suites/plotly/package_data/
plotly.min.js``, the full bundle of the plotly Python package, 4.8 MB with every trace type). Evaluating its
top-level code was one task of about 1 s on the browser's main thread of every cold page load with a figure
(Bench usable at 3.0 s on the quiet machine, perf/RESULTS.md, "cold page loads"): a click in that second
waited for it. The app draws six trace types, so :func:`enable` answers that address with
``vendor/plotly-hea.min.js``, built by ``scripts/build_plotly_bundle.sh`` from the same plotly.js release
with those types only (1.9 MB); of them, the 3-D traces and their WebGL modules are evaluated when the first
figure that has one is drawn (``scripts/plotly_bundle/entry.js``), so a page without a 3-D view never pays
for them. plotly.js is MIT-licensed; its header and licence travel with the file (``vendor/``).

A trace type outside :data:`TRACES` would not be drawn; ``tests/app/test_plotlyjs.py`` checks that the pages
build none and that the bundle registers each of them.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from pathlib import Path

#: trace types in the bundle (plotly's ``type`` names); scatter comes with plotly.js's core
TRACES = ("scatter", "bar", "histogram", "image", "mesh3d", "scatter3d")
#: of them, evaluated on the first figure that has one
ON_FIRST_USE = ("mesh3d", "scatter3d")
#: plotly.js release of the bundle: the one the plotly Python package ships (its figures' schema)
VERSION = "4.1.1"
BUNDLE = Path(__file__).resolve().parent / "vendor" / "plotly-hea.min.js"
#: where Dash's graphs fetch plotly.js when the app serves its files itself (``serve_locally=True``)
DASH_PATH = "_dash-component-suites/plotly/package_data/plotly.min.js"


@cache
def bundle_bytes() -> tuple[bytes, str]:
    """The bundle's content and its entity tag (read once a process)."""
    data = BUNDLE.read_bytes()
    return data, hashlib.sha256(data).hexdigest()[:32]


def enable(server, prefix: str = "/") -> None:
    """Serve the bundle at Dash's plotly.js address on ``server`` (Flask), under the path ``prefix``."""
    from flask import Response, request

    # the plain address, or Dash's fingerprinted form of it (plotly.v4_1_1m1797943815.min.js) should a script
    # tag name it
    head, tail = (prefix.rstrip("/") + "/" + DASH_PATH).rsplit(".min.js", 1)
    address = re.compile(re.escape(head) + r"(\.v[\w]+m\d+)?" + re.escape(".min.js" + tail) + "$")

    @server.before_request
    def _plotlyjs():
        if not address.match(request.path):
            return None
        data, tag = bundle_bytes()
        if request.if_none_match.contains(tag):
            return Response(status=304)
        resp = Response(data, mimetype="application/javascript")
        resp.set_etag(tag)
        return resp
