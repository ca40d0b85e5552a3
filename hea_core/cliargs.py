"""Command-line values at the edge: number lists for options such as ``--pressure-kPa 0,50,100``.

One parser for every list-valued numeric option, so each reads the same forms and its errors name the
option as the user typed it, with its unit (``--pressure-kPa``, kPa), never the SI column it becomes
inside (``pressure_Pa``).

Forms: a comma list ``50,100,200`` or an inclusive range ``start:stop:step`` (``0:600:10`` is 0, 10, ...,
600). A value may be negative (``-50,100``); :data:`NEGATIVE_VALUE` tells a command-line parser that such a
token is a value, not an option (argparse before Python 3.13 reads ``-50,100`` as an unknown option).
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from hea_core.errors import InputError, OutputError
from hea_core.outpath import check_output
from hea_core.sizes import check_fits, format_bytes, format_seconds

#: a token that starts like a negative number: ``-50``, ``-.5``, ``-50,100``, ``-1e3:0:100``
NEGATIVE_VALUE = re.compile(r"^-\.?\d[0-9eE.+\-,:]*$")

#: largest number of values a range may expand to (a typo such as 0:600:0.0001 would expand to 6 million)
MAX_VALUES = 100_000
#: bytes a value of a list takes as parsed: a Python float (24 B) and the list's pointer to it (8 B)
VALUE_BYTES = 32


def number_list(
    text,
    flag: str,
    unit: str | None = None,
    *,
    minimum: float | None = None,
    above: float | None = None,
    maximum: float | None = None,
    integer: bool = False,
    allow_empty: bool = False,
) -> list[float]:
    """Numbers given to ``flag`` as ``a,b,c`` or ``start:stop:step``; errors name the flag and its unit.

    Parameters
    ----------
    text : str
        As typed.
    flag : str
        The option as the user types it, e.g. ``"--pressure-kPa"``.
    unit : str, optional
        The unit the values are in (named in messages), e.g. ``"kPa"``.
    minimum, above, maximum : float, optional
        ``value >= minimum``, ``value > above``, ``value <= maximum``.
    integer : bool
        Whole numbers only (returned as ``int``).
    allow_empty : bool
        Whether no value at all is accepted.

    Raises
    ------
    InputError
        Naming ``flag``, the value and what was expected.
    """
    u = f" {unit}" if unit else ""
    where = f"{flag} {text!r}"
    s = str(text).strip()
    forms = "a comma list (e.g. 0,50,100) or start:stop:step (e.g. 0:600:10)"
    try:
        if ":" in s:
            parts = [float(x) for x in s.split(":")]
            if len(parts) != 3:
                raise ValueError
            a, b, step = parts
            if not all(math.isfinite(v) for v in parts):
                raise InputError(f"{where}: every part of start:stop:step must be a finite number")
            if step <= 0:
                raise InputError(f"{where}: the step of start:stop:step must be > 0{u}")
            if b < a:
                raise InputError(f"{where}: stop {b:g}{u} is below start {a:g}{u}")
            n = int(math.floor((b - a) / step + 1e-9)) + 1
            if n > MAX_VALUES:
                raise InputError(
                    f"{where}: expands to {n} values (at most {MAX_VALUES}: the list alone would need about "
                    f"{format_bytes(n * VALUE_BYTES)}); use a larger step"
                )
            values = [a + i * step for i in range(n)]
        else:
            values = [float(x) for x in s.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{where}: not numbers; expected {forms}") from None
    if not values and not allow_empty:
        raise InputError(f"{where}: no value given; expected {forms}")
    for v in values:
        if not math.isfinite(v):
            raise InputError(f"{where}: {v}{u} is not a finite number")
        if minimum is not None and v < minimum:
            raise InputError(f"{where}: {v:g}{u} is below the smallest allowed, {minimum:g}{u}")
        if above is not None and v <= above:
            raise InputError(f"{where}: {v:g}{u} must be above {above:g}{u}")
        if maximum is not None and v > maximum:
            raise InputError(f"{where}: {v:g}{u} is above the largest allowed, {maximum:g}{u}")
        if integer and v != round(v):
            raise InputError(f"{where}: {v:g} is not a whole number")
    return [int(round(v)) for v in values] if integer else values


def check_number(
    value,
    flag: str,
    unit: str | None = None,
    *,
    minimum: float | None = None,
    above: float | None = None,
    maximum: float | None = None,
):
    """A scalar option's value, checked at the edge so the message names ``flag`` and ``unit`` (a library
    check further in would name the SI parameter it became, ``length_m``). ``None`` passes (not given)."""
    if value is None:
        return None
    u = f" {unit}" if unit else ""
    where = f"{flag} {value:g}"
    if not math.isfinite(value):
        raise InputError(f"{where}: not a finite number")
    if minimum is not None and value < minimum:
        raise InputError(f"{where}: {value:g}{u} is below the smallest allowed, {minimum:g}{u}")
    if above is not None and value <= above:
        raise InputError(f"{where}: {value:g}{u} must be above {above:g}{u}")
    if maximum is not None and value > maximum:
        raise InputError(f"{where}: {value:g}{u} is above the largest allowed, {maximum:g}{u}")
    return value


class Bounded:
    """An option's type with its bounds declared beside it: ``type=bounded(int, minimum=1, maximum=5000)``.

    argparse calls it while parsing, so a value out of bounds ends the command before any work, in one line
    that names the option as typed (argparse prefixes ``argument --turns:``) and its unit. A size states what
    it would take: ``memory(value)`` (bytes), ``seconds(value)`` (where time, not memory, is the limit) or
    ``disk(value)`` (bytes written, for work that streams to a file), said of ``what`` (``"a mesh of {v:g}
    turns"``); a value inside the bound whose ``memory`` is more than this machine has is refused with the
    same figure (:func:`hea_core.sizes.check_fits`). Each such function lives beside the work it describes
    (the CLI passes a small wrapper that imports it when called, so ``--help`` stays fast). A whole-number
    option reads ``1e3`` as 1000 and refuses ``2.5``.
    """

    def __init__(
        self,
        kind,
        *,
        minimum=None,
        above=None,
        maximum=None,
        unit=None,
        memory=None,
        seconds=None,
        disk=None,
        what=None,
        why=None,
    ):
        self.kind = kind
        self.minimum, self.above, self.maximum = minimum, above, maximum
        self.unit = unit
        self.memory = memory
        self.seconds = seconds
        self.disk = disk
        self.what = what
        self.why = why
        self.__name__ = "whole number" if kind is int else "number"  # argparse names the type by it

    def describe(self) -> str:
        """The accepted range in words, e.g. ``1 to 5000 turns``."""
        u = f" {self.unit}" if self.unit else ""
        low = None
        if self.minimum is not None:
            low = f">= {self.minimum:g}"
        elif self.above is not None:
            low = f"> {self.above:g}"
        high = f"<= {self.maximum:g}" if self.maximum is not None else None
        return " and ".join(x for x in (low, high) if x) + u if (low or high) else "any finite value"

    def cost(self, v) -> str | None:
        """What ``v`` would take, in words (``"a mesh of 1e+09 turns would need about 179 GiB"``), or None."""
        what = (self.what or "it").format(v=v)
        if self.memory is not None:
            return f"{what} would need about {format_bytes(self.memory(v))}"
        if self.seconds is not None:
            return f"{what} would take about {format_seconds(self.seconds(v))}"
        if self.disk is not None:
            return f"{what} would take about {format_bytes(self.disk(v))} on disk"
        return None

    def __call__(self, text):
        u = f" {self.unit}" if self.unit else ""
        try:
            v = float(str(text).strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text}: not a {self.__name__}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text}: not a finite number; expected {self.describe()}")
        if self.kind is int:
            if v != round(v):
                raise argparse.ArgumentTypeError(f"{text}: not a whole number")
            v = int(round(v))
        if self.minimum is not None and v < self.minimum:
            raise argparse.ArgumentTypeError(f"{text}: {v:g}{u} is below the smallest allowed, {self.minimum:g}{u}")
        if self.above is not None and v <= self.above:
            raise argparse.ArgumentTypeError(f"{text}: {v:g}{u} must be above {self.above:g}{u}")
        if self.maximum is not None and v > self.maximum:
            why = "; ".join(x for x in (self.why, self.cost(v)) if x)
            raise argparse.ArgumentTypeError(
                f"{text}: {v:g}{u} is above the largest allowed, {self.maximum:g}{u}" + (f" ({why})" if why else "")
            )
        if self.memory is not None:
            try:
                check_fits(self.memory(v), (self.what or "it").format(v=v), text)
            except InputError as exc:
                raise argparse.ArgumentTypeError(str(exc)) from None
        return v


def bounded(kind=float, **bounds) -> Bounded:
    """Declare a numeric option's bounds (see :class:`Bounded`): ``minimum``, ``above``, ``maximum``,
    ``unit``, ``memory`` (bytes as a function of the value), ``seconds`` (its time) or ``disk`` (bytes
    written), ``what`` (the work it sizes, ``"a mesh of {v:g} turns"``) and ``why`` (the reason for the
    maximum)."""
    return Bounded(kind, **bounds)


class OutputPlace:
    """An output option's type: the suffix is one the writer supports and the place can be written, both
    checked while parsing, before any work (:func:`hea_core.outpath.check_output`)."""

    def __init__(self, suffixes=(), *, folder: bool = False):
        self.suffixes = tuple(s.lower() for s in suffixes)
        self.folder = folder
        self.__name__ = "output folder" if folder else "output file"

    def __call__(self, text):
        path = Path(text)
        if self.suffixes and path.suffix.lower() not in self.suffixes:
            raise argparse.ArgumentTypeError(
                f"unsupported format {path.suffix or '(no suffix)'!r}; expected one of {', '.join(self.suffixes)} "
                f"(given: {text})"
            )
        try:
            check_output(path, folder=self.folder)
        except OutputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return str(text)


def output_file(*suffixes: str) -> OutputPlace:
    """Type of an output-file option: ``type=output_file(".csv", ".parquet")`` (no suffixes: any)."""
    return OutputPlace(suffixes)


def output_folder() -> OutputPlace:
    """Type of an output-folder option."""
    return OutputPlace(folder=True)
