"""Read bench files as written: tidy CSV, LabVIEW Measurement (.lvm, via lvm-read) and TDMS (npTDMS).

Each reader returns a :class:`RawFile`: the columns as found (text for CSV, numbers for LVM/TDMS), the
1-based location of every sample (the line number in a text file; the sample index in a TDMS channel,
which has no lines) and the header metadata. Nothing is converted or judged here; :mod:`bench.validate`
does that, so every problem in a file can be reported at once.

Formats
-------
CSV
    ``#`` comment lines before the header hold metadata as YAML ``key: value`` lines (optional: a plain
    tidy table is a CSV too); then a header row and one row per sample (comma-separated; blank lines
    ignored).
LVM
    LabVIEW Measurement File text (NI, "The LabVIEW Measurement File Format", tutorial 4139), in the
    variants LabVIEW writes: a decimal comma, multi headings, a Comment column, empty fields, one X column
    per channel (``X_Columns Multi``, equal axes merged), Writer_Version 0.92 headers. Channel names are
    the headers of the ``X_Value`` row, the X column is read as ``time_s``. Header fields
    ``Operator``/``Date``/``Project`` become metadata, and ``Description`` may hold ``key=value; ...``.
    Direction, if logged, is a numeric channel (+1 load, -1 unload). A header without data is a
    :class:`DataFormatError` (``lvm_read`` raises ``KeyError: 'data'`` there).
Text encoding
    UTF-8 when the bytes are UTF-8, else Windows-1252 (LabVIEW writes in the system code page), else
    Latin-1 (:func:`decode_text`); the encoding read is kept in ``RawFile.encoding``.
TDMS
    One group (``tdms_group`` metadata, else the first group); each channel is a column named
    ``<channel>_<unit_string>`` when the channel has NI's ``unit_string`` property. File and group
    properties are the header metadata.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench.metadata import parse_header_yaml, yaml_key_rows
from hea_core.errors import DataFormatError
from hea_core.tablefile import csv_rows

FORMATS = {".csv": "csv", ".lvm": "lvm", ".tdms": "tdms"}


@dataclass
class RawFile:
    """A file as read: ``columns`` header -> list of values, ``rows`` the 1-based location of each."""

    path: Path
    format: str
    columns: dict[str, list]
    rows: list[int]
    header: dict = field(default_factory=dict)
    #: the source key the store de-duplicates on: the data file's sha256, or, with a sidecar, the sha256
    #: of both (see :func:`bench.validate.load_file`)
    sha256: str = ""
    #: line of the header row (CSV) or X_Value row (LVM); None for TDMS
    header_row: int | None = None
    #: text encoding the file was read in (``utf-8``, ``cp1252``, ``latin-1``); None for TDMS
    encoding: str | None = None
    #: header metadata key -> 1-based line it is written on (where known)
    header_rows: dict = field(default_factory=dict)
    #: sha256 of the data file's bytes alone
    data_sha256: str = ""


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_raw(path, tdms_group: str | None = None) -> RawFile:
    """Read ``path`` by its suffix (.csv, .lvm, .tdms)."""
    path = Path(path)
    if not path.exists():
        raise DataFormatError("the path does not exist (no such file or folder)", file=path)
    if path.is_dir():
        raise DataFormatError("is a folder; give a bench file (.csv, .lvm, .tdms) or ingest the folder", file=path)
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise DataFormatError(
            f"unknown bench file type {path.suffix!r}; expected one of {', '.join(FORMATS)}", file=path
        )
    raw = {"csv": read_csv_raw, "lvm": read_lvm_raw, "tdms": lambda p: read_tdms_raw(p, tdms_group)}[fmt](path)
    raw.data_sha256 = raw.sha256 = sha256_of(path)
    return raw


def read_csv_raw(path: Path) -> RawFile:
    """Tidy CSV with an optional ``#`` YAML metadata header."""
    text, enc = decode_text(path)
    lines = text.splitlines()
    meta_lines: list[str] = []
    meta_rows: list[int] = []
    first_meta = None
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        if lines[i].startswith("#"):
            if first_meta is None:
                first_meta = i + 1
            meta_lines.append(lines[i][1:].removeprefix(" "))
            meta_rows.append(i + 1)
        i += 1
    if i == len(lines):
        raise DataFormatError("no header row", file=path)
    header = parse_header_yaml(meta_lines, path, first_meta or 1)
    header_rows = yaml_key_rows(meta_lines, meta_rows)
    names = csv_rows(lines[i], path, i + 1)[0]
    names = [n.strip() for n in names]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise DataFormatError(f"duplicate column name(s) {', '.join(dup)}", file=path, row=i + 1)
    body = lines[i + 1 :]
    if body and all(ln.strip() for ln in body):
        fast = _csv_fast(path, "\n".join(body), names, i + 2)
        if fast is not None:
            columns, rows = fast
            return RawFile(path, "csv", columns, rows, header, header_row=i + 1, encoding=enc, header_rows=header_rows)
    columns: dict[str, list] = {n: [] for n in names}
    rows: list[int] = []
    for k, rec in enumerate(csv_rows("\n".join(body), path, i + 2)):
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
    return RawFile(path, "csv", columns, rows, header, header_row=i + 1, encoding=enc, header_rows=header_rows)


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


@dataclass
class LvmFile:
    """An LVM file parsed by ``lvm_read``: its dict (``lvm[s]`` the segments), the decoded lines, the
    encoding they were read in, the separator, the file header as written, and the 1-based line of each
    segment's ``X_Value`` row."""

    path: Path
    lvm: dict
    lines: list[str]
    encoding: str
    separator: str
    header: dict
    starts: list[int]

    @property
    def x_columns(self) -> str:
        """``One`` (one time column first), ``Multi`` (one before each channel) or ``No``."""
        return str(self.header.get("X_Columns", "One")).strip() or "One"

    def columns(self, s: int) -> list[dict]:
        """Data columns of segment ``s`` in file order: ``name``, ``index`` (data column), ``is_x``,
        ``channel`` (0-based Y channel it belongs to), ``header`` (its channel-header entries)."""
        seg = self.lvm[s]
        names = [str(n).strip() for n in seg["Channel names"]]
        if names and names[-1] == "Comment":
            names = names[:-1]
        multi = self.x_columns == "Multi"
        per_channel = {k: v for k, v in seg.items() if isinstance(v, list) and k not in ("Channel names", "comments")}
        out = []
        k = 0
        for j, name in enumerate(names):
            is_x = self.x_columns != "No" and (name == "X_Value" or (j == 0 and name == ""))
            ch = k if (multi or not is_x) else None
            hidx = None if ch is None else (2 * ch if multi else ch)
            head = {}
            if hidx is not None:
                for key, vals in per_channel.items():
                    if hidx < len(vals):
                        v = vals[hidx]
                        head[key] = None if (isinstance(v, float) and v != v) or v == "" else v
            out.append({"name": "X_Value" if is_x else name, "index": j, "is_x": is_x, "channel": ch, "header": head})
            if not is_x:
                k += 1
        return out


def decode_text(path: Path) -> tuple[str, str]:
    """A text file's content and the encoding it was read in.

    UTF-8 (with or without a byte-order mark) when the bytes are valid UTF-8; else Windows-1252, the code
    page LabVIEW writes in on a Western-European Windows system (degree sign, accented channel names);
    else Latin-1, which decodes any byte. A file with NUL bytes is not text (binary, or UTF-16).
    """
    data = path.read_bytes()
    if b"\x00" in data[:65536]:
        raise DataFormatError("not a text file (it holds NUL bytes: binary, or UTF-16 text)", file=path)
    for enc in ("utf-8-sig", "cp1252", "latin-1"):
        try:
            return data.decode(enc), ("utf-8" if enc == "utf-8-sig" else enc)
        except UnicodeDecodeError:
            continue
    raise AssertionError("latin-1 decodes every byte")  # pragma: no cover


def parse_lvm(path: Path) -> LvmFile:
    """Parse an LVM file with ``lvm_read.read_lines`` (no pickle cache is written).

    Raises :class:`DataFormatError` for a file that is not LVM, and for one with a header and no data
    (``lvm_read`` itself raises ``KeyError: 'data'`` there).
    """
    import lvm_read

    path = Path(path)
    text, enc = decode_text(path)
    lines = text.splitlines(keepends=True)
    if not lines or not lines[0].startswith("LabVIEW Measurement"):
        raise DataFormatError("not an LVM file: first line must be 'LabVIEW Measurement'", file=path, row=1)
    sep = "\t"
    for ln in lines[:30]:
        if ln.startswith("Separator"):
            # the character after the word "Separator" is the separator itself (NI tutorial 4139)
            sep = ln[9] if len(ln) > 9 else "\t"
            break
    header: dict = {}
    for ln in lines[1:]:
        parts = ln.rstrip("\r\n").split(sep)
        if parts[0] == "***End_of_Header***":
            break
        if parts[0]:
            header[parts[0]] = sep.join(p for p in parts[1:]).strip(sep).strip()
    starts = [k + 1 for k, ln in enumerate(lines) if ln.rstrip("\r\n").split(sep)[0] == "X_Value"]
    if not starts:
        raise DataFormatError(
            "LVM header but no data: no channel header with an X_Value row follows the file header",
            file=path,
            row=len(lines),
        )
    try:
        lvm = lvm_read.read_lines(lines, separator=sep)
    except KeyError:
        # lvm_read: a segment opened (blank line, channel header) without an X_Value row and data
        raise DataFormatError(
            "LVM header but no data: a segment has a channel header and no X_Value row", file=path
        ) from None
    except (ValueError, SyntaxError, IndexError, TypeError) as exc:
        raise DataFormatError(f"cannot read LVM: {exc}", file=path) from None
    for s in range(lvm["Segments"]):
        if np.asarray(lvm[s]["data"]).size == 0:
            row = starts[s] if s < len(starts) else None
            raise DataFormatError(f"LVM header but no data: segment {s + 1} has no data rows", file=path, row=row)
    return LvmFile(path, lvm, lines, enc, sep, header, starts)


def read_lvm_raw(path: Path) -> RawFile:
    """LabVIEW Measurement File as a bench file: the X column is ``X_Value`` (read as ``time_s``).

    With ``X_Columns Multi`` (one time column per channel) the channels must share one time axis: the
    further X columns are dropped when they equal the first, and are an error otherwise. The Comment
    column is not a channel.
    """
    lf = parse_lvm(path)
    lvm, starts = lf.lvm, lf.starts
    columns: dict[str, list] = {}
    rows: list[int] = []
    names = None
    for s, start in zip(range(lvm["Segments"]), starts):
        data = np.asarray(lvm[s]["data"], dtype=float)
        if data.ndim == 1:
            data = data[None, :]
        cols = lf.columns(s)
        seg: dict[str, np.ndarray] = {}
        for c in cols:
            values = data[:, c["index"]] if c["index"] < data.shape[1] else np.full(data.shape[0], np.nan)
            if c["name"] in seg:
                if c["is_x"] and np.array_equal(values, seg[c["name"]], equal_nan=True):
                    continue  # X_Columns Multi: the same time axis again
                what = "time columns (X_Columns Multi) differ" if c["is_x"] else f"channel name {c['name']!r} repeats"
                raise DataFormatError(
                    f"segment {s + 1}: {what}; a bench test needs one time axis and distinct channel names",
                    file=path,
                    row=start,
                )
            seg[c["name"]] = values
        seg_names = list(seg)
        if names is None:
            names = seg_names
            columns = {n: [] for n in names}
        elif seg_names != names:
            raise DataFormatError(
                f"segment {s + 1} has channels {seg_names}, the first had {names}", file=path, row=start
            )
        for n in names:
            columns[n].extend(seg[n].tolist())
        rows.extend(range(start + 1, start + 1 + data.shape[0]))
    header = {}
    header_rows = {}
    line_of = {}
    for k, ln in enumerate(lf.lines):
        key = ln.split(lf.separator)[0]
        if key == "***End_of_Header***":
            break
        line_of.setdefault(key, k + 1)
    for key in ("Operator", "Date", "Project"):
        if str(lf.header.get(key, "")).strip():
            name = {"Project": "test_id"}.get(key, key.lower())
            header[name] = lf.header[key].strip()
            header_rows[name] = line_of.get(key)
    desc = str(lf.header.get("Description", "")).strip().strip('"')
    for item in desc.split(";"):
        if "=" in item:
            k, v = item.split("=", 1)
            header[k.strip()] = _scalar(v.strip())
            header_rows[k.strip()] = line_of.get("Description")
    return RawFile(
        path,
        "lvm",
        columns,
        rows,
        header,
        header_row=starts[0] if starts else None,
        encoding=lf.encoding,
        header_rows=header_rows,
    )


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
