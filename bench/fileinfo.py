"""What is in a bench-format file, before any judgement: channels, units, sample counts, header metadata.

:func:`inspect_file` reads any CSV, LVM or TDMS file, including ones that are not actuator tests (a
LabVIEW log of accelerations, an NI DAQmx recording, a lab's own CSV), and says what it holds, so a user
can write the column map or sidecar that makes it a bench test. ``hea bench inspect FILE [--json]``.

Per format:

LVM (LabVIEW Measurement File, NI tutorial 4139)
    Read with ``lvm_read`` (:func:`bench.readers.parse_lvm`, UTF-8 else Windows-1252 text). Every data
    column in file order: the X columns (``X_Value``; one, one per channel with ``X_Columns Multi``, or
    none with ``X_Columns No``) and the channels, each with its ``Y_Unit_Label``, the ``Samples`` its
    channel header declares and the samples found (finite values; an empty cell is no sample), and its
    other channel-header entries (``Date``, ``Time``, ``X0``, ``Delta_X``, ``X_Dimension``). The file
    header as written, each segment's own header lines (``Notes``), and the ``Comment`` column's text.
TDMS
    Read with npTDMS: every group's channels with ``unit_string``, length, data type and properties;
    the file and group properties.
CSV
    ``#`` YAML header lines, then a header row; the delimiter is the one of ``, ; tab`` the header row
    has most of. Units from the column names (``pressure_kPa``; ``Load (N)``). The Soft Robotics Materials
    Database's semicolon files are read with ``elastomers.readers`` (their metadata block is the header).

``first_rows`` holds the file's first data lines as written (with the heading line above them), so the
decimal separator and the delimiter can be checked by eye; for TDMS (binary) each channel's first values.

A file is also tried as a bench test (:func:`bench.validate.load_file`): ``bench`` says whether it would
ingest, and if not, its first problems.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bench.metadata import parse_header_yaml, sidecar_path
from bench.readers import FORMATS, decode_text, parse_lvm
from bench.validate import load_file
from elastomers.readers import is_srmd, read_srmd_file
from hea_core.errors import DataFormatError, HEAWarning, InputError
from hea_core.tablefile import csv_rows
from hea_core.units import FACTORS, split_unit

_PAREN_UNIT = re.compile(r"\(([^()]+)\)\s*$")
_ALL_UNITS = {u for table in FACTORS.values() for u in table}


@dataclass
class Channel:
    """One channel (column) of a file: ``samples`` are its finite values (non-empty cells for text);
    ``rows`` the length of its column; ``declared_samples`` what the file's header says, where it does."""

    name: str
    unit: str | None
    samples: int
    rows: int
    kind: str = "numeric"  # numeric, text, time (timestamps), x (an LVM X column)
    declared_samples: int | None = None
    group: str | None = None
    properties: dict = field(default_factory=dict)
    values: object = field(default=None, repr=False)

    def stats(self) -> dict:
        """min, max and mean of the finite values (numbers), or first/last (timestamps); else None."""
        v = self.values
        if self.kind in ("numeric", "x"):
            a = np.asarray(v, dtype=float)
            a = a[np.isfinite(a)]
            if a.size:
                return {"min": float(a.min()), "max": float(a.max()), "mean": float(a.mean())}
        if self.kind == "time" and len(v):
            return {"first": str(v[0]), "last": str(v[-1])}
        return {}

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "group": self.group,
            "unit": self.unit,
            "kind": self.kind,
            "samples": self.samples,
            "rows": self.rows,
            "declared_samples": self.declared_samples,
            **self.stats(),
            "properties": _plain(self.properties),
        }


@dataclass
class FileInfo:
    """What :func:`inspect_file` found in one file."""

    path: Path
    format: str
    channels: list[Channel]
    header: dict = field(default_factory=dict)
    encoding: str | None = None
    segments: list[dict] = field(default_factory=list)  # LVM segment headers; TDMS group properties
    comments: dict | None = None
    sidecar: str | None = None
    notes: list[str] = field(default_factory=list)
    bench: dict | None = None
    first_rows: list[str] = field(default_factory=list)

    def channel(self, name: str, group: str | None = None) -> Channel:
        """The first channel called ``name`` (in ``group``, if given)."""
        for c in self.channels:
            if c.name == name and (group is None or c.group == group):
                return c
        raise KeyError(name)

    def to_dict(self) -> dict:
        return {
            "path": str(self.path),
            "format": self.format,
            "encoding": self.encoding,
            "header": _plain(self.header),
            "segments": _plain(self.segments),
            "channels": [c.to_dict() for c in self.channels],
            "comments": self.comments,
            "sidecar": self.sidecar,
            "notes": self.notes,
            "bench": self.bench,
            "first_rows": self.first_rows,
        }


#: data lines shown by default (``hea bench inspect --rows``)
FIRST_ROWS = 5


def inspect_file(path, bench_check: bool = True, rows: int = FIRST_ROWS) -> FileInfo:
    """Channels, units, sample counts and header metadata of a CSV, LVM or TDMS file, and its first
    ``rows`` data lines.

    Raises :class:`DataFormatError` for a path that does not exist, an unknown suffix, or a file that is
    not the format its suffix claims (an LVM header without data included).
    """
    path = Path(path)
    if not path.exists():
        raise DataFormatError("the path does not exist (no such file or folder)", file=path)
    if path.is_dir():
        raise DataFormatError("is a folder; give one file", file=path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise DataFormatError(f"unknown file type {path.suffix!r}; expected one of {', '.join(FORMATS)}", file=path)
    if fmt == "lvm":
        info = _inspect_lvm(path)
    elif fmt == "tdms":
        info = _inspect_tdms(path)
    else:
        info = _inspect_srmd(path) if is_srmd(path) else _inspect_csv(path)
    info.first_rows = _first_rows(path, info, rows)
    side = sidecar_path(path)
    info.sidecar = None if side is None else str(side)
    if bench_check:
        info.bench = _bench_check(path, info.format)
    return info


# --- LVM ---------------------------------------------------------------------------------------------------
def _inspect_lvm(path: Path) -> FileInfo:
    lf = parse_lvm(path)
    lvm = lf.lvm
    nseg = lvm["Segments"]
    channels: list[Channel] = []
    segments: list[dict] = []
    notes: list[str] = []
    comments: list[str] = []
    for s in range(nseg):
        seg = lvm[s]
        data = np.asarray(seg["data"], dtype=float)
        if data.ndim == 1:
            data = data[None, :]
        cols = lf.columns(s)
        segments.append({k: v for k, v in seg.items() if isinstance(v, (str, int, float))})
        group = f"segment {s + 1}" if nseg > 1 else None
        ys = [c for c in cols if not c["is_x"]]
        for j, c in enumerate(cols):
            values = data[:, c["index"]] if c["index"] < data.shape[1] else np.full(data.shape[0], np.nan)
            head = dict(c["header"])
            if c["is_x"]:
                # X_Columns One: the time axis of all channels, described by the first channel's header
                owner = c if lf.x_columns == "Multi" else (ys[0] if ys else c)
                dim = owner["header"].get("X_Dimension")
                props = {"X_Dimension": dim}
                if lf.x_columns == "Multi" and j + 1 < len(cols):
                    props["x_of"] = cols[j + 1]["name"]
                ch = Channel("X_Value", "s" if dim == "Time" else None, 0, len(values), "x", None, group, props)
            else:
                declared = head.pop("Samples", None)
                unit = head.pop("Y_Unit_Label", None) or _unit_in_name(c["name"])
                ch = Channel(c["name"], unit, 0, len(values), "numeric", None, group, head)
                ch.declared_samples = None if declared is None else int(declared)
            ch.values = values
            ch.samples = int(np.isfinite(values).sum())
            if ch.declared_samples is not None and ch.declared_samples != ch.samples:
                notes.append(
                    f"channel {ch.name!r}{'' if group is None else ' (' + group + ')'}: the header declares "
                    f"{ch.declared_samples} sample(s), the file holds {ch.samples}"
                    + (f" of {ch.rows} rows" if ch.rows != ch.samples else "")
                )
            channels.append(ch)
        comments += [str(x) for x in seg.get("comments", [])]
    found = [c for c in comments if c.strip()]
    summary = None
    if found:
        counts = pd.Series(found).value_counts()
        summary = {
            "rows_with_comment": len(found),
            "rows": len(comments),
            "values": {str(k): int(v) for k, v in counts.head(10).items()},
        }
    if lf.header.get("Decimal_Separator") is None:
        notes.append("no Decimal_Separator line in the header: '.' assumed (NI's default)")
    return FileInfo(path, "lvm", channels, dict(lf.header), lf.encoding, segments, summary, notes=notes)


def _unit_in_name(name: str) -> str | None:
    m = _PAREN_UNIT.search(name)
    if m:
        return m.group(1).strip()
    base, unit = split_unit(name)
    return unit if unit in _ALL_UNITS else None


# --- TDMS --------------------------------------------------------------------------------------------------
def _inspect_tdms(path: Path) -> FileInfo:
    from nptdms import TdmsFile

    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises bare ValueError/KeyError on a corrupt file
        raise DataFormatError(f"cannot read TDMS: {exc}", file=path) from None
    channels = []
    groups = []
    for g in tdms.groups():
        groups.append({"group": g.name, **dict(g.properties)})
        for ch in g.channels():
            values = ch[:]
            props = dict(ch.properties)
            unit = props.pop("unit_string", None) or None
            dt = getattr(values, "dtype", None)
            if dt is not None and dt.kind in "iufb":
                kind, n = "numeric", int(np.isfinite(np.asarray(values, dtype=float)).sum())
            elif dt is not None and dt.kind == "M":
                kind, n = "time", int((~np.isnat(values)).sum())
            else:
                kind, n = "text", sum(1 for v in values if str(v) != "")
            props["data_type"] = getattr(ch.data_type, "__name__", str(ch.data_type))
            channels.append(Channel(ch.name, unit, n, len(values), kind, None, g.name, props, values))
    header = {k: v for k, v in tdms.properties.items()}
    notes = [] if channels else ["the file has no channels"]
    return FileInfo(path, "tdms", channels, header, None, groups, notes=notes)


# --- CSV ---------------------------------------------------------------------------------------------------
def _inspect_csv(path: Path) -> FileInfo:
    text, enc = decode_text(path)
    lines = text.splitlines()
    meta, i = [], 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        if lines[i].startswith("#"):
            meta.append(lines[i][1:].removeprefix(" "))
        i += 1
    if i == len(lines):
        raise DataFormatError("no header row", file=path)
    header = parse_header_yaml(meta, path, 1)
    head = lines[i]
    delim = max([",", ";", "\t"], key=head.count)
    recs = [r for r in csv_rows("\n".join(lines[i:]), path, i + 1, delimiter=delim) if any(c.strip() for c in r)]
    names = [n.strip() for n in recs[0]]
    body = recs[1:]
    notes = []
    ragged = sum(1 for r in body if len(r) != len(names))
    if ragged:
        notes.append(f"{ragged} row(s) with another number of fields than the header's {len(names)}")
    channels = []
    for j, name in enumerate(names):
        cells = [r[j].strip() if j < len(r) else "" for r in body]
        num = pd.to_numeric(pd.Series(cells, dtype=object), errors="coerce").to_numpy(dtype=float)
        filled = [c for c in cells if c]
        if filled and np.isfinite(num).sum() < len(filled) and delim != ",":
            # a decimal comma (European CSV written with ';')
            alt = pd.to_numeric(pd.Series([c.replace(",", ".") for c in cells]), errors="coerce").to_numpy(float)
            if np.isfinite(alt).sum() > np.isfinite(num).sum():
                num = alt
        numeric = bool(filled) and np.isfinite(num).sum() == len(filled)
        kind = "numeric" if numeric else "text"
        n = int(np.isfinite(num).sum()) if numeric else len(filled)
        ch = Channel(name, _unit_in_name(name), n, len(cells), kind, values=num if numeric else cells)
        if not numeric:
            ch.properties["distinct"] = sorted(set(filled))[:10]
        channels.append(ch)
    if delim != ",":
        notes.append(f"delimiter {delim!r} (a bench CSV is comma-separated)")
    return FileInfo(path, "csv", channels, header, enc, notes=notes)


def _inspect_srmd(path: Path) -> FileInfo:
    df = read_srmd_file(path)
    channels = []
    for c in df.columns:
        v = df[c].to_numpy()
        if v.dtype.kind in "iuf":
            channels.append(Channel(c, _unit_in_name(c), int(np.isfinite(v).sum()), len(v), values=v))
        else:
            channels.append(Channel(c, None, int(pd.notna(v).sum()), len(v), "text", values=v))
    note = "Soft Robotics Materials Database tensile file (read with elastomers.readers; data cut after rupture)"
    return FileInfo(path, "srmd-csv", channels, dict(df.attrs), notes=[note])


# --- first rows --------------------------------------------------------------------------------------------
def _first_rows(path: Path, info: FileInfo, n: int) -> list[str]:
    """The heading line and the first ``n`` data lines as the file has them (TDMS: first values a channel)."""
    if n <= 0:
        return []
    if info.format == "tdms":
        return [
            f"{c.group}/{c.name}: " + ", ".join(str(v) for v in list(c.values[:n]))
            for c in info.channels
            if c.values is not None
        ]
    lines = decode_text(path)[0].splitlines()
    if info.format == "lvm":
        ends = [i for i, line in enumerate(lines) if line.startswith("***End_of_Header***")]
        start = ends[-1] + 1 if ends else 0
    elif info.format == "srmd-csv":
        first = info.channels[0].name if info.channels else ""
        start = next((i for i, line in enumerate(lines) if first and line.startswith(first)), 0)
    else:
        start = next((i for i, line in enumerate(lines) if line.strip() and not line.startswith("#")), 0)
    body = [line for line in lines[start:] if line.strip()]
    return body[: n + 1]


# --- as a bench test ---------------------------------------------------------------------------------------
def _bench_check(path: Path, fmt: str) -> dict:
    """Whether ``hea bench ingest`` would take the file, and if not, why (first problems)."""
    if fmt == "srmd-csv":
        return {"ingestible": True, "as": "tensile material test"}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", HEAWarning)
            _, tests = load_file(path)
    except InputError as exc:
        probs = [str(q) for q in getattr(exc, "problems", [])] or [str(exc)]
        return {"ingestible": False, "n_problems": len(probs), "problems": probs[:5]}
    return {
        "ingestible": True,
        "tests": [{"test_id": t.test_id, "kind": t.kind, "n_points": len(t.points)} for t in tests],
        "warnings": list(dict.fromkeys(w for t in tests for w in t.warnings)),
    }


def _plain(obj):
    """JSON-safe values: numpy scalars and dates as Python values or text, NaN as None."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.datetime64) or hasattr(obj, "isoformat"):
        return str(obj)
    if isinstance(obj, bytes):
        return obj.decode("utf-8", errors="replace")
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


__all__ = ["Channel", "FileInfo", "inspect_file"]
