"""Speed of ``hea app`` in headless Chromium: page loads, the default sweep, loads while a sweep runs.

    .venv/bin/python perf/bench_app.py [--loads 5]
    .venv/bin/python perf/bench_app.py --cold [--loads 3]
    .venv/bin/python perf/bench_app.py --cold --compare URL [--page bench] [--loads 6]

``--compare URL``: cold loads of one page alternated between this checkout's server and another ``hea app``
already serving at URL (another commit, e.g. a ``git archive main`` copy run with ``PYTHONPATH`` on it and a
copy of the store), in turns so both see the same machine load: the time to the page's controls, each.

``--cold``: each load of each page in a new browser context (empty HTTP cache, as a first visit or a new
browser), after one warm-up visit of every page so the server's caches hold their results: the time to the
page's controls ("usable", as Playwright sees them, and "in page", as the page's own code first does), the
longest main-thread task after the controls are visible (what a click may wait for), "interactive" (the end
of the last long task: :func:`cold_loads`), the time to its first results, and the bytes transferred
(compressed) and decoded.

Starts ``hea app --port 0`` on a new store in a temporary folder (its first start fills the store; the
first visit of Materials fits every group, so each page is loaded once before timing) and drives Debian's
Chromium as the browser tests do. Prints, per page, the median and largest of ``--loads`` loads:

* ``layout``: from the navigation to the page's heading and controls on screen;
* ``content``: until the page's first results are drawn (Bench: the test table and a test's curves;
  Materials: the comparison figures; Design: the default sweep's Pareto figure, a cached sweep here;
  Drive: the default chirp's figure; Vision: the rendered frame measured);

each both as a full load (typing the address: HTML and Dash's bundles again) and as in-app navigation
(a click in the top bar: the layout callback only). Then the default sweep (turns 0:400:20 x PUR, TPE,
NR, PDMS x 61 pressures: 84 designs, 5124 points) from the click on "Run sweep" to its Pareto figure,
with the turns spelt differently each time so no cached result is reused, the same sweep in the library
alone (``hea.app.services.design.run_sweep``), and a full load of Bench while a 20 times larger sweep runs in
another tab.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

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
PAGES = {
    "bench": ("#bench-upload", "#bench-curves .gtitle"),
    "materials": ("#mat-fit", "#materials-fig2 .gtitle"),
    "design": ("#des-run", "#des-pareto .gtitle"),
    "drive": ("#drv-run", "#drv-fig-0 .gtitle"),
    "vision": ("#vis-measure", "#vis-measurement .ag-row"),
    "rig": ("#rig-start", "#rig-fig-p .main-svg"),
}
# the default turns range written five ways: the same sweep, five cache keys
SPELLINGS = ["0:400:20", "0.0:400:20", "0:400.0:20", "0:400:20.0", "0.0:400.0:20.0", "0:400:20.00", "0.00:400:20"]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--loads", type=int, default=7)
    ap.add_argument("--cold", action="store_true", help="loads in new browser contexts (empty cache)")
    ap.add_argument("--compare", metavar="URL", help="with --cold: alternate the loads with the server at URL")
    ap.add_argument("--page", default="bench", choices=sorted(PAGES), help="the page of --compare")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    from hea.app.services.design import run_sweep

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-m", "hea", "app", "--db", str(d / "hea.db"), "--out", str(d / "out"), "--port", "0"],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        url = proc.stdout.readline().strip().rstrip("/")
        print(f"first start (create and fill the store, start serving): {time.perf_counter() - t0:.2f} s")
        print(f"load average at start: {' '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores)")
        try:
            with sync_playwright() as p:
                b = p.chromium.launch(executable_path=chromium, args=FLAGS)
                page = b.new_page(viewport={"width": 1400, "height": 1000})
                for name, (_, content) in PAGES.items():  # warm-up: first visits compute and cache
                    page.goto(f"{url}/{name}")
                    page.wait_for_selector(content, timeout=300_000)
                if args.cold and args.compare:
                    compare_loads(b, {"this checkout": url, args.compare: args.compare.rstrip("/")}, args)
                    b.close()
                    return 0
                if args.cold:
                    cold_loads(b, url, args.loads)
                    b.close()
                    return 0
                print(
                    f"{'page':10s} {'full load: layout':>18s} {'content':>8s}   "
                    f"{'nav click: layout':>18s} {'content':>8s}   (median / max s)"
                )
                for name, (layout, content) in PAGES.items():
                    full_l, full_c, nav_l, nav_c = [], [], [], []
                    for _ in range(args.loads):
                        page.goto("about:blank")
                        t = time.perf_counter()
                        page.goto(f"{url}/{name}", wait_until="commit")
                        page.wait_for_selector(layout, timeout=60_000)
                        full_l.append(time.perf_counter() - t)
                        page.wait_for_selector(content, timeout=60_000)
                        full_c.append(time.perf_counter() - t)
                        # in-app navigation: away by the top bar, then back (no reload of the bundles)
                        away = "vision" if name != "vision" else "drive"
                        page.click(f"#nav-{away}")
                        page.wait_for_selector(PAGES[away][0], timeout=60_000)
                        t = time.perf_counter()
                        page.click(f"#nav-{name}")
                        page.wait_for_selector(layout, timeout=60_000)
                        nav_l.append(time.perf_counter() - t)
                        page.wait_for_selector(content, timeout=60_000)
                        nav_c.append(time.perf_counter() - t)

                    def mm(v):
                        return f"{statistics.median(v):.2f}/{max(v):.2f}"

                    print(f"{name:10s} {mm(full_l):>18s} {mm(full_c):>8s}   {mm(nav_l):>18s} {mm(nav_c):>8s}")
                page.goto(f"{url}/design")
                page.wait_for_selector("#des-pareto .gtitle", timeout=60_000)
                times = []
                for spelling in SPELLINGS[1 : 1 + min(args.loads, len(SPELLINGS) - 1)]:
                    page.fill("#des-turns", spelling)
                    page.press("#des-turns", "Tab")
                    old = page.inner_text("#des-sweep-status")
                    t = time.perf_counter()
                    page.click("#des-run")
                    page.wait_for_function(
                        "o => { const s = document.querySelector('#des-sweep-status'); "
                        "return s && s.innerText !== o && s.innerText.includes('done'); }",
                        arg=old,
                        timeout=60_000,
                    )
                    page.wait_for_selector("#des-pareto .gtitle", timeout=60_000)
                    times.append(time.perf_counter() - t)
                print(
                    f"default sweep, click to Pareto figure: median {statistics.median(times):.3f} s, "
                    f"max {max(times):.3f} s over {len(times)}"
                )
                lib = []
                for _ in range(3):
                    t = time.perf_counter()
                    run_sweep("PUR,TPE,NR,PDMS")
                    lib.append(time.perf_counter() - t)
                print(f"default sweep in the library (design.run_sweep, this process): best {min(lib):.3f} s of 3")
                other = b.new_page()
                other.goto(f"{url}/design")
                other.wait_for_selector("#des-pareto .gtitle", timeout=60_000)
                other.fill("#des-turns", "0:400:1")
                other.press("#des-turns", "Tab")
                t_sweep = time.perf_counter()
                other.click("#des-run")
                page.goto("about:blank")
                t = time.perf_counter()
                page.goto(f"{url}/bench", wait_until="commit")
                page.wait_for_selector("#bench-upload")
                lay = time.perf_counter() - t
                page.wait_for_selector("#bench-curves .gtitle")
                con = time.perf_counter() - t
                other.wait_for_selector("#des-sweep-status:has-text('0:400:1')", timeout=120_000)
                other.wait_for_selector("#des-sweep-status:has-text('done')", timeout=120_000)
                sweep_s = time.perf_counter() - t_sweep
                print(
                    f"bench page (full load) while a 20x sweep (401 turns, 97,844 points) runs in another tab: "
                    f"layout {lay:.2f} s, content {con:.2f} s; that sweep took {sweep_s:.2f} s click to done"
                )
                b.close()
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    return 0


_BYTES = (
    "['resource','navigation'].flatMap(t => performance.getEntriesByType(t))"
    ".reduce((a, e) => [a[0] + (e.transferSize || 0), a[1] + (e.decodedBodySize || 0)], [0, 0])"
)
# In the page from its first script on: when the controls are first visible to the page's own code (a 5 ms
# poll, which a long task holds up as it would hold up a click) and every main-thread task over 50 ms
# (PerformanceObserver 'longtask'), both in ms since the navigation started.
_WATCH = """(() => {
  const w = window.__heaLoad = {visible: null, tasks: []};
  new PerformanceObserver(l => l.getEntries().forEach(e => w.tasks.push([e.startTime, e.duration])))
    .observe({type: 'longtask', buffered: true});
  (function look() {
    const el = document.querySelector(%r);
    if (el && el.checkVisibility()) { w.visible = performance.now(); } else { setTimeout(look, 5); }
  })();
})();"""


def _after_visible(pg):
    """(controls visible in the page; the longest main-thread task ending after that; the end of the last
    task over 50 ms, or the visible time if later: "interactive"), seconds since the navigation started."""
    w = pg.evaluate("window.__heaLoad")
    after = [(d, t + d) for t, d in w["tasks"] if t + d > w["visible"]]
    longest = max((d for d, _ in after), default=0.0)
    interactive = max([w["visible"]] + [end for _, end in after])
    return w["visible"] / 1e3, longest / 1e3, interactive / 1e3


def cold_loads(browser, url, loads):
    """Every page loaded ``loads`` times, each in a new context (empty cache): median / largest seconds.

    "usable" is when Playwright finds the controls visible (its polling adds 0.1-0.5 s: an element added at
    0.3-1.5 s to a blank page was found 0.13-0.52 s late); "in page" when the page's own code first sees them;
    "longest task" the longest main-thread task that ends after that moment (the longest a click on the
    controls can wait for the browser); "interactive" the end of the last task over 50 ms seen until 1 s
    after the first results, or the "in page" time if later (Lighthouse's time to interactive, with that
    1 s quiet window instead of 5 s): from then on a click is answered without waiting for a long task.
    """
    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores)")
    print(
        f"{'page':10s} {'usable (controls)':>18s} {'in page':>10s} {'longest task':>13s} {'interactive':>12s} "
        f"{'first results':>14s} {'transferred':>12s} {'decoded':>9s}"
    )
    for name, (layout, content) in PAGES.items():
        usable, seen, longest, quiet, done, sizes = [], [], [], [], [], None
        for _ in range(loads):
            u, f, v, d, q, sizes = _cold_load(browser, f"{url}/{name}", layout, content)
            usable.append(u)
            done.append(f)
            seen.append(v)
            longest.append(d)
            quiet.append(q)

        def mm(v):
            return f"{statistics.median(v):.2f}/{max(v):.2f}"

        print(
            f"{name:10s} {mm(usable):>18s} {mm(seen):>10s} {mm(longest):>13s} {mm(quiet):>12s} {mm(done):>14s} "
            f"{sizes[0] / 1e6:9.2f} MB {sizes[1] / 1e6:6.2f} MB"
        )
    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores)")


def _cold_load(browser, page_url, layout, content):
    """One load of ``page_url`` in a new browser context (empty cache): ``(usable, first results, in page,
    longest task after, interactive, (transferred, decoded bytes))``, seconds (:func:`cold_loads`)."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
    ctx.add_init_script(_WATCH % layout)
    pg = ctx.new_page()
    t = time.perf_counter()
    pg.goto(page_url, wait_until="commit")
    pg.wait_for_selector(layout, timeout=120_000)
    usable = time.perf_counter() - t
    pg.wait_for_selector(content, timeout=120_000)
    done = time.perf_counter() - t
    time.sleep(1.0)  # the tasks after the first results (a figure's first draw) are reported
    v, d, q = _after_visible(pg)
    sizes = pg.evaluate(_BYTES)
    ctx.close()
    return usable, done, v, d, q, sizes


def compare_loads(browser, urls, args):
    """Cold loads of ``args.page`` on each server in turn (the order swapped every round): usable (Playwright),
    in page, the longest task after it and interactive (as :func:`cold_loads`), seconds."""
    layout, content = PAGES[args.page]
    for u in urls.values():  # a first visit: the other server's caches too
        pg = browser.new_page()
        pg.goto(f"{u}/{args.page}")
        pg.wait_for_selector(content, timeout=300_000)
        pg.close()
    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores)")
    times = {k: ([], [], [], []) for k in urls}
    for i in range(args.loads):
        for name in list(urls) if i % 2 == 0 else list(urls)[::-1]:
            u, _f, v, d, q, _sizes = _cold_load(browser, f"{urls[name]}/{args.page}", layout, content)
            for col, val in zip(times[name], (u, v, d, q)):
                col.append(val)
    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())} (2 cores)")
    for name, (u, v, d, q) in times.items():
        print(
            f"{args.page} on {name} ({len(u)} loads), median / largest: usable {statistics.median(u):.2f} / "
            f"{max(u):.2f} s, in page {statistics.median(v):.2f} / {max(v):.2f} s, longest task after it "
            f"{statistics.median(d):.2f} / {max(d):.2f} s, interactive {statistics.median(q):.2f} / {max(q):.2f} s"
        )


if __name__ == "__main__":
    raise SystemExit(main())
