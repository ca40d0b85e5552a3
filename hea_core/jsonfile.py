"""Reading a JSON file that must hold an object, with errors that name the file and line.

One reader for every JSON input a user hands the toolkit (design files, calibrations, model files), so
each reports a missing, unreadable, malformed or non-object file the same way: as
:class:`hea_core.errors.DataFormatError` (an ``InputError``: exit 2 at the CLI).
"""

from __future__ import annotations

import json
from pathlib import Path

from hea_core.errors import DataFormatError


def read_json_object(path, what: str = "JSON file") -> dict:
    """The JSON object in ``path``; ``what`` names the file's role in messages (e.g. "design file")."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFormatError(f"cannot read the {what}: {what} not found", file=path) from None
    except json.JSONDecodeError as exc:
        raise DataFormatError(f"not JSON: {exc.msg} at line {exc.lineno}", file=path, row=exc.lineno) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"cannot read the {what}: {getattr(exc, 'strerror', None) or exc}", file=path) from None
    if not isinstance(doc, dict):
        raise DataFormatError(f"expected a JSON object in the {what}, got a {type(doc).__name__}", file=path)
    return doc
