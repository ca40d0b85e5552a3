"""Fixtures of the app's tests: a store filled as ``hea app`` fills it, a small store."""

from __future__ import annotations

import shutil

import pytest

from hea_core.paths import data_path


@pytest.fixture(scope="session")
def app_store(tmp_path_factory):
    """A store created as ``hea app`` creates it on first start (bundled data + SRMD when present)."""
    from hea.app.services.store import create_store

    db = tmp_path_factory.mktemp("appstore") / "hea.db"
    create_store(db)
    return db


@pytest.fixture
def small_store(tmp_path):
    """A store with the NR and PUR bundled tests only (fits in a second or two)."""
    from bench.store import Store

    src = tmp_path / "src"
    src.mkdir()
    for name in (
        "force_NR.csv",
        "force_PUR.csv",
        "bending_NR.lvm",
        "bending_NR.yaml",
        "bending_PUR.lvm",
        "bending_PUR.yaml",
    ):
        shutil.copy(data_path("bench", name), src / name)
    db = tmp_path / "small.db"
    with Store(db) as st:
        rep = st.ingest([src])
    assert not rep.rejected
    return db
