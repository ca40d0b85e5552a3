"""The Design page's actions: ``hea design sweep``, ``choose``, ``mesh`` and the ``design.json`` they write."""

from __future__ import annotations

import io
import math
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd

from actuator_design import meshes, sweep
from actuator_design.designfile import design_document
from actuator_design.geometry import Design
from actuator_design.kinematics import SELF_CONTACT_ANGLE_RAD, self_contact_pressure
from elastomers.library import load_materials
from hea.app.services.common import noop
from hea_core.atomic import write_text
from hea_core.cliargs import check_number
from hea_core.errors import InputError, ParameterError
from hea_core.output import dumps


def material_names() -> list[str]:
    return list(load_materials()["name"])


def run_sweep(
    materials,
    turns="0:400:20",
    pressure_kPa="0:600:10",
    r_in_mm="5",
    wall_mm="3",
    length_mm="170",
    winding_stiffening=False,
    progress=noop,
) -> pd.DataFrame:
    """``hea design sweep`` with the same range syntax; one task at a time so progress can be shown.

    Tasks are independent pure functions (``actuator_design.sweep``), so running them one by one gives
    the rows, in the same order, that the CLI's process pool gives.
    """
    tasks = sweep.tasks_from_options(materials, turns, pressure_kPa, r_in_mm, wall_mm, length_mm, winding_stiffening)
    frames = []
    for i, task in enumerate(tasks):
        progress(i / len(tasks), f"group {i + 1} of {len(tasks)}: {task['material']}")
        frames.append(sweep.run([task], "serial"))
    progress(1.0, f"{len(tasks)} groups")
    return pd.concat(frames, ignore_index=True)


def choose(df: pd.DataFrame, operating_pressure_kPa=200.0, payload_g=30.0, rule="max-angle") -> tuple:
    """``hea design choose``: the per-design summary (Pareto front) and the choice dict of its ``--json``."""
    op = _positive(operating_pressure_kPa, "--operating-pressure-kPa")
    pay = _nonnegative(payload_g, "--payload-g")
    check_number(op, "--operating-pressure-kPa", "kPa", above=0.0)
    check_number(pay, "--payload-g", "g", minimum=0.0)
    return sweep.chosen(df, op * 1e3, pay * 1e-3, rule, sweep_name="hea app")


def chosen_design(choice: dict) -> Design:
    """The :class:`Design` of a choice (:func:`actuator_design.sweep.design_of`, as ``hea design choose``)."""
    return sweep.design_of(choice)


def design_curves(df: pd.DataFrame, choice: dict) -> pd.DataFrame:
    """The swept rows of the chosen design (angle and blocked force against pressure)."""
    sel = np.ones(len(df), dtype=bool)
    for k in sweep.DESIGN_KEYS:
        v = choice[k]
        col = df[k].to_numpy()
        sel &= (col == v) if isinstance(v, (str, bool, np.bool_)) else np.isclose(col.astype(float), float(v))
    return df[sel].sort_values("pressure_Pa").reset_index(drop=True)


def self_contact_Pa(curves: pd.DataFrame) -> float | None:
    """Where the chosen design's curve reaches a full turn and the tube touches itself (Pa), or None
    (:func:`actuator_design.kinematics.self_contact_pressure`; rows the model covers only)."""
    ok = curves["status"].isin(["ok", "no-bending"])
    return self_contact_pressure(curves["pressure_Pa"][ok].to_numpy(), curves["angle_rad"][ok].to_numpy())


def design_json(choice: dict, n_pressures=61, progress=noop) -> dict:
    """The ``design.json`` document ``hea design choose`` writes for this choice."""
    progress(None, "bending, force and volume tables; payload tables from the elastica")
    return design_document(
        chosen_design(choice),
        operating_pressure_Pa=float(choice["operating_pressure_Pa"]),
        choice=choice,
        n_pressures=int(n_pressures),
    )


def write_design_json(doc: dict, path) -> Path:
    """Write a design document atomically (the same bytes as ``hea design choose --out``)."""
    return write_text(Path(path), dumps(doc) + "\n")


#: mesh resolution of the 3-D view (the downloads use the library's defaults, as ``hea design mesh``)
VIEW_SIDES, VIEW_HELIX = 32, (8, 4)


def mesh_view(design: Design, pressure_Pa: float) -> dict:
    """The bent actuator at ``pressure_Pa`` for the 3-D view: parts as (vertices in mm, faces), angle."""
    theta, shape = meshes.bent_by(design, float(pressure_Pa))
    parts = {
        "tube": meshes.tube_mesh(design, sides=VIEW_SIDES),
        "hoop fiber": meshes.helix_mesh(design, per_turn=VIEW_HELIX[0], sides=VIEW_HELIX[1]),
        "strain-limiting fiber": meshes.layer_mesh(design, sides=6),
    }
    parts = {k: v for k, v in parts.items() if v is not None}
    if theta is not None or shape is not None:
        parts = {k: meshes.bend(v, design, theta=theta, shape=shape) for k, v in parts.items()}
    angle = theta if theta is not None else (shape.angle_rad if shape is not None else 0.0)
    return {
        "angle_rad": angle,
        "self_contact": bool(angle >= SELF_CONTACT_ANGLE_RAD),
        "parts": {k: (np.asarray(m.vertices) * 1e3, np.asarray(m.faces)) for k, m in parts.items()},
    }


def mesh_file(design: Design, fmt: str, pressure_Pa: float | None = None, mould: bool = False) -> tuple[str, bytes]:
    """``hea design mesh [--pressure-kPa P] [--mould] --out actuator.<fmt>`` as one download.

    Without ``mould``: the actuator (straight, or bent to the free shape at ``pressure_Pa``): a GLB scene of
    named parts (metres), or for STL/OBJ/PLY (one body a file, millimetres, :func:`actuator_design.meshes.export`)
    a zip of the files the CLI writes. With ``mould``: a zip of the two mould halves and the core, each a
    ``<fmt>`` file.
    """
    fmt = fmt.lower().lstrip(".")
    if fmt not in meshes.EXPORT_TYPES:
        raise InputError(f"unknown mesh format {fmt!r}; expected one of {', '.join(meshes.EXPORT_TYPES)}")
    with tempfile.TemporaryDirectory(prefix="hea-app-mesh-") as tmp:
        tmp = Path(tmp)
        if mould:
            written = []
            for name, m in meshes.mould_meshes(design).items():
                written += meshes.export({name: m}, tmp / f"actuator_{name}.{fmt}")
            return f"actuator_mould_{meshes.FILE_UNITS[fmt]}.zip", _zip(written)
        theta, shape = meshes.bent_by(design, pressure_Pa)
        written = meshes.export(meshes.actuator_meshes(design, theta=theta, shape=shape), tmp / f"actuator.{fmt}")
        if len(written) == 1:
            return written[0].name, written[0].read_bytes()
        return f"actuator_{fmt}_{meshes.FILE_UNITS[fmt]}.zip", _zip(written)


def _zip(paths) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for p in paths:
            z.write(p, Path(p).name)
    return buf.getvalue()


def _positive(v, name):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(name, v, "a number > 0") from None
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(name, v, "a number > 0")
    return x


def _nonnegative(v, name):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(name, v, "a number >= 0") from None
    if not (math.isfinite(x) and x >= 0):
        raise ParameterError(name, v, "a number >= 0")
    return x
