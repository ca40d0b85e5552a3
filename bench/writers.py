"""Write bench files in the three formats the readers take (for exports, round trips and reference data).

Each writer takes a frame whose column names already carry the units to write (``pressure_kPa``,
``force_N``, or a lab's own headers) and a metadata mapping for the header. Files are written to a
temporary name and renamed, so a failed write leaves nothing half-written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from bench.columns import MEASURED
from hea_core.errors import InputError
from hea_core.units import from_si


def with_units(points: pd.DataFrame, units: dict[str, str]) -> pd.DataFrame:
    """SI columns (``pressure_Pa``, ``force_N``, ``angle_rad``, ``tip_x_m``, ...) to ``units``.

    ``units`` maps a measured quantity (a key of :data:`bench.columns.MEASURED`: ``pressure``, ``force``,
    ``angle``, ``tip_x``, ...) to the unit to write; columns without a unit (``direction``, ``repeat``, ...)
    pass through.
    """
    out = {}
    for c in points.columns:
        base, _, si = c.rpartition("_")
        if base in MEASURED:
            unit = units.get(base, si)
            out[f"{base}_{unit}"] = from_si(points[c].to_numpy(dtype=float), unit, MEASURED[base])
        else:
            out[c] = points[c].to_numpy()
    return pd.DataFrame(out)


def _atomic(path: Path, write) -> Path:
    from hea_core.atomic import atomic_path

    with atomic_path(path) as tmp:
        write(tmp)
    return Path(path)


def write_csv(path, frame: pd.DataFrame, meta: dict | None = None, float_format: str = "%.6g") -> Path:
    """Tidy CSV; ``meta`` becomes ``# key: value`` YAML lines above the header."""

    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            if meta:
                for line in yaml.safe_dump(meta, sort_keys=False, default_flow_style=None, width=1000).splitlines():
                    f.write(f"# {line}\n")
            frame.to_csv(f, index=False, float_format=float_format, lineterminator="\n")

    return _atomic(path, write)


def write_lvm(
    path,
    frame: pd.DataFrame,
    meta: dict | None = None,
    operator: str = "",
    date: str = "2016/09/01",
    time: str = "10:00:00",
    x_column: str | None = "time_s",
) -> Path:
    """LabVIEW Measurement File (Writer_Version 2, tab separated, one segment, one X column).

    Every column but ``x_column`` must be numeric (LVM channels are numbers); ``meta`` goes into the
    header ``Description`` as ``key=value; ...`` with mappings written as inline YAML.
    """
    chans = [c for c in frame.columns if c != x_column]
    for c in chans:
        if not np.issubdtype(frame[c].dtype, np.number):
            raise InputError(f"LVM channels are numeric; column {c!r} is {frame[c].dtype}", column=c)
    desc = "; ".join(f"{k}={_inline(v)}" for k, v in (meta or {}).items())
    if "\t" in desc or "\n" in desc:
        raise InputError("LVM description cannot hold tabs or newlines")
    n = len(frame)
    x = frame[x_column].to_numpy(dtype=float) if x_column else np.arange(n, dtype=float)
    lines = [
        "LabVIEW Measurement\t",
        "Writer_Version\t2",
        "Reader_Version\t2",
        "Separator\tTab",
        "Decimal_Separator\t.",
        "Multi_Headings\tNo",
        "X_Columns\tOne",
        "Time_Pref\tRelative",
        f"Operator\t{operator}",
        f"Date\t{date}",
        f"Time\t{time}",
        f"Description\t{desc}",
        "***End_of_Header***\t",
        "",
        f"Channels\t{len(chans)}\t",
        "Samples\t" + "\t".join([str(n)] * len(chans)) + "\t",
        "Date\t" + "\t".join([date] * len(chans)) + "\t",
        "Time\t" + "\t".join([time] * len(chans)) + "\t",
        "X_Dimension\t" + "\t".join(["Time"] * len(chans)) + "\t",
        "X0\t" + "\t".join(["0.0000000000000000E+0"] * len(chans)) + "\t",
        "Delta_X\t" + "\t".join([f"{(x[1] - x[0]) if n > 1 else 1.0:.6g}"] * len(chans)) + "\t",
        "***End_of_Header***\t",
        "X_Value\t" + "\t".join(chans) + "\tComment",
    ]
    data = np.column_stack([x] + [frame[c].to_numpy(dtype=float) for c in chans])
    body = ["\t".join(f"{v:.6g}" for v in r) for r in data]

    def write(tmp):
        Path(tmp).write_text("\n".join(lines + body) + "\n", encoding="utf-8")

    return _atomic(path, write)


def _inline(v):
    if isinstance(v, (dict, list)):
        return yaml.safe_dump(v, default_flow_style=True, width=1000).strip()
    return v


def write_tdms(path, frame: pd.DataFrame, meta: dict | None = None, group: str = "Measurement") -> Path:
    """TDMS: one group, a channel per column with NI's ``unit_string`` property from the name's suffix.

    A column ``pressure_kPa`` becomes channel ``pressure`` with ``unit_string = "kPa"``; metadata go to
    the file properties (mappings as inline YAML text, since TDMS properties are scalars).
    """
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    from hea_core.units import split_unit

    props = {k: (_inline(v) if isinstance(v, (dict, list)) else v) for k, v in (meta or {}).items()}
    objs = [RootObject(properties=props), GroupObject(group)]
    for c in frame.columns:
        base, unit = split_unit(c)
        values = frame[c].to_numpy()
        if not np.issubdtype(values.dtype, np.number):
            values = values.astype(str)
        objs.append(ChannelObject(group, base, values, properties={"unit_string": unit} if unit else {}))

    def write(tmp):
        with TdmsWriter(str(tmp)) as w:
            w.write_segment(objs)

    return _atomic(path, write)
