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


#: the quantities a channel can be mapped to on the page, with the units offered first for each
MAP_QUANTITIES = {
    "pressure": ("kPa", "bar", "MPa", "Pa", "psi"),
    "force": ("N", "mN", "kN", "gf", "kgf", "lbf"),
    "angle": ("deg", "rad"),
    "tip_x": ("mm", "m", "cm"),
    "tip_y": ("mm", "m", "cm"),
    "time": ("s", "ms", "min"),
}


def inspect(path, display_root=None) -> dict:
    """``hea bench inspect FILE --json`` (channels, header, first rows, whether it would ingest)."""
    from bench.fileinfo import inspect_file

    doc = inspect_file(path).to_dict()
    prefix = "" if display_root is None else str(Path(display_root)) + os.sep
    return strip_prefix(doc, prefix)


def map_channels(path, mapping: dict, material=None, fiber_turns=None, steps=None, display_root=None) -> dict:
    """``hea bench sidecar FILE --map CHANNEL=COLUMN ... --force --json``: writes ``<stem>.yaml`` beside the
    (uploaded copy of the) file and checks it. ``mapping`` is ``{channel: (quantity, unit) or None}``
    (None: ignored). Returns ``{"yaml": text, "keys": the sidecar's keys, "bench": the check}``."""
    from bench.fileinfo import inspect_file
    from bench.sidecar import parse_map, parse_steps, sidecar_doc, sidecar_text, write_sidecar

    items = [f"{ch}={'-' if qu is None else f'{qu[0]}_{qu[1]}'}" for ch, qu in mapping.items()]
    cmap = parse_map(items, flag="map")
    st = None if not steps else parse_steps(steps[0], steps[1], flag="steps")
    turns = None if fiber_turns in (None, "") else int(fiber_turns)
    info = inspect_file(path, bench_check=False, rows=0)
    doc = sidecar_doc(info, cmap, material=material or None, fiber_turns=turns, steps=st)
    text = sidecar_text(info, doc)
    write_sidecar(path, text, force=True)
    prefix = "" if display_root is None else str(Path(display_root)) + os.sep
    check = inspect_file(path, rows=0).bench
    return {"yaml": text, "keys": doc, "bench": strip_prefix(check, prefix)}
