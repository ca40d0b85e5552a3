"""The Bench page's actions: ``hea bench ingest``, ``list``, ``show``, ``fit``."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from bench.analysis import summarize_test
from bench.fit import fit_all
from bench.store import FileResult, IngestReport, Store, expand_paths
from hea.app.messages import error_line
from hea.app.services.common import noop, records, strip_prefix
from hea_core.errors import InputError


def _ingest_message(rep: IngestReport) -> str | None:
    """The one line ``hea bench ingest`` prints when files are rejected (None when none is)."""
    if not rep.rejected:
        return None
    first = rep.rejected[0]
    more = len(first.problems) - 1
    exc = InputError(
        f"{len(rep.rejected)} of {len(rep.files)} files rejected, nothing stored from them; "
        f"first: {first.problems[0]}" + (f" (and {more} more problems in that file)" if more else "")
    )
    return error_line(exc)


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
    prefix = "" if display_root is None else str(Path(display_root)) + os.sep
    return {"report": strip_prefix(rep.to_dict(), prefix), "message": strip_prefix(_ingest_message(rep), prefix)}


TEST_COLUMNS = ["test_id", "kind", "material", "fiber_turns", "n_points", "synthetic", "source"]


def list_tests(db, kind: str | None = None) -> dict:
    """``hea bench list --json``: ``{"db", "tests": [...]}``."""
    with Store(db, create=False) as st:
        df = st.tests(kind=kind)
    return {"db": str(db), "tests": records(df[TEST_COLUMNS])}


def show_test(db, test_id: str) -> tuple[dict, pd.DataFrame]:
    """``hea bench show TEST --json`` and the test's points (SI) for its curves."""
    with Store(db, create=False) as st:
        rec = st.test(test_id)
        if rec["kind"] == "tensile":
            pts = st.material_points(test_id)
            summary = {
                "n_points": len(pts),
                "max_strain": float(pts["strain"].max()),
                "max_stress_Pa": float(pts["stress_Pa"].max()),
            }
            steps = None
        else:
            pts = st.points(test_id=test_id)
            summary, steps = summarize_test(pts, rec)
    one = records(pd.DataFrame([{k: v for k, v in rec.items() if k != "meta"}]))[0] | {"meta": rec.get("meta")}
    doc = {"test": one, "summary": summary}
    if steps is not None:
        doc["steps"] = records(steps)
    return doc, pts


def bench_fits(db, material: str | None = None) -> dict:
    """``hea bench fit --json``: ``{"fits": [...]}`` (cached in the store after the first fit)."""
    with Store(db, create=False) as st:
        df = fit_all(st, material=material)
    return {"fits": records(df)}
