"""Uploaded files: a size limit, a private temporary folder, and names that are only names.

The browser sends each file as a base64 data URL with the name the user's system gave it (Dash's
``dcc.Upload``). Here a batch of files is checked against the limit (``hea app --max-upload-mb``, default
200 MB, counted over the batch) before anything is decoded, then written into a fresh folder under the
app's own temporary root. A browser-given name is reduced to its last component with a small safe
alphabet (``../../etc/passwd`` becomes ``passwd``; ``C:\\x\\y.csv`` becomes ``y.csv``), so no path from the
browser is ever used as a server path; pages refer to a batch by a random token, never by its folder.
A failed batch leaves nothing behind; the whole root is removed when the server stops.
"""

from __future__ import annotations

import base64
import binascii
import re
import secrets
import shutil
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path

from flask import jsonify, request
from werkzeug.exceptions import RequestEntityTooLarge

from hea_core.errors import InputError

DEFAULT_LIMIT_MB = 200.0
_SAFE = re.compile(r"[^A-Za-z0-9._+() -]")


def upload_bytes(limit_mb: float) -> float:
    """Peak memory (bytes) of serving one upload batch at ``limit_mb``: the HTTP body (base64, 4/3 of the
    files), the JSON text Dash parses from it (4/3 again) and the decoded files (1): 11/3 of the files' bytes
    (the issue's measurement: a 210 MB upload took the server from 438 to 1196 MB, 3.6 times)."""
    return float(limit_mb) * 1e6 * (4 / 3 + 4 / 3 + 1)


#: longest saved file name (characters); a longer one is shortened in its stem, keeping its suffix
MAX_NAME = 120


def safe_name(name) -> str:
    """The last path component of a browser-given file name, in a safe alphabet (never empty), at most
    :data:`MAX_NAME` characters with its suffix kept (the readers choose the format by it)."""
    base = str(name or "").replace("\\", "/").rsplit("/", 1)[-1]
    base = _SAFE.sub("_", base).strip().lstrip(".").strip()
    if len(base) > MAX_NAME:
        stem, dot, suffix = base.rpartition(".")
        if dot and 0 < len(suffix) <= 16:
            base = stem[: MAX_NAME - len(suffix) - 1].rstrip() + "." + suffix
        else:
            base = base[:MAX_NAME]
    return base or "upload"


def original_name(name) -> str:
    """The name the user's file had: the browser-given name's last component, control characters removed
    (kept as the measurement's source; never used as a path)."""
    base = str(name or "").replace("\\", "/").rsplit("/", 1)[-1]
    return "".join(ch for ch in base if ch.isprintable()).strip()[:255]


def decoded_size(data_url: str) -> int:
    """Bytes a base64 data URL decodes to (without decoding it)."""
    b64 = data_url.split(",", 1)[1] if "," in data_url else data_url
    n = len(b64)
    return max(n * 3 // 4 - b64[-2:].count("="), 0)


def _decode(data_url: str, name: str) -> bytes:
    head, sep, b64 = data_url.partition(",")
    if not sep or not head.startswith("data:") or ";base64" not in head:
        raise InputError("the upload is not a base64 data URL (the browser sent something else)", file=name)
    try:
        return base64.b64decode(b64, validate=True)
    except (binascii.Error, ValueError):
        raise InputError("the upload's base64 data is corrupt", file=name) from None


def _batch_lists(contents, names) -> tuple[list[str], list[str]]:
    """``contents`` and ``names`` of a batch as lists of strings, or InputError: a script can send anything
    (a number, a list of objects), and the answer is then one line, not a server error."""
    contents = [contents] if isinstance(contents, str) else contents
    names = [names] if isinstance(names, str) else names
    contents = [] if contents is None else contents
    names = [] if names is None else names
    if not isinstance(contents, list) or not all(isinstance(c, str) for c in contents):
        raise InputError("malformed upload: 'contents' must be a list of base64 data URLs")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise InputError("malformed upload: 'names' must be a list of file names")
    return contents, names


def batch_problem(value) -> str | None:
    """Why the value an upload store sends (``{"contents": [...], "names": [...]}`` or null) is malformed,
    or None when it is well formed."""
    if value is None:
        return None
    if not isinstance(value, dict) or not {"contents", "names"} <= set(value):
        return "malformed upload: expected {'contents': [...], 'names': [...]}"
    try:
        contents, names = _batch_lists(value["contents"], value["names"])
    except InputError as exc:
        return str(exc)
    if len(contents) != len(names):
        return f"malformed upload: {len(contents)} files but {len(names)} names"
    return None


#: bytes of a Dash request around an upload batch's data URLs (ids, names, the other inputs: a few kB)
REQUEST_OVERHEAD_BYTES = 1 << 20
#: the Dash endpoint every callback posts to
DASH_UPDATE = "/_dash-update-component"


class CountingStream:
    """A request body read through a count: past ``limit`` bytes it raises (413) instead of reading on,
    so a body without Content-Length (chunked) is refused at the limit, not after it was all held."""

    def __init__(self, stream, limit: int, message: str):
        self._stream, self._left, self._message = stream, limit, message

    def _count(self, data: bytes) -> bytes:
        self._left -= len(data)
        if self._left < 0:
            raise RequestEntityTooLarge(self._message)
        return data

    def read(self, size=-1):
        return self._count(self._stream.read(size))

    def readline(self, size=-1):
        return self._count(self._stream.readline(size))

    def __iter__(self):
        return iter(self.readline, b"")


def guard(server, uploads: Uploads) -> None:
    """Refuse, before the body is parsed, a request larger than an upload at the limit (by Content-Length,
    or by counting a chunked body as it streams), and answer a malformed upload batch with HTTP 400 and
    its one line: the Flask ``server`` of the Dash app."""
    limit = uploads.request_limit_bytes
    server.config["MAX_CONTENT_LENGTH"] = limit
    too_big = (
        f"upload over the {uploads.limit_bytes / 1e6:g} MB limit (a request of at most {limit / 1e6:.4g} MB is "
        "read; hea app --max-upload-mb raises it)"
    )

    def refuse(status: int, message: str):
        response = jsonify({"message": message})
        response.status_code = status
        return response

    @server.before_request
    def _guard():
        n = request.content_length
        if n is not None and n > limit:
            return refuse(413, too_big)
        if n is None and request.method == "POST":
            request.environ["wsgi.input"] = CountingStream(request.environ["wsgi.input"], limit, too_big)
        if request.path != DASH_UPDATE or request.method != "POST":
            return None
        try:
            body = request.get_json(silent=True)
        except RequestEntityTooLarge:
            return refuse(413, too_big)
        if not isinstance(body, dict) or not isinstance(body.get("inputs", []), list):
            return refuse(400, "malformed request: expected a Dash callback's JSON object")
        for item in body.get("inputs", []):
            if isinstance(item, dict) and str(item.get("id", "")).endswith("upload-batch"):
                why = batch_problem(item.get("value"))
                if why:
                    return refuse(400, why)
        return None


@dataclass
class Batch:
    """One upload: its token, folder and the saved files (in the order given)."""

    token: str
    folder: Path
    files: list[Path] = field(default_factory=list)
    #: the name each file had on the user's machine (:func:`original_name`), in the order of ``files``
    originals: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.files]

    @property
    def source_names(self) -> dict[Path, str]:
        """Saved file -> the user's file name: what the store records as each file's source."""
        return {p: (o or p.name) for p, o in zip(self.files, self.originals)}


class Uploads:
    """The app's uploads under one temporary root (``hea-app-uploads-*`` in the system's temp folder)."""

    def __init__(self, limit_mb: float = DEFAULT_LIMIT_MB, root=None):
        if not (float(limit_mb) > 0):
            raise InputError(f"upload limit {limit_mb!r} MB: expected a number > 0", column="max-upload-mb")
        self.limit_bytes = int(float(limit_mb) * 1e6)
        self.root = Path(tempfile.mkdtemp(prefix="hea-app-uploads-", dir=root))
        self._batches: dict[str, Batch] = {}
        self._lock = threading.Lock()

    @property
    def request_limit_bytes(self) -> int:
        """Largest HTTP body the server reads: a batch at the limit as base64 data URLs (4/3 of its bytes)
        plus :data:`REQUEST_OVERHEAD_BYTES` for the request's JSON around it."""
        return int(self.limit_bytes * 4 / 3) + REQUEST_OVERHEAD_BYTES

    def check_size(self, contents, names=None) -> None:
        """InputError when the batch is over the limit, naming the largest file."""
        contents, names = _batch_lists(contents, names)
        sizes = [decoded_size(c) for c in contents]
        if sum(sizes) > self.limit_bytes:
            names = list(names or [f"file {i + 1}" for i in range(len(sizes))])
            i = max(range(len(sizes)), key=lambda k: sizes[k])
            raise InputError(
                f"upload of {sum(sizes) / 1e6:.1f} MB is over the {self.limit_bytes / 1e6:g} MB limit "
                f"(largest: {safe_name(names[i])}, {sizes[i] / 1e6:.1f} MB; hea app --max-upload-mb raises it)"
            )

    def save(self, contents, names) -> Batch:
        """Check, decode and write one batch; returns it (its token is what a page keeps)."""
        contents, names = _batch_lists(contents, names)
        if not contents:
            raise InputError("no file in the upload")
        if len(names) != len(contents):
            raise InputError(f"{len(contents)} files but {len(names)} names in the upload")
        self.check_size(contents, names)
        token = secrets.token_hex(12)
        folder = self.root / token
        folder.mkdir()
        batch = Batch(token, folder)
        try:
            used: set[str] = set()
            for data, name in zip(contents, names):
                fname = safe_name(name)
                stem, dot, suf = fname.rpartition(".")
                k = 1
                while fname.lower() in used:
                    k += 1
                    fname = f"{stem}_{k}.{suf}" if dot else f"{suf}_{k}"
                used.add(fname.lower())
                path = folder / fname
                path.write_bytes(_decode(data, fname))
                batch.files.append(path)
                batch.originals.append(original_name(name))
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        with self._lock:
            self._batches[token] = batch
        return batch

    def get(self, token) -> Batch:
        with self._lock:
            b = self._batches.get(token) if isinstance(token, str) else None
        if b is None or not b.folder.is_dir():
            raise InputError("that upload is no longer on the server; upload the file again")
        return b

    def discard(self, token) -> None:
        with self._lock:
            b = self._batches.pop(token, None) if isinstance(token, str) else None
        if b is not None:
            shutil.rmtree(b.folder, ignore_errors=True)

    def close(self) -> None:
        with self._lock:
            self._batches.clear()
        shutil.rmtree(self.root, ignore_errors=True)
