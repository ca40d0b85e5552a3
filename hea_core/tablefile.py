"""Reading a CSV table a user hands the toolkit, with errors that name the file and what was expected.

One reader for such tables (a FEM reference, a sweep, a centreline), so each reports a missing, empty,
header-only, binary, mis-encoded or malformed file, and a missing column, the same way: as
:class:`hea_core.errors.DataFormatError` (an ``InputError``: exit 2 at the CLI), never a pandas traceback.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pandas as pd

from hea_core.errors import DataFormatError, InputError


def read_csv_table(path, what: str = "table", required=(), comment: str | None = "#") -> pd.DataFrame:
    """The CSV at ``path`` with at least one row and every column of ``required``; ``what`` names the
    file's role in messages (e.g. "FEM reference")."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"the {what} file does not exist", file=path)
    if path.is_dir():
        raise InputError(f"is a folder; expected the {what} CSV file", file=path)
    try:
        df = pd.read_csv(path, comment=comment, encoding="utf-8")
    except pd.errors.EmptyDataError:
        raise DataFormatError(f"empty; expected the {what} CSV with a header row", file=path) from None
    except UnicodeDecodeError:
        raise DataFormatError(f"not UTF-8 text (binary, or UTF-16?); expected the {what} CSV", file=path) from None
    except (pd.errors.ParserError, csv.Error, ValueError) as exc:
        raise DataFormatError(f"cannot read the {what} as CSV: {' '.join(str(exc).split())}", file=path) from None
    missing = [c for c in required if c not in df.columns]
    if missing:
        have = ", ".join(map(str, df.columns[:8])) + (", ..." if len(df.columns) > 8 else "")
        raise DataFormatError(f"missing column(s) {', '.join(missing)} of the {what} (have {have})", file=path)
    if df.empty:
        raise DataFormatError(f"header but no rows; expected the {what}'s rows", file=path)
    return df


def csv_rows(text: str, file=None, row: int | None = None, **fmt) -> list[list[str]]:
    """The rows of CSV ``text`` (``fmt``: :func:`csv.reader`'s options); a malformed one (a field over the
    csv module's 131072-character limit, a stray quote) is a :class:`DataFormatError` naming ``file``, with
    ``row`` the file line the text starts at."""
    import io

    reader = csv.reader(io.StringIO(text), **fmt)
    rows = []
    try:
        for r in reader:
            rows.append(r)
    except csv.Error as exc:
        line = None if row is None else row + reader.line_num - 1
        raise DataFormatError(f"not readable as CSV: {exc}", file=file, row=line) from None
    return rows
