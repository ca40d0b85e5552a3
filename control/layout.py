"""Named layouts of the flat float arrays the compiled drive reads: each field declared once, with its unit.

The compiled loop passes parameters and state as flat ``float64`` arrays (numba compiles a loop over plain
arrays and scalars fastest). A :class:`Layout` names the slots: each component declares the fields it owns
beside its equations (name, SI unit, default, meaning; as a Hopsan component declares its parameters), an
assembly nests the components' layouts under a prefix, and the offsets are generated from the list: the
running count of the fields in the order they are declared (that rule is fixed, so an offset depends only
on the declaring file and the files it nests). ``layout.at`` is a named tuple of the offsets; numba reads a
module-level named tuple of ints as compile-time constants, so ``x[X.actuator_pressure]`` in a kernel
compiles to the same code as ``x[3]``.

Examples
--------
>>> from control.layout import Field, Layout
>>> valve = Layout("valve", [Field("opening", "1", 0.0, "0 closed .. 1 open"), Field("command", "1", 0.0, "u")])
>>> plant = Layout("plant", [Field("time", "s", 0.0, "time"), ("hp", valve), ("lp", valve)])
>>> plant.size, plant.at.hp, plant.at.lp_command
(5, 1, 4)
>>> plant.pack(hp_opening=1.0).tolist()
[0.0, 1.0, 0.0, 0.0, 0.0]
>>> plant.pack(hp_openin=1.0)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
hea_core.errors.ParameterError: parameter hp_openin=1.0: expected one of the fields of plant: time, hp_opening, ...
"""

from __future__ import annotations

import collections
import keyword
from collections.abc import Iterable, Mapping
from typing import NamedTuple

import numpy as np

from hea_core.errors import ParameterError


class Field(NamedTuple):
    """One float slot: ``name`` (an identifier), SI ``unit`` ("1" for a pure number), ``default`` (None: the
    assembly computes it, e.g. from :class:`control.plant.params.DriveParams`) and what it means."""

    name: str
    unit: str
    default: float | None
    doc: str


class Layout:
    """An ordered list of named float slots; ``(prefix, layout)`` entries nest a block under ``prefix``.

    A nested block's fields are named ``prefix_field``; ``prefix`` itself names the block's first slot (the
    offset a block kernel such as :func:`control.components.valve.valve_step` is given).
    """

    def __init__(self, title: str, entries: Iterable[Field | tuple[str, Layout]]):
        self.title = title
        fields: list[tuple[Field, int]] = []
        blocks: dict[str, tuple[int, Layout]] = {}
        offset = 0
        for entry in entries:
            if isinstance(entry, Field):
                fields.append((entry, offset))
                offset += 1
                continue
            prefix, block = entry
            blocks[prefix] = (offset, block)
            for f, o in block.fields:
                fields.append((f._replace(name=f"{prefix}_{f.name}"), offset + o))
            for name, (o, b) in block.blocks.items():
                blocks[f"{prefix}_{name}"] = (offset + o, b)
            offset += block.size
        self.fields = tuple(fields)
        self.blocks = blocks
        self.size = offset
        names = [f.name for f, _ in fields] + list(blocks)
        bad = [n for n in names if not n.isidentifier() or keyword.iskeyword(n)]
        dup = sorted({n for n in names if names.count(n) > 1})
        if bad or dup:
            raise ValueError(f"layout {title!r}: names must be distinct identifiers ({bad or dup})")
        offsets = [o for _, o in fields] + [o for o, _ in blocks.values()]
        kind = "".join(w.capitalize() for w in title.replace("-", " ").split() if w.isalnum()) or "Layout"
        #: the offsets by name (a named tuple of ints: compile-time constants in a kernel)
        self.at = collections.namedtuple(kind, names)(*offsets)

    @property
    def names(self) -> tuple[str, ...]:
        """The fields' names in slot order."""
        return tuple(f.name for f, _ in self.fields)

    def field(self, name: str) -> Field:
        for f, _ in self.fields:
            if f.name == name:
                return f
        raise KeyError(f"{name!r} is not a field of {self.title}")

    def default(self, name: str) -> float:
        """The declared default of field ``name`` (so a dataclass can take its default from the owner)."""
        d = self.field(name).default
        if d is None:
            raise KeyError(f"{self.title}.{name} has no default (the assembly computes it)")
        return d

    def pack(self, values: Mapping[str, float] | None = None, /, **named: float) -> np.ndarray:
        """A ``float64`` array of ``size`` values with each field's value (given by name) or its default.

        Raises :class:`hea_core.errors.ParameterError` naming an unknown field or one without a value."""
        given = {**(values or {}), **named}
        known = set(self.names)
        for k, v in given.items():
            if k not in known:
                raise ParameterError(k, v, f"one of the fields of {self.title}: {', '.join(self.names)}")
        out = np.empty(self.size)
        for f, o in self.fields:
            v = given.get(f.name, f.default)
            if v is None:
                raise ParameterError(f.name, None, f"a value in {f.unit} ({f.doc}; it has no default)")
            out[o] = float(v)
        return out

    def unpack(self, array) -> dict[str, float]:
        """``{name: value}`` of an array packed with this layout."""
        a = np.asarray(array, dtype=float)
        if a.shape != (self.size,):
            raise ParameterError(self.title, a.shape, f"an array of {self.size} values")
        return {f.name: float(a[o]) for f, o in self.fields}

    def table(self) -> list[dict]:
        """One row a field (offset, name, unit, default, meaning), for documentation."""
        return [
            {"offset": o, "name": f.name, "unit": f.unit, "default": f.default, "doc": f.doc} for f, o in self.fields
        ]

    def __repr__(self) -> str:
        return f"Layout({self.title!r}, {self.size} slots: {', '.join(self.names)})"
