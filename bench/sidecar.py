"""A sidecar template for a file whose channels are not bench columns (a lab's own LVM, TDMS or CSV).

A real LabVIEW file names its channels as the lab typed them (``Pressão ABS. (MPa)``, ``Load``): the
validator refuses them until a sidecar ``<stem>.yaml`` beside the file maps each channel to a bench column
(``quantity_unit``: ``pressure_kPa``, ``force_N``, ``tip_x_mm``, ...) and states what the file does not say
(material, fiber turns, the step pattern). :func:`sidecar_text` writes that YAML from a channel map and the
file's own channels (every channel the map does not name and the validator would refuse is listed as
``null``, ignored, so the user sees it and can map it instead); ``hea bench sidecar FILE --map
'Load=force_N' ...`` and the app's Bench page use it. The guide: ``docs/bench_files.md``.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from bench.columns import GUIDE, parse_column
from bench.fileinfo import FileInfo
from hea_core.atomic import write_text
from hea_core.errors import InputError, ParameterError
from hea_core.units import FACTORS

#: map targets that mean "ignore this channel"
IGNORE = ("", "-", "null", "none", "ignore")


def parse_map(items, flag: str = "--map") -> dict[str, str | None]:
    """``["Load (N)=force_N", "Temp=-"]`` -> ``{"Load (N)": "force_N", "Temp": None}`` (None: ignored).

    The split is at the last ``=`` (a channel name may hold one; a bench column never does). Raises
    :class:`ParameterError` naming ``flag`` for an item without ``=`` or a target that is no bench column.
    """
    out: dict[str, str | None] = {}
    for item in items or []:
        if "=" not in item:
            raise ParameterError(flag, item, "CHANNEL=quantity_unit, e.g. 'Load (N)=force_N' ('CHANNEL=-' ignores it)")
        src, dst = (s.strip() for s in item.rsplit("=", 1))
        if not src:
            raise ParameterError(flag, item, "a channel name before '='")
        if dst.lower() in IGNORE:
            out[src] = None
            continue
        spec = parse_column(dst)
        if isinstance(spec, str) or spec is None:
            raise ParameterError(flag, item, f"a bench column after '=' ({spec})")
        out[src] = dst
    return out


def parse_steps(text: str, unit: str, flag: str = "--steps") -> dict:
    """``"0.5:5:0.5"`` and ``"bar"`` -> ``{"start": 0.5, "stop": 5.0, "step": 0.5, "unit": "bar"}``."""
    if unit not in FACTORS["pressure"]:
        raise ParameterError(f"{flag}-unit", unit, f"a pressure unit: {', '.join(FACTORS['pressure'])}")
    parts = str(text).split(":")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise ParameterError(flag, text, "START:STOP:STEP in the steps' unit, e.g. 0.5:5:0.5") from None
    if not (0 <= start < stop and step > 0):
        raise ParameterError(flag, text, "0 <= START < STOP and STEP > 0")
    return {"start": start, "stop": stop, "step": step, "unit": unit}


def sidecar_doc(
    info: FileInfo,
    column_map: dict | None = None,
    *,
    material: str | None = None,
    fiber_turns: int | None = None,
    steps: dict | None = None,
    test_id: str | None = None,
    kind: str | None = None,
) -> dict:
    """The sidecar's keys for the file ``info`` describes (what :func:`sidecar_text` writes as YAML).

    ``column_map`` names file channels; a channel it does not name that is no bench column as it stands
    is mapped to None (ignored). A name the file does not have is an :class:`InputError` naming it and the
    file's channels.
    """
    names = [c.name for c in info.channels]
    cmap = dict(column_map or {})
    unknown = [k for k in cmap if k not in names]
    if unknown:
        raise InputError(
            f"no channel {unknown[0]!r} in the file; its channels: {', '.join(repr(n) for n in names)}",
            file=info.path,
        )
    full: dict[str, str | None] = {}
    for name in names:
        if name in cmap:
            full[name] = cmap[name]
        elif name != "X_Value" and isinstance(parse_column(name), str):
            full[name] = None
    doc: dict = {}
    for key, value in (("test_id", test_id), ("material", material), ("fiber_turns", fiber_turns), ("kind", kind)):
        if value is not None:
            doc[key] = value
    if steps:
        doc["steps"] = dict(steps)
    if full:
        doc["column_map"] = full
    return doc


def sidecar_text(info: FileInfo, doc: dict) -> str:
    """YAML of ``doc`` with a comment heading and, for each key a bench test needs that ``doc`` lacks, a
    commented line saying what to write."""
    lines = [
        f"# sidecar of {Path(info.path).name}: maps its channels to bench columns (quantity_unit) and states",
        f"# what the file does not say; keys and units: {GUIDE}",
    ]
    hints = {
        "material": "# material: PDMS        # the elastomer (hea materials list)",
        "fiber_turns": "# fiber_turns: 240      # hoop turns of the fiber",
        "steps": "# steps: {start: 0.5, stop: 5, step: 0.5, unit: bar}   # the pressure steps (else inferred)",
    }
    lines += [h for k, h in hints.items() if k not in doc]
    body = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, default_flow_style=False)
    if (doc.get("column_map") or {}) and any(v is None for v in doc["column_map"].values()):
        lines.append("# column_map: a channel mapped to null is ignored; map it (e.g. force_N) to use it")
    return "\n".join(lines) + "\n" + body


def write_sidecar(data_path, text: str, out=None, force: bool = False) -> Path:
    """Write ``text`` to ``out`` (default ``<stem>.yaml`` beside ``data_path``); refuses to replace a file
    unless ``force`` (a sidecar holds a lab's metadata)."""
    data_path = Path(data_path)
    target = data_path.with_suffix(".yaml") if out is None else Path(out)
    if target.suffix.lower() not in (".yaml", ".yml"):
        raise ParameterError("--out", str(target), "a .yaml or .yml file (the sidecar is read as <stem>.yaml)")
    if target.exists() and not force:
        raise InputError("exists already; not replacing it (--force replaces it)", file=target)
    write_text(target, text)
    return target


__all__ = ["GUIDE", "parse_map", "parse_steps", "sidecar_doc", "sidecar_text", "write_sidecar"]
