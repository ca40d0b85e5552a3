"""An inverse request from plain options (the CLI's flags, the app's form), units at the edge.

:func:`request_from_options` turns the options of ``hea design inverse`` (kPa, deg, mm, ml, g) into the SI
:class:`~.targets.Targets`, the :class:`~.space.Space` and the search settings, so the command and the app
read the same request the same way. A targets file (TOML, :func:`.targets.targets_from_toml`) gives the
targets and may give the space and the materials; flags given beside it replace its values. Errors name
the flag (``--at-kPa``), the file or the key.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from actuator_design.inverse.materials import fit_options, library_option, model_json_option, with_elongations
from actuator_design.inverse.space import Space
from actuator_design.inverse.targets import (
    AngleTarget,
    ForceLimit,
    PayloadLimit,
    Targets,
    TipTarget,
    read_path_csv,
    targets_from_toml,
)
from hea_core.cliargs import number_list
from hea_core.errors import InputError

#: materials considered when none is named: the paper's four
DEFAULT_MATERIALS = ("PUR", "TPE", "NR", "PDMS")


def _bounds(text, flag, unit, scale, integer=False):
    """``low:high`` (or one value) in ``unit`` -> SI pair."""
    parts = str(text).split(":")
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2:
        raise InputError(f"{flag} {text!r}: expected low:high in {unit}")
    vals = number_list(",".join(parts), flag, unit, minimum=0.0, integer=integer)
    if vals[1] < vals[0]:
        raise InputError(f"{flag} {text!r}: high {vals[1]:g} {unit} is below low {vals[0]:g} {unit}")
    return (vals[0] * scale, vals[1] * scale) if not integer else (int(vals[0]), int(vals[1]))


def materials_from(names=None, fits=None, model_json=()) -> list:
    """The material options: library ``names`` (comma text or list), a ``hea bench fit --json`` file, model
    JSON files (``NAME=FILE`` or ``FILE``)."""
    out = []
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    for n in names or []:
        out.append(library_option(n))
    if fits:
        out.extend(fit_options(fits))
    for spec in model_json or []:
        name, _, f = str(spec).rpartition("=")
        out.append(model_json_option(Path(f), name or None))
    return out


def request_from_options(
    *,
    targets_file=None,
    target_angle_deg=None,
    at_kPa=None,
    tip_mm=None,
    tip_at_kPa=None,
    path=None,
    min_force_N=None,
    force_at_kPa=None,
    force_angle_deg=None,
    max_volume_ml=None,
    operating_pressure_kPa=None,
    max_pressure_kPa=None,
    payload_g=None,
    payload_height_mm=None,
    payload_at_kPa=None,
    strength_fraction=None,
    objective=None,
    segments=None,
    materials=None,
    fits=None,
    model_json=(),
    turns=None,
    wall_mm=None,
    r_in_mm=None,
    length_mm=None,
):
    """``(Targets, Space)`` of the options (module docstring)."""
    base, rest = (None, {}) if targets_file is None else targets_from_toml(targets_file)
    kw = {}
    if target_angle_deg is not None:
        angles = number_list(target_angle_deg, "--target-angle-deg", "deg", above=0.0)
        if at_kPa is None:
            raise InputError("--target-angle-deg needs --at-kPa (the pressure of each angle)")
        ps = number_list(at_kPa, "--at-kPa", "kPa", above=0.0)
        if len(ps) != len(angles):
            raise InputError(
                f"--at-kPa gives {len(ps)} pressure(s) for {len(angles)} angle(s) of --target-angle-deg; "
                "give one pressure per angle"
            )
        kw["angles"] = [AngleTarget(p * 1e3, math.radians(a)) for a, p in zip(angles, ps)]
    if tip_mm is not None:
        v = number_list(tip_mm, "--tip-mm", "mm")
        if len(v) not in (2, 3) or tip_at_kPa is None:
            raise InputError("--tip-mm takes x,y or x,y,angle_deg (mm, mm, deg) with --tip-at-kPa")
        p = number_list(tip_at_kPa, "--tip-at-kPa", "kPa", above=0.0)[0]
        kw["tips"] = [TipTarget(p * 1e3, v[0] * 1e-3, v[1] * 1e-3, None if len(v) == 2 else math.radians(v[2]))]
    if path is not None:
        kw["path"] = read_path_csv(path)
    if min_force_N is not None:
        f = number_list(min_force_N, "--min-force-N", "N", above=0.0)[0]
        pf = force_at_kPa
        if pf is None:
            top = [t.pressure_Pa for t in kw.get("angles", base.angles if base else ())]
            if not top:
                raise InputError("--min-force-N needs --force-at-kPa (or an --at-kPa to take it from)")
            pf = max(top) / 1e3
        pf = number_list(pf, "--force-at-kPa", "kPa", above=0.0)[0]
        th = 0.0 if force_angle_deg is None else number_list(force_angle_deg, "--force-angle-deg", "deg")[0]
        if not 0.0 <= th < 180.0:
            raise InputError(f"--force-angle-deg {force_angle_deg!r}: expected 0 <= angle < 180 deg")
        kw["force"] = ForceLimit(f, pf * 1e3, math.radians(th))
    elif force_angle_deg is not None:
        raise InputError("--force-angle-deg needs --min-force-N (the force the load cell must take)")
    if payload_g is not None:
        if payload_height_mm is None or payload_at_kPa is None:
            raise InputError("--payload-g needs --payload-height-mm and --payload-at-kPa")
        kw["payload"] = PayloadLimit(
            number_list(payload_g, "--payload-g", "g", above=0.0)[0] * 1e-3,
            number_list(payload_height_mm, "--payload-height-mm", "mm")[0] * 1e-3,
            number_list(payload_at_kPa, "--payload-at-kPa", "kPa", above=0.0)[0] * 1e3,
        )
    if max_volume_ml is not None:
        kw["max_volume_m3"] = number_list(max_volume_ml, "--max-volume-ml", "ml", above=0.0)[0] * 1e-6
    if operating_pressure_kPa is not None:
        kw["operating_pressure_Pa"] = (
            number_list(operating_pressure_kPa, "--operating-pressure-kPa", "kPa", above=0)[0] * 1e3
        )
    if max_pressure_kPa is not None:
        kw["max_pressure_Pa"] = number_list(max_pressure_kPa, "--max-pressure-kPa", "kPa", above=0.0)[0] * 1e3
    if strength_fraction is not None:
        kw["strength_fraction"] = number_list(strength_fraction, "--strength-fraction", None, above=0.0, maximum=1.0)[0]
    if objective is not None:
        kw["objective"] = objective
    if base is None:
        targets = Targets(**kw)
    else:
        if "angles" in kw or "force" in kw:
            # an operating pressure defaulted from the file's targets must follow the new ones
            kw.setdefault("operating_pressure_Pa", None)
        targets = replace(base, **kw)
    names = materials if materials is not None else rest.get("materials")
    if names is None and not fits and not model_json:
        names = list(DEFAULT_MATERIALS)
    opts = with_elongations(materials_from(names, fits, model_json), targets.elongation_at_break)
    space = Space.from_dict(opts, rest.get("space", {}))
    sk = {}
    if segments is not None:
        # 1-3 and 1:3 both read as a range, 2 as exactly two segments
        sk["segments"] = _bounds(str(segments).replace("-", ":"), "--segments", "segments", 1, integer=True)
    if turns is not None:
        sk["turns"] = _bounds(turns, "--turns", "turns", 1, integer=True)
    for flag, v, field in (
        ("--wall-mm", wall_mm, "wall_m"),
        ("--r-in-mm", r_in_mm, "r_in_m"),
        ("--length-mm", length_mm, "length_m"),
    ):
        if v is not None:
            sk[field] = _bounds(v, flag, "mm", 1e-3)
    if sk:
        space = replace(space, **sk)
    return targets, space
