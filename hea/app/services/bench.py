"""The Bench page's actions: ``hea bench ingest``, ``list``, ``show``, ``fit``."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from bench.fit import fit_all
from bench.store import FileResult, IngestReport, Store, expand_paths
from bench.stored import TEST_COLUMNS, rejection, stored_test
from hea.app.messages import error_line
from hea.app.services.common import noop, records, strip_prefix


def ingest(db, paths, display_root=None, source_names=None, progress=noop) -> dict:
    """Validate and store files (each in its own transaction, as ``hea bench ingest``).

    Returns ``{"report": <hea bench ingest --json>, "message": <the CLI's one-line error or None>}``; with
    ``display_root`` (the upload folder) the file names are shown as the user named them, without it.
    ``source_names`` (``{path: the user's file name}``, :attr:`hea.app.uploads.Batch.source_names`) is what
    the store records as each file's source instead of the upload's temporary path.
    """
    items = expand_paths([Path(p) for p in paths])
    results: list[FileResult] = []
    with Store(db) as st:
        for i, it in enumerate(items):
            progress(i / max(len(items), 1), f"file {i + 1} of {len(items)}")
            if isinstance(it, FileResult):
                results.append(it)
            else:
                results += st.ingest([it], source_names=source_names).files
    rep = IngestReport(results)
    exc = rejection(rep)
    message = None if exc is None else error_line(exc)
    prefix = "" if display_root is None else str(Path(display_root)) + os.sep
    return {"report": strip_prefix(rep.to_dict(), prefix), "message": strip_prefix(message, prefix)}


def list_tests(db, kind: str | None = None) -> dict:
    """``hea bench list --json``: ``{"db", "tests": [...]}``."""
    with Store(db, create=False) as st:
        df = st.tests(kind=kind)
    return {"db": str(db), "tests": records(df[TEST_COLUMNS])}


def show_test(db, test_id: str) -> tuple[dict, pd.DataFrame]:
    """``hea bench show TEST --json`` and the test's points (SI) for its curves."""
    with Store(db, create=False) as st:
        t = stored_test(st, test_id)
    return t.document(), t.points


def bench_fits(db, material: str | None = None) -> dict:
    """``hea bench fit --json``: ``{"fits": [...]}`` (cached in the store after the first fit)."""
    with Store(db, create=False) as st:
        df = fit_all(st, material=material)
    return {"fits": records(df)}
