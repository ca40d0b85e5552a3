"""Compressed responses: Dash's JavaScript bundles (about 9 MB a cold page load) and callback JSON.

Through flask-compress, the middleware Dash itself uses for ``Dash(compress=True)`` (its ``dash[compress]``
extra): maintained, released with current Flask, and it handles what a hand-written ``after_request``
would get wrong (``Accept-Encoding`` negotiation, ``Vary``, strong ETags per encoding, conditional
requests, streamed responses). Configured here rather than by ``compress=True`` for one reason: a cache.
Dash serves its bundles under fingerprinted URLs (``plotly.min.js`` of 4.8 MB, ``dash_ag_grid`` 1.3 MB,
...), whose content never changes for a URL, so each is compressed once a process and then served from
memory; compressing 4.8 MB on every cold load costs a loaded 2-core machine a tenth of a second or more.
Dynamic responses (the layout, callback results) are compressed on every request and never cached.

Chromium offers Brotli and zstd over HTTPS only; on ``http://127.0.0.1`` it gets gzip (level 6: plotly.js
4.8 MB -> 1.4 MB).
"""

from __future__ import annotations

import threading

#: URL prefixes whose response for a given full path never changes (Dash's versioned bundles, assets)
STATIC_PREFIXES = ("/_dash-component-suites/", "/assets/")


def cache_key(request) -> str:
    """The full path of a static bundle; "" (never cached) for anything else."""
    if request.method == "GET" and request.path.startswith(STATIC_PREFIXES):
        return request.full_path
    return ""


class StaticCache:
    """flask-compress's cache backend holding compressed static bundles only (keys ending in ";": a
    dynamic response, which :func:`cache_key` left unnamed, are neither looked up nor stored)."""

    def __init__(self) -> None:
        self._data: dict[str, bytes] = {}
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        if key.endswith(";"):
            return None
        with self._lock:
            return self._data.get(key)

    def set(self, key: str, value: bytes) -> None:
        if key.endswith(";"):
            return
        with self._lock:
            self._data[key] = value


def enable(server) -> None:
    """Compress ``server``'s (Flask) responses as the module docstring says."""
    from flask_compress import Compress

    server.config.update(
        COMPRESS_ALGORITHM=["br", "gzip"],
        COMPRESS_LEVEL=6,
        COMPRESS_MIN_SIZE=1024,
        COMPRESS_CACHE_KEY=cache_key,
        COMPRESS_CACHE_BACKEND=StaticCache,
    )
    Compress(server)
