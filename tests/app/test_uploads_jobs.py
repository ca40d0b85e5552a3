"""Uploads (names, limits, cleanup), background jobs (progress, errors, two at once) and the app's CLI."""

from __future__ import annotations

import base64
import subprocess
import sys
import threading
import time

import pytest

from hea.app import plotlyjs
from hea.app.jobs import JobRunner
from hea.app.server import create_app, is_loopback, make_server, url_of
from hea.app.uploads import Uploads, decoded_size, original_name, safe_name
from hea_core.errors import InputError, ModelError


def data_url(b: bytes) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


@pytest.mark.parametrize(
    "given,expected",
    [
        ("force.csv", "force.csv"),
        ("../../etc/passwd", "passwd"),
        ("/etc/shadow", "shadow"),
        ("C:\\Users\\lab\\bench run 1.lvm", "bench run 1.lvm"),
        ("folder/sub/bending_NR.yaml", "bending_NR.yaml"),
        ("..", "upload"),
        ("", "upload"),
        (".hidden.csv", "hidden.csv"),
        ("a;rm -rf $HOME`.csv", "a_rm -rf _HOME_.csv"),
    ],
)
def test_safe_name_keeps_only_a_name(given, expected):
    assert safe_name(given) == expected


@pytest.mark.parametrize(
    "given,expected",
    [
        ("force.csv", "force.csv"),
        ("C:\\Users\\lab\\bench run 1 (é).lvm", "bench run 1 (é).lvm"),
        ("a;b`c\x00\n.csv", "a;b`c.csv"),
        ("", ""),
    ],
)
def test_original_name_is_the_users_name_without_folders(given, expected):
    assert original_name(given) == expected


def test_upload_is_saved_under_the_root_with_safe_names_and_discarded(tmp_path):
    up = Uploads(limit_mb=1, root=tmp_path)
    b = up.save([data_url(b"a,b\n1,2\n"), data_url(b"x")], ["../../evil.csv", "dir/evil.csv"])
    assert [p.name for p in b.files] == ["evil.csv", "evil_2.csv"]
    # the store records the names the user's files had, not the saved copies' names or folder
    assert b.originals == ["evil.csv", "evil.csv"]
    assert b.source_names == {b.files[0]: "evil.csv", b.files[1]: "evil.csv"}
    assert all(p.parent == b.folder and b.folder.parent == up.root for p in b.files)
    assert b.files[0].read_bytes() == b"a,b\n1,2\n"
    assert up.get(b.token) is b
    up.discard(b.token)
    assert not b.folder.exists()
    with pytest.raises(InputError, match="no longer on the server"):
        up.get(b.token)
    up.close()
    assert not up.root.exists()


def test_upload_over_the_limit_is_refused_before_anything_is_written(tmp_path):
    up = Uploads(limit_mb=0.001, root=tmp_path)  # 1000 bytes
    big = data_url(b"0" * 1200)
    assert decoded_size(big) == 1200
    with pytest.raises(InputError, match=r"over the 0\.001 MB limit \(largest: big\.csv"):
        up.save([big], ["big.csv"])
    assert list(up.root.iterdir()) == []
    with pytest.raises(InputError, match="base64"):
        up.save(["data:text/csv;base64,@@@"], ["x.csv"])
    assert list(up.root.iterdir()) == []
    with pytest.raises(InputError, match="> 0"):
        Uploads(limit_mb=0)


def test_jobs_report_progress_errors_as_one_line_and_run_side_by_side():
    jobs = JobRunner(workers=2)
    gate = threading.Event()
    started = []

    def slow(progress, name):
        started.append(name)
        progress(0.5, f"{name} half way")
        assert gate.wait(10)
        return name

    a, b = jobs.submit("a", slow, "a"), jobs.submit("b", slow, "b")
    t0 = time.monotonic()
    while len(started) < 2 and time.monotonic() - t0 < 10:
        time.sleep(0.01)
    assert sorted(started) == ["a", "b"]  # both running at once
    s = jobs.status(a)
    assert s["state"] == "running" and s["fraction"] == 0.5 and "half way" in s["text"]
    gate.set()
    assert jobs.wait(a)["state"] == "done" and jobs.wait(b)["state"] == "done"
    assert (jobs.result(a), jobs.result(b)) == ("a", "b")

    def bad_input(progress):
        raise InputError("expected a number", file="x.csv", row=3)

    def model(progress):
        raise ModelError("no equilibrium\nat 600 kPa")

    def bug(progress):
        raise ZeroDivisionError("division by zero")

    e1, e2, e3 = (jobs.submit(n, f) for n, f in (("i", bad_input), ("m", model), ("b", bug)))
    assert jobs.wait(e1)["error"] == "error: x.csv:3: expected a number"
    assert jobs.wait(e2)["error"] == "failed: no equilibrium at 600 kPa"
    s3 = jobs.wait(e3)
    assert s3["error"].startswith("failed: unexpected ZeroDivisionError") and "\n" not in s3["error"]
    assert jobs.result(e1) is None and jobs.status("nope") is None
    # a cached job is reused while it exists
    k1 = jobs.submit("c", lambda p: 1, cache_key=("k",))
    assert jobs.submit("c", lambda p: 2, cache_key=("k",)) == k1
    jobs.shutdown()


def test_loopback_and_the_server_binds_a_free_port(app_store, tmp_path):
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.20")
    app, state = create_app(app_store, tmp_path / "out", max_upload_mb=5)
    srv = make_server(app, "127.0.0.1", 0)
    try:
        assert url_of(srv).startswith("http://127.0.0.1:") and srv.port > 0
        with pytest.raises(InputError, match=f"cannot serve on 127.0.0.1:{srv.port}"):
            make_server(app, "127.0.0.1", srv.port)
        assert app.server.config["MAX_CONTENT_LENGTH"] > 5e6 * 4 / 3
        assert not app.server.debug
        # Dash's graphs get the app's plotly.js bundle (hea/app/plotlyjs.py), not the full one
        assert app.server.test_client().get("/" + plotlyjs.DASH_PATH).data == plotlyjs.bundle_bytes()[0]
    finally:
        srv.server_close()
        state.close()


def run_hea(*args, **kw):
    return subprocess.run([sys.executable, "-m", "hea", *args], capture_output=True, text=True, timeout=120, **kw)


def test_hea_app_bad_options_are_one_line_exit_2(tmp_path):
    for args, needle in (
        (["--port", "70000"], "--port"),
        (["--max-upload-mb", "0"], "--max-upload-mb"),
        (["--db", str(tmp_path)], "folder"),
    ):
        r = run_hea("app", *args, cwd=tmp_path)
        assert r.returncode == 2, r.stderr
        assert needle in r.stderr and len(r.stderr.strip().splitlines()) <= 3 and "Traceback" not in r.stderr


def test_hea_app_help_lists_its_options():
    r = run_hea("app", "--help")
    assert r.returncode == 0
    for opt in ("--db", "--out", "--port", "--host", "--max-upload-mb"):
        assert opt in r.stdout


def test_hea_app_warns_for_a_non_loopback_host(app_store, tmp_path):
    import socket

    with socket.socket() as busy:
        busy.bind(("0.0.0.0", 0))
        busy.listen()
        port = busy.getsockname()[1]
        r = run_hea("app", "--db", str(app_store), "--host", "0.0.0.0", "--port", str(port), cwd=tmp_path)
    assert "warning: serving on 0.0.0.0, not this machine only" in r.stderr
    assert r.returncode == 2 and f"cannot serve on 0.0.0.0:{port}" in r.stderr and "Traceback" not in r.stderr
