"""bench.stored: JSON-ready records, a stored test's document, the one error of a rejected ingest."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from bench.store import FileResult, IngestReport, Store
from bench.stored import TEST_COLUMNS, records, rejection, stored_test
from hea_core.output import dumps
from tests.app.helpers import write_good


def test_records_turn_missing_and_non_finite_values_into_none_and_numpy_into_python():
    df = pd.DataFrame(
        {"a": [1.5, math.nan, math.inf], "b": pd.array([1, pd.NA, 3], dtype="Int64"), "c": ["x", None, "z"]}
    )
    rows = records(df)
    assert rows == [{"a": 1.5, "b": 1, "c": "x"}, {"a": None, "b": None, "c": None}, {"a": None, "b": 3, "c": "z"}]
    assert type(rows[0]["b"]) is int and type(records(pd.DataFrame({"n": np.int64([7])}))[0]["n"]) is int


def test_rejection_counts_the_rejected_files_and_names_the_first_problem():
    ok = FileResult("a.csv", "ingested", n_points=4)
    bad = FileResult("b.csv", "rejected", problems=["b.csv: row 3: 'abc' is not a number", "b.csv: row 4: empty"])
    assert rejection(IngestReport([ok])) is None
    exc = rejection(IngestReport([ok, bad]))
    assert str(exc) == (
        "1 of 2 files rejected, nothing stored from them; first: b.csv: row 3: 'abc' is not a number"
        " (and 1 more problems in that file)"
    )


def test_stored_test_document_of_a_force_test(tmp_path):
    src = write_good(tmp_path / "good.csv")
    with Store(tmp_path / "s.db") as st:
        st.ingest([src])
        tid = str(st.tests()["test_id"].iloc[0])
        listing = st.tests()[TEST_COLUMNS]
        t = stored_test(st, tid)
    doc = json.loads(dumps(t.document()))  # what --json prints
    assert doc["test"]["test_id"] == tid and set(doc) == {"test", "summary", "steps"}
    assert len(t.points) == int(listing["n_points"].iloc[0]) and doc["test"]["kind"] == "force"
    raw = pd.read_csv(src, comment="#")
    assert len(t.points) == len(raw)
