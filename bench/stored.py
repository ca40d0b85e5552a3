"""What ``hea bench`` reports of the store: the tests' listing, one stored test with its summary, the rows as
JSON-ready records and the one error of a rejected ingest.

``hea bench list/show/ingest`` and the app's Bench page both report through here, so their documents are
the same by construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bench.analysis import summarize_test
from hea_core.errors import InputError

#: the columns of a test listing (``hea bench list``)
TEST_COLUMNS = ["test_id", "kind", "material", "fiber_turns", "n_points", "synthetic", "source"]


def records(df: pd.DataFrame) -> list[dict]:
    """Rows as JSON-ready dicts: NaN, infinities and missing values as None, numpy scalars as Python's."""
    return [{k: _plain(v) for k, v in rec.items()} for rec in df.to_dict(orient="records")]


def _plain(v):
    if v is pd.NA or v is None or (isinstance(v, float) and not math.isfinite(v)):
        return None
    return v.item() if isinstance(v, np.generic) else v


@dataclass
class StoredTest:
    """One stored test: its record (the store's row, ``meta`` a dict), its summary, its analysed steps
    (None for a tensile test) and its points (SI)."""

    record: dict
    summary: dict
    steps: pd.DataFrame | None
    points: pd.DataFrame

    def document(self) -> dict:
        """``hea bench show TEST --json``: ``{"test", "summary"}`` and, for an actuator test, ``"steps"``."""
        one = records(pd.DataFrame([{k: v for k, v in self.record.items() if k != "meta"}]))[0]
        doc = {"test": one | {"meta": self.record.get("meta")}, "summary": self.summary}
        if self.steps is not None:
            doc["steps"] = records(self.steps)
        return doc


def stored_test(store, test_id: str) -> StoredTest:
    """Test ``test_id`` of the open :class:`bench.store.Store` with its summary.

    A tensile test is summarised by its number of points and largest strain and stress; an actuator test
    by :func:`bench.analysis.summarize_test` (steps, loops, repeats).
    """
    rec = store.test(test_id)
    if rec["kind"] == "tensile":
        pts = store.material_points(test_id)
        summary = {
            "n_points": len(pts),
            "max_strain": float(pts["strain"].max()),
            "max_stress_Pa": float(pts["stress_Pa"].max()),
        }
        return StoredTest(rec, summary, None, pts)
    pts = store.points(test_id=test_id)
    summary, steps = summarize_test(pts, rec)
    return StoredTest(rec, summary, steps, pts)


def rejection(report) -> InputError | None:
    """The one error of an ingest (:class:`bench.store.IngestReport`) that rejected files, None if none."""
    if not report.rejected:
        return None
    first = report.rejected[0]
    more = len(first.problems) - 1
    return InputError(
        f"{len(report.rejected)} of {len(report.files)} files rejected, nothing stored from them; "
        f"first: {first.problems[0]}" + (f" (and {more} more problems in that file)" if more else "")
    )
