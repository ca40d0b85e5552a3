"""Bundled data is found from a plain wheel, not only from the editable install."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if r.returncode != 0:
        pytest.skip(f"wheel build unavailable here: {r.stderr[-300:]}")
    return next(out.glob("hea_toolkit-*.whl"))


def test_wheel_carries_the_bundled_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for rel in (
        "hea_core/data/elastomers.csv",
        "hea_core/data/bench/force_PDMS.csv",
        "hea_core/data/bench/bending_PDMS.lvm",
        "hea_core/data/bench/force_PDMS_turns.tdms",
        "hea_core/data/design/design.json",
        "hea_core/data/elastomers/synthetic_ogden3.csv",
    ):
        assert rel in names, rel
    for pkg in ("elastomers", "actuator_design", "bench", "control", "vision"):
        assert f"{pkg}/__init__.py" in names


def test_installed_wheel_finds_data(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    code = (
        "from hea_core.paths import data_path; p = data_path('elastomers.csv'); "
        "print(p); assert p.is_file() and 'site' in str(p)"
    )
    r = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"},
    )
    assert r.returncode == 0, r.stderr
