"""``hea app`` end to end in headless Chromium (Debian's ``chromium``; ``.ci/run`` installs it).

One server per module: ``hea app --port 0`` in a subprocess on a new store (so its first start is tested
too, and at the end its stop by SIGTERM), one browser. The tests open every page, upload a good and a bad
bench file and an over-size one, map a lab file's channels, run a small sweep in two tabs at once, a short
drive scenario, position statistics over 20 runs (and a bad option) and the measurement of a rendered frame,
and compare the numbers shown with the library's for the same inputs; without a browser, the same server
refuses a chunked body over its limit while it streams. A screenshot of each page is saved in the session's
temporary folder (``pytest --basetemp DIR`` keeps them).
"""

from __future__ import annotations

import json
import math
import os
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hea.app.services import bench as bench_services
from hea.app.services import design as design_services
from hea.app.services import drive as drive_services
from hea.app.services import materials as materials_services
from hea.app.services import store as store_services
from hea.app.services import vision as vision_services
from tests.app.helpers import write_bad, write_good

pytestmark = pytest.mark.browser
sync_api = pytest.importorskip("playwright.sync_api")

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
LIMIT_MB = 1.0
SLOW = 120_000  # ms: the first visit of Materials fits every group of the new store


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    root = tmp_path_factory.mktemp("app")
    db, out, tmp = root / "hea.db", root / "out", root / "tmp"
    tmp.mkdir()
    proc = subprocess.Popen(
        [sys.executable, "-m", "hea", "app", "--db", str(db), "--out", str(out), "--port", "0"]
        + ["--max-upload-mb", str(LIMIT_MB)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        cwd=root,
        env={**os.environ, "TMPDIR": str(tmp)},  # its upload folder, alone in there
    )
    url = proc.stdout.readline().strip()
    if not url.startswith("http://127.0.0.1:"):
        proc.kill()
        pytest.fail(f"hea app did not print its URL: {url!r}")
    yield {"url": url, "db": db, "out": out, "root": root, "proc": proc, "tmp": tmp}
    if proc.poll() is None:
        proc.terminate()
        proc.wait(timeout=60)


@pytest.fixture(scope="module")
def browser(server):
    if not Path(CHROMIUM).exists():
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} missing: .ci/run installs Debian's chromium")
        pytest.skip("no chromium (apt-get install chromium chromium-driver)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def page(browser, server):
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    errors = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.errors = errors
    yield pg
    ctx.close()


@pytest.fixture(scope="module")
def shots(server):
    d = server["root"] / "screenshots"
    d.mkdir()
    return d


def go(page, server, path, ready, timeout=30_000):
    page.goto(server["url"].rstrip("/") + path)
    page.wait_for_selector(ready, timeout=timeout)


def cell(page, table, col, row=0):
    return page.locator(f"#{table} .ag-center-cols-container .ag-row[row-index='{row}'] [col-id='{col}']").inner_text()


def grid_value(page, table, key_col, key, value_col):
    """The ``value_col`` cell of the row whose ``key_col`` reads ``key`` (rows of the first grid page)."""
    rows = page.locator(f"#{table} .ag-center-cols-container .ag-row")
    for i in range(rows.count()):
        r = rows.nth(i)
        if r.locator(f"[col-id='{key_col}']").inner_text().strip() == key:
            return r.locator(f"[col-id='{value_col}']").inner_text().strip()
    raise AssertionError(f"no row {key!r} in {table}")


def close(shown: str, value: float, digits: int = 4):
    """A number shown to ``digits`` significant digits is the library's ``value``."""
    return float(shown) == pytest.approx(value, rel=0.6 * 10 ** (1 - digits), abs=1e-12)


def wait_until(fn, timeout_s=60.0):
    """Poll ``fn`` (a check reading the page) until it is true; a page still updating may raise meanwhile."""
    t0 = time.monotonic()
    while True:
        try:
            if fn():
                return
        except (AssertionError, sync_api.Error):
            pass
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError("the page did not show the expected result in time")
        time.sleep(0.2)


def drawn(page, graph_id):
    """The trace types of a graph that plotly.js drew: a type the served bundle lacks (hea/app/plotlyjs.py)
    has no module there and is left out of the picture without an error."""
    return page.evaluate(
        "id => (document.querySelector('#' + id + ' .js-plotly-plot')._fullData || [])"
        ".filter(t => t._module && t.visible === true).map(t => t.type)",
        graph_id,
    )


def store_state(db):
    from bench.store import Store

    with Store(db) as st:
        return st.tests().to_json(), st.sources().to_json(), len(st.points()), st.integrity()


def test_server_started_on_loopback_and_filled_the_store(server):
    assert re.match(r"http://127\.0\.0\.1:\d+/$", server["url"])
    c = store_services.store_counts(server["db"])
    assert c["force"] == 9 and c["bending"] == 9


def test_bench_upload_good_bad_and_too_large(page, server, shots, tmp_path):
    go(page, server, "/bench", "#bench-tests .ag-row")
    page.wait_for_selector("#bench-curves .main-svg")
    page.screenshot(path=shots / "app_bench.png", full_page=True)
    good = write_good(tmp_path / "good_app.csv")
    page.set_input_files("#bench-upload input[type=file]", str(good))
    page.wait_for_selector("#bench-ingest-summary:has-text('1 ingested')")
    assert "good_app" in page.inner_text("#bench-ingest-table")
    # the store records the user's file name as the source, not the upload's temporary path
    sources = [t["source"] for t in bench_services.list_tests(server["db"])["tests"] if "good_app" in t["source"]]
    assert sources == ["good_app.csv"]
    n = len(bench_services.list_tests(server["db"])["tests"])
    page.wait_for_selector(f"#bench-tests:has-text('of {n}')")
    before = store_state(server["db"])
    bad, line = write_bad(tmp_path / "bad_app.csv")
    page.set_input_files("#bench-upload input[type=file]", str(bad))
    msg = page.wait_for_selector("#bench-ingest-message").inner_text()
    assert msg == (
        "error: 1 of 1 files rejected, nothing stored from them; first: "
        f"bad_app.csv:{line}, column 'force_N': 'abc' is not a number"
    )
    assert f"bad_app.csv:{line}" in page.inner_text("#bench-problems")
    assert store_state(server["db"]) == before
    big = tmp_path / "big.csv"
    big.write_bytes(b"0" * int(1.2e6))
    page.set_input_files("#bench-upload input[type=file]", str(big))
    page.wait_for_selector("#bench-msg:has-text('over the 1 MB limit')")
    assert store_state(server["db"]) == before
    assert not list(server["tmp"].glob("hea-app-uploads-*/*/big.csv"))
    with page.expect_download() as dl:
        page.click("#bench-tests button.csv")
    import pandas as pd

    csv = pd.read_csv(dl.value.path(), encoding="utf-8-sig")
    assert list(csv.columns) == bench_services.TEST_COLUMNS
    assert len(csv) == len(bench_services.list_tests(server["db"])["tests"])


def memory_kB(pid, key):
    """``VmRSS`` or ``VmHWM`` (peak) of process ``pid``, kB (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise AssertionError(f"no {key} in /proc/{pid}/status")


def test_a_chunked_body_over_the_limit_is_refused_while_it_streams(server):
    """300 MB without Content-Length (chunked, 1 MB pieces) to the live server (1 MB limit): it answers 413
    after reading about its request limit, while the body is still being sent, and holds none of the rest:
    its peak memory grows far less than the body (loosely: < 100 MB)."""
    pid = server["proc"].pid
    try:
        Path(f"/proc/{pid}/clear_refs").write_text("5")  # the peak (VmHWM) starts again from the current size
    except OSError:
        pass
    rss0 = memory_kB(pid, "VmRSS")
    port = int(re.search(r":(\d+)/", server["url"]).group(1))
    piece = b"0" * (1 << 20)
    chunk = b"%x\r\n" % len(piece) + piece + b"\r\n"
    sent, answered_at, answer = 0, None, b""
    with socket.create_connection(("127.0.0.1", port), timeout=30) as s:
        s.sendall(
            f"POST /_dash-update-component HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
            "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n".encode()
        )
        try:
            while sent < 300 * len(piece):
                if answered_at is None and select.select([s], [], [], 0)[0]:
                    answered_at = sent
                    answer = s.recv(65536)
                s.sendall(chunk)  # after the answer the server reads on and drops the rest (werkzeug)
                sent += len(piece)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server closed the connection: it stopped reading
        if answered_at is None:
            answered_at = sent
            answer = s.recv(65536)
    head, _, text = answer.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 413"), head
    assert b"upload over the 1 MB limit" in text
    assert answered_at < 50 * len(piece)  # the answer came after a few MB, not after the body
    grown = memory_kB(pid, "VmHWM") - rss0
    assert grown < 100_000, f"the server's peak memory grew by {grown / 1e3:.0f} MB for {sent / 1e6:.0f} MB sent"
    assert server["proc"].poll() is None


def test_bench_sidecar_form_quick_uploads_and_navigation_keep_the_page(page, server, tmp_path):
    from hea_core.paths import data_path

    go(page, server, "/bench", "#bench-upload")
    # two uploads in quick succession: both results are shown (the earlier one listed under the last)
    a, b = tmp_path / "quick_a.csv", tmp_path / "quick_b.csv"
    shutil.copy(data_path("bench", "force_PUR.csv"), a)
    shutil.copy(data_path("bench", "force_NR.csv"), b)
    page.set_input_files("#bench-upload input[type=file]", str(a))
    page.set_input_files("#bench-upload input[type=file]", str(b))
    page.wait_for_selector("#bench-earlier:has-text('quick_a.csv')", timeout=60_000)
    assert "quick_b.csv" in page.inner_text("#bench-ingest-table")
    # a LabVIEW file without its sidecar: the form maps its channels and writes the sidecar
    lvm = tmp_path / "lab_run.lvm"
    shutil.copy(data_path("bench", "bending_PDMS.lvm"), lvm)
    page.set_input_files("#bench-map-upload input[type=file]", str(lvm))
    page.wait_for_selector("#bench-map-write")
    assert "0.499376" in page.inner_text("#bench-map-rows")  # the first rows as written
    page.fill("#bench-map-material", "PDMS")
    page.fill("#bench-map-turns", "240")
    page.click("#bench-map-write")
    page.wait_for_selector("#bench-map-verdict:has-text('ingestible with this sidecar')")
    assert "Pressure (bar): pressure_bar" in page.inner_text("#bench-map-yaml")
    assert str(tmp_path) not in page.inner_text("#page-bench")
    # its ingest shows in the tests list and the store line at once (no filter change, no other upload)
    page.click("#bench-map-ingest")
    page.wait_for_selector("#bench-map-msg:has-text('lab_run.lvm with its sidecar: 1 ingested')", timeout=60_000)
    tests = bench_services.list_tests(server["db"])["tests"]
    assert any(t["source"] == "lab_run.lvm" for t in tests)
    bending = sum(t["kind"] == "bending" for t in tests)
    page.wait_for_selector(f"#bench-tests:has-text('of {len(tests)}')", timeout=30_000)
    page.wait_for_selector(f"#bench-store-info:has-text('and {bending} bending tests')")
    # the page keeps all of it through a visit of another page
    page.click("#nav-drive")
    page.wait_for_selector("#drv-run")
    page.click("#nav-bench")
    page.wait_for_selector("#bench-map-verdict:has-text('ingestible with this sidecar')")
    assert page.input_value("#bench-map-material") == "PDMS"


def test_design_sweep_in_two_tabs_matches_the_library(page, browser, server, shots):
    go(page, server, "/design", "#des-sweep-summary", timeout=60_000)
    page.wait_for_selector("#des-curves .gtitle", timeout=60_000)
    # the 3-D view is built when its tab is first shown, not with the page
    assert page.locator("#des-mesh .gtitle").count() == 0
    page.click("#des-tab-3d")
    page.wait_for_selector("#des-mesh .gtitle:has-text('Bent at')", timeout=60_000)
    page.screenshot(path=shots / "app_design.png", full_page=True)
    # tube and both fibres, drawn by the mesh3d module the bundle registers on first use
    assert drawn(page, "des-mesh") == ["mesh3d"] * 3
    other = page.context.new_page()
    go(other, server, "/design", "#des-sweep-summary", timeout=60_000)
    runs = {page: "0:400:50", other: "0:400:80"}
    for pg, turns in runs.items():
        for m in ("PUR", "TPE"):
            pg.uncheck(f"#des-materials input[value='{m}']")
        pg.fill("#des-turns", turns)
        pg.press("#des-turns", "Tab")
    for pg in runs:
        pg.click("#des-run")
    for pg, turns in runs.items():
        n = len(range(0, 401, int(turns.split(":")[2])))
        pg.wait_for_selector(f"#des-sweep-summary:has-text('{2 * n} designs')", timeout=60_000)
        df = design_services.run_sweep("NR,PDMS", turns)
        summary, choice = design_services.choose(df, 200.0, 30.0, "max-angle")
        # the choice table follows the Pareto figure by one callback
        wait_until(
            lambda pg=pg, c=choice: (
                grid_value(pg, "des-choice-table", "quantity", "fiber turns", "value") == str(c["fiber_turns"])
            ),
            30,
        )
        assert grid_value(pg, "des-choice-table", "quantity", "material", "value") == choice["material"]
        shown = grid_value(pg, "des-choice-table", "quantity", "bending at the operating pressure", "value")
        assert close(shown, __import__("math").degrees(choice["angle_op_rad"]))
        shown = grid_value(pg, "des-choice-table", "quantity", "blocked force at the operating pressure", "value")
        assert close(shown, choice["force_op_N"])
    other.close()


def test_drive_short_scenario_matches_the_library(page, server, shots):
    go(page, server, "/drive", "#drv-paper .ag-row", timeout=60_000)
    page.wait_for_selector("#drv-fig-0 .gtitle", timeout=30_000)
    page.screenshot(path=shots / "app_drive.png", full_page=True)
    page.fill("#drv-duration", "2")
    page.press("#drv-duration", "Tab")
    page.click("#drv-run")
    wait_until(lambda: grid_value(page, "drv-metrics", "metric", "duration_s", "value") == "2")
    doc, _ = drive_services.simulate("chirp", None, 2.0)
    for k in ("rms_error_kPa", "max_error_kPa", "valve_switches", "min_command_ms"):
        assert close(grid_value(page, "drv-metrics", "metric", k, "value"), doc[k]), k
    assert close(grid_value(page, "drv-paper", "quantity", "shortest valve command (ms)", "paper"), 5.0)


def drive_field(page, key):
    """The text field of a Drive option (Dash writes a pattern-matching id as sorted JSON)."""
    return page.locator(f"""#drv-options input[id='{{"key":"{key}","type":"drv-opt"}}']""")


def test_drive_position_statistics_match_the_library(page, server, shots):
    go(page, server, "/drive", "#drv-paper .ag-row", timeout=60_000)
    page.click("#drv-scenario")
    page.locator(".dash-dropdown-option").filter(has_text=re.compile(r"^\s*position\s*$")).first.click()
    page.wait_for_selector("#drv-options .flabel:has-text('runs over random targets')")
    labels = page.inner_text("#drv-options")
    for shown in (
        "valve modulation schedule",
        "camera noise, Gaussian RMS at the tip (mm)",
        "camera frame rate (frames/s)",
    ):
        assert shown in labels
    assert "image processing latency (ms)" in labels and "modulation period" not in labels
    assert drive_field(page, "repeats").input_value() == str(drive_services.DEFAULT_REPEATS)
    # bad input: a message naming the field and what it takes, nothing run
    drive_field(page, "repeats").fill("abc")
    drive_field(page, "repeats").press("Tab")
    page.click("#drv-run")
    page.wait_for_selector("#drv-msg:has-text(\"parameter repeats='abc': expected an integer 1..1000\")")
    drive_field(page, "repeats").fill("20")
    drive_field(page, "noise_mm").fill("0.2")
    drive_field(page, "noise_mm").press("Tab")
    page.click("#drv-run")
    page.wait_for_selector("#drv-stats .ag-row", timeout=60_000)
    page.wait_for_selector("#drv-fig-hist .gtitle", timeout=30_000)
    assert page.inner_text("#drv-msg") == ""
    assert drawn(page, "drv-fig-hist") and set(drawn(page, "drv-fig-hist")) == {"histogram"}
    doc, _ = drive_services.simulate("position", None, None, {"repeats": 20, "noise_mm": 0.2})
    for q, k in (
        ("final position error, median (mm)", "final_error_mm_p50"),
        ("final position error, 95th percentile (mm)", "final_error_mm_p95"),
        ("settled fraction (no valve switch in the last 0.5 s)", "settled_fraction"),
    ):
        assert close(grid_value(page, "drv-stats", "quantity", q, "simulation"), doc[k]), q
    assert "Gaussian noise of 0.2 mm RMS" in page.inner_text("#drv-noise-model")
    time.sleep(0.5)  # let the figures finish their transition before the picture
    page.screenshot(path=shots / "app_drive_statistics.png", full_page=True)
    assert page.errors == []


def test_vision_measures_an_uploaded_rendered_frame(page, server, shots, tmp_path):
    import cv2

    go(page, server, "/vision", "#vis-measurement .ag-row", timeout=60_000)
    page.screenshot(path=shots / "app_vision.png", full_page=True)
    r = vision_services.rig()
    cam = r.calib.save(tmp_path / "cam.json")
    img, truth = vision_services.render_frame(45, 5)
    png = tmp_path / "frame45.png"
    cv2.imwrite(str(png), img)
    page.check("#vis-calsrc input[value='upload']")
    page.set_input_files("#vis-cal-upload input[type=file]", str(cam))
    page.wait_for_selector("#vis-cal-table .ag-row")
    page.set_input_files("#vis-frame-upload input[type=file]", str(png))
    page.wait_for_selector("#vis-overlay .main-svg")
    page.wait_for_selector("#vis-frame-name:has-text('frame45.png')", timeout=60_000)
    assert drawn(page, "vis-overlay")[0] == "image"
    m, _ = vision_services.measure_image(png, vision_services.calibration_from_file(cam), (70, 50), 0, 20)
    d = m.to_dict()
    for q, k in (
        ("tip x", "tip_x_mm"),
        ("tip y", "tip_y_mm"),
        ("bending angle", "angle_deg"),
        ("curvature", "curvature_1_per_m"),
    ):
        assert close(grid_value(page, "vis-measurement", "quantity", q, "measured"), d[k]), q
    assert abs(d["angle_deg"] - 45) < 1.0


@pytest.mark.usefixtures("shared_data")  # the store's tensile tests come from ../shared
def test_materials_page_shows_the_comparison(page, server, shots):
    page.goto(server["url"].rstrip("/") + "/materials")
    wait_until(
        lambda: page.locator("#materials-conclusions li").count() > 0 or page.inner_text("#materials-msg"), SLOW / 1e3
    )
    assert page.inner_text("#materials-msg") == ""
    page.wait_for_selector("#mat-fit-fig .main-svg", timeout=SLOW)
    page.wait_for_selector("#materials-fig2 .main-svg")
    time.sleep(0.5)  # let the figures finish their transition before the picture
    page.screenshot(path=shots / "app_materials.png", full_page=True)
    page.click("#materials-figtabs >> text=Fig. 3")
    page.wait_for_selector("#materials-fig3 .main-svg")
    assert drawn(page, "materials-fig3") == ["bar"]
    c = materials_services.material_comparison(server["db"])
    shown = page.inner_text("#materials-conclusions")
    for sentence in c.conclusions:
        assert sentence in shown
    assert page.errors == []


def test_design_inverse_panel_shows_the_fem_checked_answer(page, server, shots):
    """The Inverse panel: one angle target, NR, a short tube, one FEM check on the tiny mesh; what it shows
    is the answer the server wrote into design.json (the Drive page's design)."""
    go(page, server, "/design", "#inv-run", timeout=60_000)
    for sel, v in (("#inv-angle", "18"), ("#inv-at", "100"), ("#inv-force", ""), ("#inv-volume", "")):
        page.fill(sel, v)
        page.press(sel, "Tab")
    # one section (wall 3 mm, r_in 4.5 mm) keeps the search short: the FEM check is what this test is about
    for sel, v in (("#inv-length", "60:90"), ("#inv-wall", "3:3"), ("#inv-rin", "4.5:4.5")):
        page.fill(sel, v)
        page.press(sel, "Tab")
    for m in ("TPE", "PDMS"):
        page.uncheck(f"#inv-materials input[value='{m}']")
    page.fill("#inv-fem", "1")
    page.press("#inv-fem", "Tab")
    page.check("#inv-mesh input[value='tiny']")
    page.click("#inv-run")
    page.wait_for_selector("#inv-verdict", timeout=240_000)
    page.wait_for_selector("#inv-3d .gtitle:has-text('Chosen: NR')", timeout=30_000)
    assert {"mesh3d", "scatter3d"} <= set(drawn(page, "inv-3d"))
    time.sleep(0.5)
    page.screenshot(path=shots / "app_design_inverse.png", full_page=True)
    doc = json.loads((server["out"] / "app" / "design.json").read_text())
    assert page.inner_text("#inv-verdict") == doc["choice"]["verdict"]
    assert grid_value(page, "inv-chosen", "quantity", "material", "value") == doc["design"]["material"] == "NR"
    assert close(grid_value(page, "inv-chosen", "quantity", "wall", "value"), doc["design"]["wall_thickness_m"] * 1e3)
    fem = doc["choice"]["fem_check"]
    assert fem["met"] and fem["mesh"] == "tiny"
    assert math.degrees(fem["responses"]["angle_rad"][0]) == pytest.approx(18.0, rel=0.02)
    assert page.errors == []


def test_rig_runs_on_the_emulator_live_and_stops(page, server, shots):
    """Connect to the emulator, run a short chirp with live plots and counters, then the emergency stop."""
    go(page, server, "/rig", "#rig-connect")
    assert page.locator("#rig-estop").is_visible()
    page.click("#rig-connect")
    wait_until(lambda: "connected: emulator" in page.inner_text("#rig-msg"), 240)
    page.fill("#rig-duration", "1")
    page.click("#rig-start")
    try:
        wait_until(lambda: "chirp: complete" in page.inner_text("#rig-status"), 240)
    except AssertionError:
        raise AssertionError(page.inner_text("#rig-status") + " | " + page.inner_text("#rig-msg")) from None
    assert "rms_error_kPa" in page.inner_text("#rig-status")
    assert page.locator("#rig-fig-p .scatterlayer .trace").count() == 2
    assert grid_value(page, "rig-counters-table", "name", "host crc", "value") == "0"
    page.screenshot(path=shots / "app_rig.png", full_page=True)
    from rig.store import runs

    assert runs(server["db"])["status"].tolist() == ["complete"]
    page.click("#rig-estop")
    wait_until(lambda: "emergency stop" in page.inner_text("#rig-msg"), 30)


def pick(page, dropdown, option):
    page.click(f"#{dropdown}")
    page.locator(".dash-dropdown-option").filter(has_text=re.compile(rf"^\s*{option}\s*$")).first.click()


def test_rig_shows_the_render_cameras_frame_with_the_measured_centreline(page, server, shots):
    """The emulator's render camera: the position loop on the measured tip, the page showing the latest frame
    with the centreline the host measured on it (the frame's own numbers, from the run's frame.json). On a
    machine loaded past its cores the host can stall past the 50 ms watchdog and the run ends in the safe
    state (perf/RESULTS.md, rig): the page then shows that status and still the last frame, which is what
    this test checks."""
    go(page, server, "/rig", "#rig-connect")
    pick(page, "rig-camera", "render")
    pick(page, "rig-exp", "position")
    page.click("#rig-connect")
    wait_until(lambda: "(camera render)" in page.inner_text("#rig-msg"), 240)
    page.fill("#rig-duration", "2")
    page.click("#rig-start")
    try:
        wait_until(lambda: re.match(r"position: (complete|.*watchdog)", page.inner_text("#rig-status")), 240)
        wait_until(lambda: page.locator("#rig-fig-tip .imagelayer image").count() == 1, 30)
    except AssertionError:
        raise AssertionError(page.inner_text("#rig-status") + " | " + page.inner_text("#rig-msg")) from None
    title = page.locator("#rig-fig-tip .gtitle").text_content()
    run_dir = max((server["out"] / "rig").iterdir())
    frame = json.loads((run_dir / "frame.json").read_text())
    assert f"Camera frame {frame['i']} " in title and frame["ok"] and "not measured" not in title
    # the centreline trace drawn over the frame is the host's measurement of that frame
    assert page.locator("#rig-fig-tip .scatterlayer .trace").count() == 2
    src = page.locator("#rig-fig-tip .imagelayer image").evaluate(
        "e => e.getAttribute('href') || e.getAttribute('xlink:href') || ''"
    )
    assert src.startswith("data:image/jpeg;base64,") and src.endswith(frame["jpeg_base64"][-40:])
    page.locator("#rig-fig-tip").screenshot(path=shots / "app_rig_camera.png")
    page.screenshot(path=shots / "app_rig_render.png", full_page=True)
    assert page.errors == []


def test_sigterm_stops_the_app_and_removes_its_upload_folder(server):
    """Last of this file: a service manager's stop (SIGTERM) ends ``hea app`` as Ctrl-C does, exit code 0,
    and its upload folder is removed."""
    folders = list(server["tmp"].glob("hea-app-uploads-*"))
    assert len(folders) == 1 and folders[0].is_dir()
    proc = server["proc"]
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 0
    assert not folders[0].exists()
