"""Read bench files as written: tidy CSV, LabVIEW Measurement (.lvm, via lvm-read) and TDMS (npTDMS).

Each reader returns a :class:`RawFile`: the columns as found (text for CSV, numbers for LVM/TDMS), the
1-based location of every sample (the line number in a text file; the sample index in a TDMS channel,
which has no lines) and the header metadata. Nothing is converted or judged here; :mod:`bench.validate`
does that, so every problem in a file can be reported at once.

Formats
-------
CSV
    ``#`` comment lines before the header hold metadata as YAML ``key: value`` lines; then a header row
    and one row per sample (comma-separated; blank lines ignored).
LVM
    LabVIEW Measurement File text (NI, "The LabVIEW Measurement File Format", tutorial 4139); channel
    names are the headers of the ``X_Value`` row, the X column is read as ``time_s``. Header fields
    ``Operator``/``Date``/``Project`` become metadata, and ``Description`` may hold ``key=value; ...``.
    Direction, if logged, is a numeric channel (+1 load, -1 unload).
TDMS
    One group (``tdms_group`` metadata, else the first group); each channel is a column named
    ``<channel>_<unit_string>`` when the channel has NI's ``unit_string`` property. File and group
    properties are the header metadata.
"""

from __future__ import annotations

import csv
import hashlib
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.metadata import parse_header_yaml
from hea_core.errors import DataFormatError

FORMATS = {".csv": "csv", ".lvm": "lvm", ".tdms": "tdms"}


@dataclass
class RawFile:
    """A file as read: ``columns`` header -> list of values, ``rows`` the 1-based location of each."""

    path: Path
    format: str
    columns: dict[str, list]
    rows: list[int]
    header: dict = field(default_factory=dict)
    sha256: str = ""
    #: line of the header row (CSV) or X_Value row (LVM); None for TDMS
    header_row: int | None = None


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_raw(path, tdms_group: str | None = None) -> RawFile:
    """Read ``path`` by its suffix (.csv, .lvm, .tdms)."""
    path = Path(path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise DataFormatError(
            f"unknown bench file type {path.suffix!r}; expected one of {', '.join(FORMATS)}", file=path
        )
    if not path.is_file():
        raise DataFormatError("no such file", file=path)
    raw = {"csv": read_csv_raw, "lvm": read_lvm_raw, "tdms": lambda p: read_tdms_raw(p, tdms_group)}[fmt](path)
    raw.sha256 = sha256_of(path)
    return raw


def read_csv_raw(path: Path) -> RawFile:
    """Tidy CSV with an optional ``#`` YAML metadata header."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"not UTF-8 text ({exc.reason})", file=path) from None
    lines = text.splitlines()
    meta_lines: list[str] = []
    first_meta = None
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        if lines[i].startswith("#"):
            if first_meta is None:
                first_meta = i + 1
            meta_lines.append(lines[i][1:].removeprefix(" "))
        i += 1
    if i == len(lines):
        raise DataFormatError("no header row", file=path)
    header = parse_header_yaml(meta_lines, path, first_meta or 1)
    names = next(csv.reader([lines[i]]))
    names = [n.strip() for n in names]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise DataFormatError(f"duplicate column name(s) {', '.join(dup)}", file=path, row=i + 1)
    body = lines[i + 1 :]
    if body and all(ln.strip() for ln in body):
        fast = _csv_fast(path, "\n".join(body), names, i + 2)
        if fast is not None:
            columns, rows = fast
            return RawFile(path, "csv", columns, rows, header, header_row=i + 1)
    columns: dict[str, list] = {n: [] for n in names}
    rows: list[int] = []
    reader = csv.reader(io.StringIO("\n".join(body)))
    for k, rec in enumerate(reader):
        lineno = i + 2 + k
        if not rec or all(not c.strip() for c in rec):
            continue
        if len(rec) != len(names):
            raise DataFormatError(
                f"{len(rec)} fields, header has {len(names)} (wrong separator?)", file=path, row=lineno
            )
        for n, c in zip(names, rec):
            columns[n].append(c.strip())
        rows.append(lineno)
    if not rows:
        raise DataFormatError("header but no data rows", file=path)
    return RawFile(path, "csv", columns, rows, header, header_row=i + 1)


def _csv_fast(path, text, names, first_line):
    """Split a body without quotes, blank lines or ragged rows directly (row i is on line first_line + i);
    None when the file needs the line-by-line reader (which names the line that is wrong)."""
    if '"' in text:
        return None
    body = text.split("\n")
    want = len(names) - 1
    if any(ln.count(",") != want for ln in body):
        return None
    cells = list(zip(*(ln.split(",") for ln in body)))
    columns = {n: [c.strip() for c in col] for n, col in zip(names, cells)}
    return columns, list(range(first_line, first_line + len(body)))


def read_lvm_raw(path: Path) -> RawFile:
    """LabVIEW Measurement File via ``lvm_read.read_lines`` (no pickle cache is written)."""
    import lvm_read

    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except UnicodeDecodeError as exc:
        raise DataFormatError(f"not a text LVM file ({exc.reason})", file=path) from None
    lines = text.splitlines(keepends=True)
    if not lines or not lines[0].startswith("LabVIEW Measurement"):
        raise DataFormatError("not an LVM file: first line must be 'LabVIEW Measurement'", file=path, row=1)
    sep = "\t"
    for ln in lines[:30]:
        if ln.startswith("Separator"):
            # the character after the word "Separator" is the separator itself (NI tutorial 4139)
            sep = ln[9] if len(ln) > 9 else "\t"
            break
    try:
        lvm = lvm_read.read_lines(lines, separator=sep)
    except (ValueError, SyntaxError) as exc:
        raise DataFormatError(f"cannot read LVM: {exc}", file=path) from None
    # data rows follow each X_Value header line up to the next blank line: their line numbers
    starts = [k + 1 for k, ln in enumerate(lines) if ln.split(sep)[0] == "X_Value"]
    columns: dict[str, list] = {}
    rows: list[int] = []
    names = None
    for s, start in zip(range(lvm["Segments"]), starts):
        seg = lvm[s]
        seg_names = [n.strip() for n in seg["Channel names"] if n.strip() != "Comment"]
        if lvm.get("X_Columns", "One") != "No" and seg_names and seg_names[0] == "":
            seg_names[0] = "X_Value"
        data = np.asarray(seg["data"], dtype=float)
        if names is None:
            names = seg_names
            columns = {n: [] for n in names}
        elif seg_names != names:
            raise DataFormatError(
                f"segment {s + 1} has channels {seg_names}, the first had {names}", file=path, row=start
            )
        if data.ndim != 2 or data.shape[1] < len(names):
            raise DataFormatError(
                f"segment {s + 1}: {data.shape} values for {len(names)} channels", file=path, row=start
            )
        for j, n in enumerate(names):
            columns[n].extend(data[:, j].tolist())
        rows.extend(range(start + 1, start + 1 + data.shape[0]))
    if not rows:
        raise DataFormatError("no data rows", file=path)
    header = {}
    for key in ("Operator", "Date", "Project"):
        if lvm.get(key, "").strip():
            header[{"Project": "test_id"}.get(key, key.lower())] = lvm[key].strip()
    desc = lvm.get("Description", "").strip().strip('"')
    for item in desc.split(";"):
        if "=" in item:
            k, v = item.split("=", 1)
            header[k.strip()] = _scalar(v.strip())
    return RawFile(path, "lvm", columns, rows, header, header_row=starts[0] if starts else None)


def _scalar(text: str):
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def read_tdms_raw(path: Path, group: str | None = None) -> RawFile:
    """TDMS via npTDMS: one group's channels as columns; file and group properties as metadata."""
    from nptdms import TdmsFile

    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises bare ValueError/KeyError on a corrupt file
        raise DataFormatError(f"cannot read TDMS: {exc}", file=path) from None
    groups = tdms.groups()
    header = {k: _plain(v) for k, v in tdms.properties.items() if k != "name"}
    group = group or header.get("tdms_group")
    if not groups:
        raise DataFormatError("TDMS file has no groups", file=path)
    if group is None:
        g = groups[0]
    else:
        names = [x.name for x in groups]
        if group not in names:
            raise DataFormatError(f"TDMS group {group!r} not found; groups: {', '.join(names)}", file=path)
        g = tdms[group]
    header.update({k: _plain(v) for k, v in g.properties.items()})
    columns: dict[str, list] = {}
    n = None
    for ch in g.channels():
        unit = ch.properties.get("unit_string")
        name = f"{ch.name}_{unit}" if unit else ch.name
        values = ch[:]
        if n is None:
            n = len(values)
        elif len(values) != n:
            raise DataFormatError(f"channel {ch.name!r} has {len(values)} samples, the first had {n}", file=path)
        columns[name] = [
            v.decode() if isinstance(v, bytes) else (v if isinstance(v, str) else float(v)) for v in values
        ]
    if not n:
        raise DataFormatError(f"TDMS group {g.name!r} has no samples", file=path)
    return RawFile(path, "tdms", columns, list(range(1, n + 1)), header)


def _plain(v):
    # mappings (steps, column_map) are stored as YAML text, since TDMS properties are scalars
    if isinstance(v, str) and v.lstrip().startswith("{"):
        return _scalar(v)
    if isinstance(v, np.generic):
        return v.item()
    if hasattr(v, "isoformat"):
        return str(v)
    return v
