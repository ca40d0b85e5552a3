"""Unit conversion at the edges: column and option names carry units, the code works in SI.

``to_si(values, unit, quantity)`` and ``from_si`` convert; ``split_unit("pressure_kPa")`` parses a
column name into ``("pressure", "kPa")``. Unknown units raise :class:`hea_core.errors.InputError` naming the
unit and the ones accepted.
"""

from __future__ import annotations

import math

import numpy as np

from hea_core.errors import InputError

# factor to SI for each quantity; keys are as users write them (case-sensitive where it matters: mm vs Mm)
FACTORS: dict[str, dict[str, float]] = {
    "pressure": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "bar": 1e5, "mbar": 1e2, "psi": 6894.757293168361, "atm": 101325.0},
    "stress": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "psi": 6894.757293168361},
    "force": {"N": 1.0, "mN": 1e-3, "kN": 1e3, "gf": 9.80665e-3, "kgf": 9.80665, "lbf": 4.4482216152605},
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "in": 0.0254},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "volume": {"m3": 1.0, "ml": 1e-6, "mL": 1e-6, "l": 1e-3, "L": 1e-3, "mm3": 1e-9, "cm3": 1e-6},
    "mass": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0},
    "flow": {"m3_per_s": 1.0, "l_per_min": 1e-3 / 60.0, "L_per_min": 1e-3 / 60.0, "ml_per_s": 1e-6},
}


def factor(unit: str, quantity: str) -> float:
    """SI factor of ``unit`` for ``quantity`` (value_SI = value * factor)."""
    try:
        table = FACTORS[quantity]
    except KeyError:
        raise InputError(f"unknown quantity {quantity!r}; known: {', '.join(FACTORS)}") from None
    try:
        return table[unit]
    except KeyError:
        raise InputError(f"unknown {quantity} unit {unit!r}; expected one of {', '.join(table)}") from None


def to_si(values, unit: str, quantity: str):
    """Convert ``values`` in ``unit`` to SI. Scalars stay scalars, arrays become float arrays."""
    f = factor(unit, quantity)
    if np.isscalar(values):
        return float(values) * f
    return np.asarray(values, dtype=float) * f


def from_si(values, unit: str, quantity: str):
    """Convert SI ``values`` to ``unit``."""
    f = factor(unit, quantity)
    if np.isscalar(values):
        return float(values) / f
    return np.asarray(values, dtype=float) / f


def split_unit(column: str) -> tuple[str, str | None]:
    """Split ``"pressure_kPa"`` into ``("pressure", "kPa")``; a name without suffix gives ``(name, None)``.

    The unit is the longest known unit of any quantity that ends the name after an underscore, so the
    compound flow units keep their underscores (``"pump_flow_l_per_min"`` -> ``("pump_flow", "l_per_min")``).
    """
    best = None
    for table in FACTORS.values():
        for unit in table:
            if column.endswith("_" + unit) and len(column) > len(unit) + 1 and (best is None or len(unit) > len(best)):
                best = unit
    if best is None:
        return column, None
    return column[: -len(best) - 1], best
