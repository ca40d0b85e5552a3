"""The README's tour runs as written, in order, in a fresh folder laid out like a clone.

The block under "## A tour of the command line" is read from README.md, so whatever commands it holds are
the ones run. The folder holds links to the repository's tracked top-level files and folders (``data/``,
``examples/``, ...) and ``../shared`` beside it, and nothing any command wrote before: a command that reads
a file no earlier line wrote fails here. A line ending in ``# interactive`` (a server) is started, must stay
up (or exit 0) for a few seconds, and is then stopped.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hea_core.paths import shared_dir

ROOT = Path(__file__).resolve().parents[2]
HEADING = "## A tour of the command line"
INTERACTIVE = "# interactive"


def tour_lines(readme: str) -> list[str]:
    """The shell lines of the first fenced block after the tour heading (continuations joined)."""
    if HEADING not in readme:
        raise AssertionError(f"README.md has no {HEADING!r} section")
    rest = readme.split(HEADING, 1)[1]
    block = rest.split("```", 2)[1]
    lines, cur = [], ""
    for raw in block.splitlines():
        s = raw.rstrip()
        if cur:
            s = cur + " " + s.lstrip()
            cur = ""
        if s.endswith("\\"):
            cur = s[:-1].rstrip()
            continue
        if s.strip() and not s.lstrip().startswith("#"):
            lines.append(s.strip())
    return lines


def test_tour_lines_are_read_from_the_readme():
    lines = tour_lines((ROOT / "README.md").read_text())
    assert len(lines) >= 10 and all(line.startswith("hea ") for line in lines)
    assert tour_lines("## A tour of the command line\n\n```\nhea a \\\n  --b\n# note\n\nhea c\n```\n") == [
        "hea a --b",
        "hea c",
    ]


def _top_level_entries() -> list[str]:
    try:
        r = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, timeout=30)
        names = {line.split("/", 1)[0] for line in r.stdout.splitlines() if line} if r.returncode == 0 else set()
    except (OSError, subprocess.SubprocessError):
        names = set()
    return sorted(names or {"data", "examples", "README.md", "pyproject.toml"})


@pytest.fixture()
def clone_like(tmp_path):
    shared = shared_dir()
    if shared is None or not (shared / "data").is_dir():
        pytest.skip("../shared/data not present")
    work = tmp_path / "hea-toolkit"
    work.mkdir()
    for name in _top_level_entries():
        if (ROOT / name).exists() and not name.startswith("."):
            (work / name).symlink_to(ROOT / name)
    (tmp_path / "shared").symlink_to(shared)
    return work


@pytest.mark.slow
def test_readme_tour_runs_in_order(clone_like):
    lines = tour_lines((ROOT / "README.md").read_text())
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["HEA_PROGRESS"] = "0"
    env["MPLBACKEND"] = "Agg"
    for line in lines:
        if line.endswith(INTERACTIVE) or INTERACTIVE + ":" in line:
            _start_and_stop(line.split("#", 1)[0], clone_like, env)
            continue
        r = subprocess.run(["bash", "-c", line], cwd=clone_like, env=env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"README tour line failed (exit {r.returncode}): {line}\n{r.stderr[-2000:]}"
        if " --json" in line:  # one JSON document on stdout, whatever went to stderr
            json.loads(r.stdout)
    assert (clone_like / "tour" / "out" / "index.html").exists() or not any(x.startswith("hea pipeline") for x in lines)
    # the tour writes into tour/ only: nothing new beside the clone's own entries (make demo's out/, the
    # app's hea.db are left as they were)
    assert sorted(p.name for p in clone_like.iterdir() if not p.is_symlink()) == ["tour"]


def _start_and_stop(cmd: str, cwd: Path, env: dict, wait_s: float = 8.0) -> None:
    p = subprocess.Popen(
        ["bash", "-c", "exec " + cmd], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    t0 = time.monotonic()
    try:
        while time.monotonic() - t0 < wait_s:
            if p.poll() is not None:
                err = p.stderr.read().decode(errors="replace")
                assert p.returncode == 0, f"README tour line failed (exit {p.returncode}): {cmd}\n{err[-2000:]}"
                return
            time.sleep(0.2)
    finally:
        if p.poll() is None:
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
