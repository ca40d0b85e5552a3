"""The Design page's Inverse panel: ``hea design inverse`` from the panel's form.

:func:`inverse` runs the request as the command does (:func:`actuator_design.inverse.run.run_request`: the
same options, the same ``--json`` document) and writes the chosen design's ``design.json`` where the app
keeps its design (the Drive page reads it). :func:`path_points` reads the form's path text (one
``pressure_kPa, tip_x_mm, tip_y_mm`` a line) into the CSV the command's ``--path`` takes.
:func:`candidate_rows` flattens the answer's candidates for the panel's table; :func:`chosen_view` bends
the chosen design's meshes for the 3-D view.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from actuator_design import meshes
from actuator_design.designfile import load_design
from actuator_design.inverse.curves import layer_shape
from actuator_design.inverse.run import run_request
from hea.app.services.bench import bench_fits
from hea.app.services.common import noop
from hea_core.atomic import write_text
from hea_core.errors import InputError
from hea_core.output import dumps

#: the form's option names, as the command's
OPTIONS = (
    "target_angle_deg",
    "at_kPa",
    "min_force_N",
    "force_angle_deg",
    "max_volume_ml",
    "payload_g",
    "payload_height_mm",
    "payload_at_kPa",
    "segments",
    "materials",
    "fem_check",
    "fem_mesh",
    "length_mm",
    "wall_mm",
    "r_in_mm",
    # the search's budget (the command's --pop-size, --generations, --samples; the panel keeps the defaults)
    "pop_size",
    "generations",
    "samples",
)


def path_points(text: str, folder: Path) -> Path | None:
    """The form's path text as a CSV the command reads (None when empty); bad lines name their number."""
    lines = [ln.strip() for ln in (text or "").splitlines() if ln.strip()]
    if not lines:
        return None
    rows = []
    for i, ln in enumerate(lines, 1):
        parts = [p.strip() for p in ln.replace(";", ",").split(",")]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            vals = []
        if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
            raise InputError(f"path line {i}: {ln!r}: expected pressure_kPa, tip_x_mm, tip_y_mm")
        rows.append(vals)
    f = Path(folder) / "path.csv"
    write_text(f, "pressure_kPa,tip_x_mm,tip_y_mm\n" + "".join(f"{a:g},{b:g},{c:g}\n" for a, b, c in rows))
    return f


def inverse(
    options: dict, design_path, path_text: str = "", executor="dask", cache_dir=None, progress=noop, fits_db=None
) -> dict:
    """``hea design inverse ... --out design_path --json`` with the form's ``options``; the document.
    ``fits_db``: also the store's fitted materials (``hea bench fit --db DB --json > fits.json`` then
    ``--fits fits.json``)."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise InputError(f"unknown inverse option(s) {', '.join(unknown)}")
    opts = {k: v for k, v in options.items() if v not in (None, "")}
    if isinstance(opts.get("materials"), (list, tuple)):
        opts["materials"] = ",".join(opts["materials"])
    with tempfile.TemporaryDirectory(prefix="hea-app-inverse-") as tmp:
        path = path_points(path_text, Path(tmp))
        if path is not None:
            opts["path"] = str(path)
        if fits_db is not None:
            fits = Path(tmp) / "fits.json"
            write_text(fits, dumps(bench_fits(fits_db)) + "\n")
            opts["fits"] = str(fits)
        return run_request(opts, Path(design_path), executor=executor, cache_dir=cache_dir, progress=progress)


def candidate_rows(doc: dict) -> list[dict]:
    """One row a candidate: design, model's verdict, probability, FEM check and the model's error."""
    rows = []
    for i, c in enumerate(doc["candidates"]):
        fem = c.get("fem") or {}
        me = fem.get("model_error") or {}
        ferr = fem.get("errors") or []
        rows.append(
            {
                "rank": i + 1,
                "found_by": c.get("origin", "search"),
                "material": c["material"],
                "segments": " + ".join(
                    f"{s['kind'][0]} {s['length_mm']:.0f} mm/{s['fiber_turns']}" for s in c["segments"]
                ),
                "r_in_mm": c["r_in_mm"],
                "wall_mm": c["wall_mm"],
                "length_mm": c["length_mm"],
                "model_met": c["model"]["met"],
                "model_worst_error": max(c["model"]["target_errors"], default=0.0),
                "force_N": c["model"]["force_N"],
                "volume_ml": c["model"]["volume_ml"],
                "p_all": (c.get("probabilities") or {}).get("all"),
                "fem_met": fem.get("met") if fem else None,
                "fem_worst_error": max((e for e in ferr if e is not None), default=None),
                "model_vs_fem_angle_pct": None
                if me.get("largest_angle_rel") is None
                else 100 * me["largest_angle_rel"],
            }
        )
    return rows


#: mesh resolution of the 3-D view
VIEW_SIDES = 32


def chosen_view(design_path, pressure_Pa: float) -> dict:
    """The chosen design (its design.json) bent at ``pressure_Pa`` for the 3-D view: the tube and the layer
    fibre as (vertices in mm, faces), in the mesh frame (:mod:`actuator_design.meshes`: the layer's base at
    y = r_o), and that offset so curves in the tip frame can be drawn beside it."""
    d = load_design(design_path).design
    shape = layer_shape(d, float(pressure_Pa), d.model())
    parts = {"tube": meshes.tube_mesh(d, sides=VIEW_SIDES), "strain-limiting fiber": meshes.layer_mesh(d, sides=6)}
    parts = {k: meshes.bend(v, d, shape=shape) for k, v in parts.items() if v is not None}
    return {
        "parts": {k: (np.asarray(m.vertices) * 1e3, np.asarray(m.faces)) for k, m in parts.items()},
        "layer_offset_mm": d.r_out_m * 1e3,
    }
