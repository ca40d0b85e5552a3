"""Shared fixtures: paths to the real measurements in ../shared/data, and the compiled kernels, once.

Compiled kernels. numba's on-disk cache goes to ``.numba-cache/`` in the checkout (``NUMBA_CACHE_DIR``, set
here before anything imports numba unless it is set already, as ``make test`` does); xdist workers and the
CLI subprocesses that tests start share it, and CI keeps it for the length of its run. With workers
(``-n``), the main process starts one subprocess per package with kernels (control, vision) that compiles
them (or loads them, when the cache is warm) while the workers already run the tests that need none; each
holds a lock file in the cache folder until it is done. The first test of a process that needs a
package's kernels waits for that lock, then loads them (:func:`compiled_kernels`, about a second), so no
test pays for compilation (about a minute of it in a fresh clone) and nothing compiles twice.
"""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba-cache"))

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from hea_core.paths import shared_dir  # noqa: E402

# no time limit per example: speed is measured in perf/, and a loaded machine or coverage tracing must not
# fail a property test (hypothesis' default deadline is 200 ms an example)
settings.register_profile("hea", deadline=None)
settings.load_profile("hea")

try:
    import fcntl
except ImportError:  # not POSIX: the main process waits for the warm-ups before the workers start
    fcntl = None

#: packages with compiled kernels, and the test folders whose tests run them (the application's tests,
#: in foundation/ and app/, run both; bench, elastomers and actuator_design import neither)
KERNELS = {"control": ("control", "foundation", "app"), "vision": ("vision", "foundation", "app")}

#: the warm-up subprocess: take the package's lock, say so, compile or load, release by exiting
_WARM_SCRIPT = """
import sys, time
import conftest
with conftest.kernel_lock(sys.argv[1], exclusive=True):
    print("locked", flush=True)
    t0 = time.perf_counter()
    conftest.warm_up(sys.argv[1])()
    print(f"{time.perf_counter() - t0:.1f}", flush=True)
"""


def warm_up(pkg: str):
    """``<pkg>.warmup.warm_up``."""
    return importlib.import_module(f"{pkg}.warmup").warm_up


@contextmanager
def kernel_lock(pkg: str, exclusive: bool = False):
    """The lock that a warm-up of ``pkg`` holds exclusively; shared, it waits for that warm-up to end."""
    if fcntl is None:
        yield
        return
    cache = Path(os.environ["NUMBA_CACHE_DIR"])
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / f".warm-up-{pkg}.lock", "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _packages_for(paths) -> list[str]:
    """Packages whose kernels the tests under ``paths`` (files or folders) may run."""
    tests = ROOT / "tests"
    want = set()
    for p in paths:
        p = Path(p).resolve()
        if p == tests or tests.is_relative_to(p):
            return list(KERNELS)
        if p.is_relative_to(tests):
            folder = p.relative_to(tests).parts[0]
            want |= {pkg for pkg, folders in KERNELS.items() if folder in folders}
    return [pkg for pkg in KERNELS if pkg in want]


_warm_ups: dict = {}  # package -> warm-up process, in the main process of an xdist run


def pytest_sessionstart(session):
    """With xdist, start compiling the kernels before the workers start (xdist starts them after this)."""
    config = session.config
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return  # a worker, or no workers: compiled_kernels does it in this process
    path = os.pathsep.join(p for p in (str(ROOT / "tests"), os.environ.get("PYTHONPATH")) if p)
    for pkg in _packages_for(str(a).split("::")[0] for a in (config.args or ["tests"])):
        proc = subprocess.Popen(
            [sys.executable, "-c", _WARM_SCRIPT, pkg],
            cwd=ROOT,
            env=dict(os.environ, PYTHONPATH=path),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        proc.stdout.readline()  # "locked": from here on a worker that needs pkg waits for the lock
        _warm_ups[pkg] = proc
        if fcntl is None:
            proc.wait()


def pytest_terminal_summary(terminalreporter):
    for pkg, proc in _warm_ups.items():
        rest = proc.communicate()[0]
        if proc.returncode == 0:
            took = rest.strip().splitlines()[-1]
            terminalreporter.write_line(
                f"kernels of {pkg}: compiled or loaded in {took} s, beside the tests "
                f"(NUMBA_CACHE_DIR={os.environ['NUMBA_CACHE_DIR']})"
            )
        else:
            terminalreporter.write_line(f"warm-up of {pkg} FAILED (exit {proc.returncode}):\n{rest[-3000:]}")


class _Kernels:
    """Per test process: which packages' kernels are loaded (or the error that loading them raised)."""

    def __init__(self):
        self.done: dict = {}

    def ensure(self, pkg: str) -> None:
        if pkg not in self.done:
            try:
                with kernel_lock(pkg):  # waits while the main process's warm-up of pkg runs
                    pass
                warm_up(pkg)()
                self.done[pkg] = None
            except Exception as exc:  # every test that needs them fails with this error, not only the first
                self.done[pkg] = exc
        if self.done[pkg] is not None:
            raise self.done[pkg]


@pytest.fixture(scope="session")
def kernels() -> _Kernels:
    """The session's record of loaded kernels: each package's are loaded (or compiled) once."""
    return _Kernels()


#: the order files are handed out in (``make test`` passes ``--no-loadscope-reorder``, so xdist gives files to
#: workers in collection order rather than by test count): the longest first, so that no long file starts near
#: the end. In a fresh clone the first ~60 s are the kernels' compile: one worker waits in the pipeline's
#: end-to-end file for them, and the long files that need no kernels (actuator_design, bench) come next so
#: that the other worker keeps a core busy meanwhile instead of waiting too
SLOW_FIRST = (
    "tests/foundation/test_pipeline_e2e.py",
    "tests/actuator_design/test_fem_model.py",
    "tests/actuator_design/test_fem_contact.py",
    "tests/actuator_design/test_fem_sweep_cli.py",
    "tests/bench/test_store.py",
    "tests/actuator_design/test_mesh_files.py",
    "tests/actuator_design/test_volume_elastica.py",
    "tests/actuator_design/test_sweep_designfile.py",
    "tests/actuator_design/test_fem_quadratic.py",
    "tests/bench/test_reference_and_fit.py",
    "tests/actuator_design/test_fem_exact.py",
    "tests/bench/test_report.py",
    "tests/foundation/test_readme_tour.py",
    "tests/reliability/test_corpus.py",
    "tests/app/test_browser.py",
    "tests/foundation/test_wheel_data.py",
    "tests/app/test_services.py",
    "tests/app/test_uploads_jobs.py",
)


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}

    def key(item):
        try:
            rel = Path(str(item.path)).resolve().relative_to(ROOT).as_posix()
        except ValueError:
            rel = ""
        return rank.get(rel, len(rank))

    items.sort(key=key)  # stable: the other files keep their order


@pytest.fixture(autouse=True)
def compiled_kernels(kernels, request):
    """Before a test that may run compiled code, its packages' kernels are loaded: no test compiles."""
    for pkg in _packages_for([request.node.path]):
        kernels.ensure(pkg)


@pytest.fixture(scope="session")
def shared_data() -> Path:
    s = shared_dir()
    if s is None or not (s / "data").is_dir():
        pytest.skip("../shared/data not present")
    return s / "data"


@pytest.fixture(scope="session")
def srmd_dir(shared_data) -> Path:
    return shared_data / "soft-robotics-materials-database"


@pytest.fixture(scope="session")
def chessboard_dir(shared_data) -> Path:
    return shared_data / "opencv-chessboard"
