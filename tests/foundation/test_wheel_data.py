"""Bundled data is found from a plain wheel, not only from the editable install."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel_build(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if r.returncode != 0:
        pytest.skip(f"wheel build unavailable here: {r.stderr[-300:]}")
    return out, r.stdout + r.stderr


@pytest.fixture(scope="module")
def wheel(wheel_build):
    return next(wheel_build[0].glob("hea_toolkit-*.whl"))


def packaging_warnings(output: str) -> list[str]:
    """setuptools' warnings in pip's output (its ``!!`` banners and ``...Warning:`` lines); pip's own notes
    about this machine's index configuration ("WARNING: Location ... is ignored") are not packaging's."""
    return [
        line.strip()
        for line in output.splitlines()
        if ("Warning:" in line or line.strip() == "!!" or "SetuptoolsDeprecation" in line)
        and "Location 'file:" not in line
    ]


def test_wheel_build_prints_no_setuptools_warnings(wheel_build):
    assert packaging_warnings(wheel_build[1]) == []


@pytest.mark.slow
def test_editable_install_prints_no_setuptools_warnings(tmp_path):
    """`pip install -e .` (what `make venv` runs) into an empty venv: no license-table, package-data or
    editable-layout warnings (the flat layout with hea_core/data a link to data/ keeps it one .pth)."""
    venv = tmp_path / "v"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(venv / "bin" / "python"),
            "install",
            "--no-deps",
            "-e",
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if r.returncode != 0:
        pytest.skip(f"editable install unavailable here: {r.stderr[-300:]}")
    assert packaging_warnings(r.stdout + r.stderr) == []
    code = "from hea_core.paths import data_path; assert data_path('bench', 'force_PDMS.csv').is_file()"
    subprocess.run([str(venv / "bin" / "python"), "-c", code], check=True, cwd=tmp_path, timeout=60)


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
