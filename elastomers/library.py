"""The materials library: ``data/elastomers.csv`` (installed as ``hea_core.data``).

The paper's four tube elastomers (Kelageri et al., Appendix and Table "Hardness of Elastomers"): PUR
(ToppFlex, Oy Toppi Ab, Shore A 85), TPE (polyolefin TPV LKA 05/08, Teknikum Oy, 55), NR (in-house, 45 phr
N-234 carbon black, 45) and PDMS (37), each with the paper's tube geometry (length 170 mm, outer radius
8 mm, inner radius 5 mm; cap 1.5 mm of VHB4910 for the commercial tubes, 15 mm of the same compound for
NR). Five cast silicones common in soft robotics are added because real tensile tests of them are in the
Soft Robotics Materials Database (Marechal et al. 2021); their hardness and density are the supplier's
published values. Every row carries a ``source``; every density carries ``density_source`` (a class
value from a named analogous product where the paper's own product has no published figure, said so).

Columns (SI, units in names): ``name, full_name, family, shore_a`` (empty for materials measured on
another scale), ``hardness, hardness_scale`` (``A`` or ``00``), ``hardness_source, supplier, product,
description, length_m, r_out_m, r_in_m, cap_length_m, cap_material, density_kg_per_m3, density_source,
srmd_file, source``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import lru_cache

from hea_core.errors import DataFormatError, InputError
from hea_core.paths import data_path

#: the paper's four elastomers, in the order of its table
PAPER_MATERIALS = ("PUR", "TPE", "NR", "PDMS")

_REQUIRED = (
    "name",
    "shore_a",
    "hardness",
    "hardness_scale",
    "supplier",
    "density_kg_per_m3",
    "density_source",
    "source",
)


@dataclass(frozen=True)
class Material:
    """One row of the library (SI units; ``None`` where the library has no value).

    Attributes
    ----------
    name : str
        Short name used everywhere (``"PDMS"``, ``"Dragon Skin 30"``).
    shore_a : float or None
        Shore A hardness (ASTM D2240 type A); ``None`` when the hardness was measured on another scale.
    hardness, hardness_scale : float, str
        The published hardness and its durometer scale (``"A"`` or ``"00"``).
    density_kg_per_m3 : float
        Density (kg/m^3), with its citation in ``density_source``.
    length_m, r_out_m, r_in_m, cap_length_m : float or None
        The paper's tube geometry (m) for the paper's materials.
    srmd_file : str or None
        File name of the material's tensile test in the Soft Robotics Materials Database, if any.
    """

    name: str
    full_name: str
    family: str
    shore_a: float | None
    hardness: float
    hardness_scale: str
    hardness_source: str
    supplier: str
    product: str | None
    description: str
    length_m: float | None
    r_out_m: float | None
    r_in_m: float | None
    cap_length_m: float | None
    cap_material: str | None
    density_kg_per_m3: float
    density_source: str
    srmd_file: str | None
    source: str

    def to_dict(self) -> dict:
        return asdict(self)


def _clean(v):
    """pandas gives NaN for empty cells; the library means 'no value', so make it None explicitly."""
    if v is None:
        return None
    if isinstance(v, float) and math.isnan(v):
        return None
    return v


@lru_cache(maxsize=1)
def _table():
    import pandas as pd

    path = data_path("elastomers.csv")
    try:
        df = pd.read_csv(path, dtype={"hardness_scale": str, "srmd_file": str, "product": str})
    except (OSError, pd.errors.ParserError) as exc:
        raise DataFormatError(f"cannot read the materials table: {exc}", file=path) from exc
    missing = [c for c in _REQUIRED if c not in df.columns]
    if missing:
        raise DataFormatError(f"missing column(s) {', '.join(missing)}", file=path)
    for i, row in df.iterrows():
        if not (row["density_kg_per_m3"] > 0):
            raise DataFormatError(
                "density_kg_per_m3 must be > 0", file=path, row=int(i) + 2, column="density_kg_per_m3"
            )
        if not isinstance(row["source"], str) or not row["source"].strip():
            raise DataFormatError("every material needs a source", file=path, row=int(i) + 2, column="source")
    return df


def load_materials():
    """The library as a DataFrame (a copy; one row per material, columns as in the module docstring)."""
    return _table().copy()


def material_names() -> list[str]:
    return list(_table()["name"])


def get_material(name: str) -> Material:
    """One material by name (case-insensitive, e.g. ``"pdms"``).

    Raises
    ------
    hea_core.errors.InputError
        Unknown name; the message lists the known ones.
    """
    df = _table()
    key = str(name).strip().lower()
    hit = df[df["name"].str.lower() == key]
    if hit.empty:
        raise InputError(f"unknown material {name!r}; known: {', '.join(df['name'])}", column="material")
    row = {k: _clean(v) for k, v in hit.iloc[0].to_dict().items()}
    kw = {f: row.get(f) for f in Material.__dataclass_fields__}
    for f in ("shore_a", "hardness", "length_m", "r_out_m", "r_in_m", "cap_length_m", "density_kg_per_m3"):
        if kw[f] is not None:
            kw[f] = float(kw[f])
    kw["hardness_scale"] = str(kw["hardness_scale"])
    return Material(**kw)
