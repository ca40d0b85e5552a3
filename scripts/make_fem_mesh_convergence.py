"""Mesh convergence of the FEM's angle and volume on the paper's tube: data/design/fem_mesh_convergence.csv.

    .venv/bin/python scripts/make_fem_mesh_convergence.py [--executor serial|dask] [--cache DIR]

The calibration and reference set (``scripts/make_fem_calibration.py``) run on the coarse mesh. Its angle
is within 1.3 % of the mesh-converged one, but its volume is not: this script runs the same design (PDMS,
240 turns, Shore-A neo-Hookean, free bending, 0..200 kPa in 50 kPa steps) on the coarse, default and fine
meshes (``actuator_design.fem.mesh.PRESETS``) and writes each output with its Richardson limit
(``actuator_design.fem.convergence.richardson``) and the coarse mesh's error against that limit, which
``actuator_design.calibration.volume_mesh_error`` reads and the reports state. Deterministic model
output; cached by input hash (``actuator_design.fem.sweep``); about 7 minutes of one core (the fine mesh
takes 5 of them).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "design" / "fem_mesh_convergence.csv"
MESHES = ("coarse", "default", "fine")
PRESSURES_PA = np.arange(0.0, 200e3 + 1.0, 50e3)


def main(argv=None) -> int:
    import felupe
    import pandas as pd

    from actuator_design.fem import sweep
    from actuator_design.fem.convergence import element_size_m, richardson
    from actuator_design.fem.mesh import tube_mesh
    from actuator_design.geometry import Design
    from hea_core.atomic import write_text

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--executor", default="serial", help="serial (default), dask or tcp://scheduler:port")
    ap.add_argument("--cache", default=None, help="FEM cache folder (default ~/.cache/hea-toolkit/fem)")
    args = ap.parse_args(argv)
    design = Design(material="PDMS", fiber_turns=240)
    tasks = [sweep.make_task(design, PRESSURES_PA, mesh) for mesh in MESHES]
    docs = sweep.run(tasks, args.executor, cache_dir=args.cache, progress=True)
    h = [element_size_m(tube_mesh(design, mesh)) for mesh in MESHES]
    mu0 = float(design.model().mu0)
    rows = []
    for k, p in enumerate(PRESSURES_PA[1:], start=1):
        row = {"pressure_Pa": p, "p_over_mu0": p / mu0}
        for q, col in (("angle_deg", "angle_rad"), ("volume_added_m3", "volume_m3")):
            vals = [float(d["points"][k][q]) for d in docs]
            vals = list(np.radians(vals)) if q == "angle_deg" else vals
            for mesh, v in zip(MESHES, vals):
                row[f"{mesh}_{col}"] = v
            lim = richardson(h, vals)
            row[f"limit_{col}"] = lim["limit"]
            row[f"order_{col}"] = lim["order"]
            row[f"coarse_{col}_error"] = vals[0] / lim["limit"] - 1.0
        rows.append(row)
    df = pd.DataFrame(rows)
    head = [
        "# FEM mesh convergence of the paper's tube: coarse, default, fine meshes and the Richardson limit (SI)",
        "# generator: scripts/make_fem_mesh_convergence.py (model output of actuator_design.fem, not a measurement)",
        f"# felupe: {felupe.__version__}",
        f"# fem_version: {sweep.FEM_VERSION}",
        f"# mesh: {', '.join(f'{m} h={x * 1e3:.3f} mm' for m, x in zip(MESHES, h))} (h = (V/cells)^(1/3))",
        "# design: PDMS, 240 turns, L 170 mm, r_out 8 mm, r_in 5 mm, Shore-A neo-Hookean, free bending",
        "# coarse_*_error: the coarse mesh's value over the limit, minus 1 (negative: the coarse mesh is stiff)",
    ]
    write_text(OUT, "\n".join(head) + "\n" + df.to_csv(index=False, float_format="%.8g"))
    print(OUT)
    for r in rows:
        print(
            f"{r['pressure_Pa'] / 1e3:5.0f} kPa: coarse angle {100 * r['coarse_angle_rad_error']:+.2f} %, "
            f"volume {100 * r['coarse_volume_m3_error']:+.2f} %",
            file=sys.stderr,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
