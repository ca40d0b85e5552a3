"""The app's upload edge: requests refused by their length before they are read, malformed batches answered
with HTTP 400 and one line, long names keeping their suffix, no upload folder left by a failed start."""

from __future__ import annotations

import base64
import io
import json
import tempfile
from pathlib import Path

import pytest
from flask import Flask
from werkzeug.exceptions import RequestEntityTooLarge

from hea.app import server
from hea.app.uploads import DASH_UPDATE, MAX_NAME, CountingStream, Uploads, guard, safe_name
from hea_core.errors import InputError


@pytest.fixture
def client(tmp_path):
    app = Flask(__name__)
    seen = []

    @app.post(DASH_UPDATE)
    def update():
        seen.append(len(app.config))  # reached: the guard let it through
        return {"ok": True}

    up = Uploads(limit_mb=0.01, root=tmp_path)  # 10 kB
    guard(app, up)
    c = app.test_client()
    c.seen, c.uploads = seen, up
    yield c
    up.close()


def body(batch):
    return json.dumps(
        {"output": "x.data", "inputs": [{"id": "bench-upload-batch", "property": "data", "value": batch}]}
    )


def test_a_request_over_the_limit_is_refused_by_its_length_before_it_is_read(client):
    big = "data:;base64," + "A" * (client.uploads.request_limit_bytes + 10)
    r = client.post(DASH_UPDATE, data=body({"contents": [big], "names": ["a.csv"]}), content_type="application/json")
    assert r.status_code == 413 and "over the 0.01 MB limit" in r.get_json()["message"]
    assert client.seen == []


def test_a_body_without_length_is_counted_as_it_streams():
    s = CountingStream(io.BytesIO(b"x" * 100), limit=64, message="too big")
    assert s.read(60) == b"x" * 60
    with pytest.raises(RequestEntityTooLarge, match="too big"):
        s.read(10)


@pytest.mark.parametrize(
    "batch,needle",
    [
        ([1, 2], "expected {'contents'"),
        ({"contents": "x"}, "expected {'contents'"),
        ({"contents": [1], "names": ["a.csv"]}, "'contents' must be a list"),
        ({"contents": ["data:;base64,QQ=="], "names": [{"a": 1}]}, "'names' must be a list"),
        ({"contents": ["data:;base64,QQ==", "data:;base64,QQ=="], "names": ["a.csv"]}, "2 files but 1 names"),
    ],
)
def test_a_malformed_batch_is_a_400_with_its_line(client, batch, needle):
    r = client.post(DASH_UPDATE, data=body(batch), content_type="application/json")
    assert r.status_code == 400 and needle in r.get_json()["message"] and client.seen == []


def test_a_request_that_is_not_a_callback_object_is_a_400(client):
    r = client.post(DASH_UPDATE, data="[1, 2]", content_type="application/json")
    assert r.status_code == 400 and "malformed request" in r.get_json()["message"]


def test_a_well_formed_batch_goes_through(client):
    ok = {"contents": ["data:text/csv;base64," + base64.b64encode(b"a,b\n").decode()], "names": ["a.csv"]}
    r = client.post(DASH_UPDATE, data=body(ok), content_type="application/json")
    assert r.status_code == 200 and client.seen == [len(client.application.config)]
    r = client.post(DASH_UPDATE, data=body(None), content_type="application/json")  # a cleared store
    assert r.status_code == 200


def test_save_refuses_what_a_script_can_send(tmp_path):
    up = Uploads(root=tmp_path)
    for contents, names in (([1], ["a"]), ("data:;base64,QQ==", [None]), ({"a": 1}, ["a"])):
        with pytest.raises(InputError, match="malformed upload"):
            up.save(contents, names)
    assert list(up.root.iterdir()) == []
    up.close()


@pytest.mark.parametrize("suffix", [".csv", ".lvm", ".tdms", ".yaml"])
def test_a_long_name_keeps_its_suffix(suffix):
    name = safe_name("x" * 300 + suffix)
    assert name.endswith(suffix) and len(name) == MAX_NAME
    assert safe_name("y" * 300) == "y" * MAX_NAME  # no suffix: cut


def test_a_failed_start_leaves_no_upload_folder(tmp_path, monkeypatch):
    db = tmp_path / "hea.db"
    db.write_bytes(b"")

    def broken(db, state):
        raise RuntimeError("a page failed to build")

    monkeypatch.setattr(server, "_build", broken)
    before = set(Path(tempfile.gettempdir()).glob("hea-app-uploads-*"))
    with pytest.raises(RuntimeError):
        server.create_app(db, tmp_path / "out")
    assert set(Path(tempfile.gettempdir()).glob("hea-app-uploads-*")) == before
