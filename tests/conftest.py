"""Shared fixtures: paths to the real measurements in ../shared/data."""

from __future__ import annotations

from pathlib import Path

import pytest

from hea_core.paths import shared_dir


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
