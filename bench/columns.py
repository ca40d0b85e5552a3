"""Canonical bench columns, a lab's column map, and unit conversion of columns to SI.

A bench file's measured columns carry their unit in the name (``pressure_kPa``, ``force_N``,
``tip_x_mm``, ``angle_deg``); :func:`parse_column` maps each header (after applying the lab's
column map, e.g. ``{"Pressure (kPa)": "pressure_kPa"}``) to a canonical quantity and its SI factor.

Canonical quantities (SI name in the store -> hea_core.units quantity):

==============  ===========  ==========================================================
quantity        SI column    meaning
==============  ===========  ==========================================================
pressure        pressure_Pa  gauge pressure in the bore
force           force_N      load-cell force at the tip (blocked-force test)
angle           angle_rad    bending angle of the free tip (constant-curvature angle)
tip_x, tip_y    tip_x_m ...  tip position in the base frame (x along the straight tube)
tip_dx, tip_dy  tip_dx_m     transition of the end from its straight position (L, 0)
time            time_s       sample time
==============  ===========  ==========================================================

Text columns without unit: ``test_id``, ``material``, ``sample_id``, ``direction`` (load/unload, or
+1/-1 in numeric formats), ``repeat`` (integer), ``fiber_turns`` (integer).
"""

from __future__ import annotations

from dataclasses import dataclass

from hea_core.units import FACTORS

#: measured quantity -> hea_core.units quantity
MEASURED: dict[str, str] = {
    "pressure": "pressure",
    "force": "force",
    "angle": "angle",
    "tip_x": "length",
    "tip_y": "length",
    "tip_dx": "length",
    "tip_dy": "length",
    "time": "time",
}

#: columns without a unit
PLAIN = ("test_id", "material", "sample_id", "direction", "repeat", "fiber_turns")

#: the guide to bringing a lab's own files in (a sidecar that maps their channels), named by the messages
GUIDE = "docs/bench_files.md"

#: LabVIEW writes the time axis as X_Value; a column map may name it otherwise
DEFAULT_MAP = {"X_Value": "time_s"}


@dataclass(frozen=True)
class ColumnSpec:
    """How one source column maps to the store.

    ``quantity`` is a key of :data:`MEASURED` or a name of :data:`PLAIN`; ``factor`` the SI factor
    (1 for plain columns); ``source`` the header as written in the file.
    """

    source: str
    name: str
    quantity: str
    unit: str | None
    factor: float


def parse_column(header: str, column_map: dict[str, str] | None = None):
    """Map one header to a :class:`ColumnSpec`, or return an error message (str).

    The column map is applied first (exact header match), then the name is split at its last
    underscore into quantity and unit. Returns ``None`` for a header listed in the map as ``null``
    (a column the lab wants ignored).
    """
    cmap = dict(DEFAULT_MAP)
    cmap.update(column_map or {})
    name = header.strip()
    if name in cmap:
        mapped = cmap[name]
        if mapped is None:
            return None
        name = str(mapped)
    if name in PLAIN:
        return ColumnSpec(header, name, name, None, 1.0)
    if "_" not in name:
        return _unknown(header, name)
    base, unit = name.rsplit("_", 1)
    if base not in MEASURED:
        return _unknown(header, name)
    table = FACTORS[MEASURED[base]]
    if unit not in table:
        return f"unknown {MEASURED[base]} unit {unit!r} in column {header!r}; expected one of {', '.join(table)}"
    return ColumnSpec(header, name, base, unit, table[unit])


def _unknown(header: str, name: str) -> str:
    known = ", ".join(list(PLAIN) + [f"{q}_<unit>" for q in MEASURED])
    shown = header if header == name else f"{header} (mapped to {name})"
    return (
        f"unknown column {shown!r}; expected one of {known}, or map it with column_map in a sidecar "
        f"(hea bench sidecar FILE --map 'CHANNEL=force_N'; guide: {GUIDE})"
    )
