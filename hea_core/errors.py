"""Project exception and warning hierarchy.

Every error a user can cause is an :class:`InputError`; the CLI turns it into exit code 2 and one line
on stderr. Errors carry *where* (file, row, column or parameter) and *what was expected*, so the message
can name them.

    HEAError
    ├── InputError            bad input from a user (exit 2)
    │   ├── ParameterError    a parameter value out of its domain (also a ValueError)
    │   ├── DataFormatError   a file that cannot be read as the format it claims
    │   ├── ValidationError   a file that reads but breaks rules; carries every problem at once
    │   └── OutputError       an output place that cannot be written (a file where a folder is wanted,
    │                         read-only, full); names the user's path, never a temporary file
    ├── ModelError            a model could not be evaluated or solved (no equilibrium, no convergence)
    └── StoreError            the bench database refused an operation

Warnings: :class:`HEAWarning` and its :class:`RangeWarning` (a value outside a correlation's range).
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike


class HEAError(Exception):
    """Base of every project error."""


def _where(file: str | PathLike | None, row: int | None, column: str | None) -> str:
    parts = []
    if file is not None:
        parts.append(str(file) + (f":{row}" if row is not None else ""))
    elif row is not None:
        parts.append(f"row {row}")
    if column is not None:
        parts.append(f"column {column!r}")
    return ", ".join(parts)


class InputError(HEAError):
    """Bad input: names where it is and what was expected.

    Parameters
    ----------
    message : str
        What is wrong and what was expected.
    file, row, column : optional
        Where. ``row`` is 1-based as a person counts lines in the file.
    """

    def __init__(self, message: str, *, file=None, row: int | None = None, column: str | None = None):
        self.file = None if file is None else str(file)
        self.row = row
        self.column = column
        self.message = message
        where = _where(file, row, column)
        super().__init__(f"{where}: {message}" if where else message)


class ParameterError(InputError, ValueError):
    """A parameter outside its domain, e.g. ``r_in >= r_out`` or ``Cd > 1``.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it.
    value : object
        The value given.
    expected : str
        What was expected, e.g. ``"> 0"``.
    """

    def __init__(self, name: str, value, expected: str):
        self.name = name
        self.value = value
        self.expected = expected
        InputError.__init__(self, f"parameter {name}={value!r}: expected {expected}")


class DataFormatError(InputError):
    """A file that is not what it claims to be (wrong separator, no header, unreadable)."""


@dataclass
class Problem:
    """One validation problem at one place."""

    message: str
    file: str | None = None
    row: int | None = None
    column: str | None = None

    def __str__(self) -> str:
        where = _where(self.file, self.row, self.column)
        return f"{where}: {self.message}" if where else self.message


class ValidationError(InputError):
    """Every problem found in one input, reported together.

    ``str(err)`` is one line (first problem plus a count) for the CLI; ``err.problems`` holds them all.
    """

    def __init__(self, problems: list[Problem], *, file=None):
        if not problems:
            raise HEAError("ValidationError needs at least one problem")
        self.problems = list(problems)
        first = str(self.problems[0])
        more = len(self.problems) - 1
        msg = first + (
            f" (and {more} more problem{'s' if more > 1 else ''}: "
            + "; ".join(str(p) for p in self.problems[1:6])
            + ("; ..." if more > 5 else "")
            + ")"
            if more
            else ""
        )
        HEAError.__init__(self, msg)
        self.file = None if file is None else str(file)
        self.row = self.problems[0].row
        self.column = self.problems[0].column
        self.message = msg


class OutputError(InputError):
    """An output place that cannot be written: see :mod:`hea_core.outpath` (checked before work, and
    every ``OSError`` of a write reported under the user's path)."""


class ModelError(HEAError):
    """A model could not be evaluated: no equilibrium, no convergence, out of its physical range."""


class StoreError(HEAError):
    """The bench store refused or failed an operation."""


class HEAWarning(UserWarning):
    """Base of project warnings."""


class RangeWarning(HEAWarning):
    """A value outside the validity range of the correlation or model that produced it."""


__all__ = [
    "HEAError",
    "InputError",
    "ParameterError",
    "DataFormatError",
    "ValidationError",
    "OutputError",
    "Problem",
    "ModelError",
    "StoreError",
    "HEAWarning",
    "RangeWarning",
]
