"""Run the FEM reference set and write data/design/fem_reference.csv and data/design/fem_calibration.csv.

    .venv/bin/python scripts/make_fem_calibration.py [--executor serial|dask|tcp://...] [--cache DIR]

Deterministic model output (no random numbers). The FEM (``actuator_design.fem``, default mesh, blocked
force included) runs on the paper's tube, Shore-A neo-Hookean walls, 0..500 kPa in 25 kPa steps:

- PDMS at :data:`CALIBRATION_TURNS` turns: the calibration set. ``fem_calibration.csv`` holds
  ``c_kappa = theta_FEM / theta_closed`` (closed form: ``actuator_design.bending.solve(...,
  fem_correction=False)``) and ``c_volume = dV_FEM / dV_kin(kappa_FEM)``, the FEM's volume over the closed
  form's kinematic volume (``actuator_design.kinematics.added_bore_volume``) at the FEM's own curvature,
  over (turns, p/mu0).
- PDMS at :data:`HELD_OUT_TURNS` turns, NR, TPE, PUR at :data:`OTHER_TURNS` and the
  :data:`DENSE_LIMIT_POINTS` (400 turns, the top of the validated range): held out, never used by the
  calibration; ``hea design validate`` compares the corrected reduced model with them (and with the
  calibration runs, which it matches by construction: the table says which is which).

Results are cached by a hash of their inputs (``actuator_design.fem.sweep``), so a rerun after an
interruption only computes what is missing. A ramp that stops before 500 kPa (the FEM did not converge)
is kept up to where it converged and says so (``complete`` column).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "design"
#: above ~43 turns the coarse mesh is in the dense-winding limit (pitch < its 4 mm rows): 60, 120 and 240
#: turns then agree within 0.3 % (measured), so 240 is the last node and more turns take its factors
CALIBRATION_TURNS = (20, 30, 40, 60, 80, 240)
HELD_OUT_TURNS = (120,)
OTHER_TURNS = (20, 240)
OTHER_MATERIALS = ("NR", "TPE", "PUR")
#: (material, turns) held out at the top of the 20-400 turn range. On the coarse mesh 400 turns lie deep in
#: the lumped dense-winding limit (pitch 0.425 mm against 4 mm rows), so they test the reduced model's
#: extrapolation of the 240-turn factors, not a bulge the mesh cannot form
DENSE_LIMIT_POINTS = (("PDMS", 400), ("NR", 400), ("TPE", 400), ("PUR", 400))
PRESSURES_PA = np.arange(0.0, 500e3 + 1.0, 25e3)
MESH = "coarse"


def tasks():
    from actuator_design.fem.sweep import make_task
    from actuator_design.geometry import Design

    out = []
    for n in CALIBRATION_TURNS + HELD_OUT_TURNS:
        out.append(("calibration" if n in CALIBRATION_TURNS else "held-out", Design(material="PDMS", fiber_turns=n)))
    for m in OTHER_MATERIALS:
        for n in OTHER_TURNS:
            out.append(("held-out", Design(material=m, fiber_turns=n)))
    for m, n in DENSE_LIMIT_POINTS:
        out.append(("held-out", Design(material=m, fiber_turns=n)))
    return [(role, d, make_task(d, PRESSURES_PA, MESH, blocked_force=True)) for role, d in out]


def reference_rows(role, design, doc):
    """Rows of fem_reference.csv of one FEM document (SI)."""
    mu0 = float(design.model().mu0)
    rows = []
    for pt in doc["points"]:
        rows.append(
            {
                "role": role,
                "material": design.material,
                "fiber_turns": design.fiber_turns,
                "mu0_Pa": mu0,
                "pressure_Pa": pt["pressure_kPa"] * 1e3,
                "p_over_mu0": pt["pressure_kPa"] * 1e3 / mu0,
                "angle_rad": np.radians(pt["angle_deg"]),
                "tip_x_m": pt["tip_x_mm"] / 1e3,
                "tip_y_m": pt["tip_y_mm"] / 1e3,
                "volume_m3": pt["volume_added_m3"],
                "blocked_force_N": pt.get("blocked_force_N"),
                "hoop_stretch_mean": pt["hoop_stretch_mean"],
                "bulge_between_turns_per_r_out": pt["bulge_between_turns_per_r_out"],
                "wall_stretch_far_side_max": pt["wall_stretch_far_side_max"],
                "complete": doc["complete"],
                "stopped_at_Pa": None if doc["stopped_at_kPa"] is None else doc["stopped_at_kPa"] * 1e3,
            }
        )
    return rows


def calibration_rows(design, doc):
    from actuator_design.bending import layer_strain, solve
    from actuator_design.kinematics import added_bore_volume

    rows = []
    pts = [pt for pt in doc["points"] if pt["pressure_kPa"] > 0]
    if not pts:
        return rows
    p = np.array([pt["pressure_kPa"] * 1e3 for pt in pts])
    closed = solve(design, p, fem_correction=False)
    mu0 = float(design.model().mu0)
    for i, pt in enumerate(pts):
        th = float(closed.angle_rad[i])
        if th <= 0 or closed.status[i] != 0:
            continue
        th_fem = np.radians(pt["angle_deg"])
        k_fem = th_fem / design.length_m
        dv_kin = float(
            added_bore_volume(design.r_out_m, design.length_m, k_fem, closed.lam2[i], layer_strain(design, k_fem))
        )
        rows.append(
            {
                "fiber_turns": design.fiber_turns,
                "p_over_mu0": p[i] / mu0,
                "c_kappa": th_fem / th,
                "c_volume": pt["volume_added_m3"] / dv_kin,
            }
        )
    return rows


def _header(lines, what):
    import felupe

    from actuator_design.fem.sweep import FEM_VERSION

    head = [
        f"# {what}",
        "# generator: scripts/make_fem_calibration.py (model output of actuator_design.fem, not a measurement)",
        f"# felupe: {felupe.__version__}",
        f"# fem_version: {FEM_VERSION}",
        f"# mesh: {MESH} (trilinear hexahedra, three-field u-p-J, half model; see actuator_design.fem.mesh)",
        "# design: paper tube L 170 mm, r_out 8 mm, r_in 5 mm, VHB4910 cap 1.5 mm as a stiff plug (100x the wall "
        "modulus, actuator_design.fem.model), Technora T-240 d_f 0.45 mm (assumed), turns as discrete rings or "
        "lumped (dense-winding limit)",
        "# material: Shore-A neo-Hookean (elastomers.hardness.default_model, Gent 1958)",
        f"# pressures: 0..{PRESSURES_PA[-1] / 1e3:g} kPa in {PRESSURES_PA[1] / 1e3:g} kPa steps",
        "# r_out_over_r_in: 1.6",
        "# length_over_r_out: 21.25",
    ]
    return "\n".join(head + lines) + "\n"


def main(argv=None) -> int:
    import pandas as pd

    from actuator_design.fem import sweep
    from hea_core.atomic import write_text

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--executor", default="serial", help="serial (default), dask or tcp://scheduler:port")
    ap.add_argument("--cache", default=None, help="FEM cache folder (default ~/.cache/hea-toolkit/fem)")
    ap.add_argument("--cached-only", action="store_true", help="use only tasks already in the cache (a preview)")
    args = ap.parse_args(argv)
    todo = tasks()
    if args.cached_only:
        cache = Path(args.cache or sweep.default_cache_dir())
        todo = [t for t in todo if (cache / f"{sweep.task_key(t[2])}.json").exists()]
    docs = sweep.run([t for _, _, t in todo], args.executor, cache_dir=args.cache, progress=True)
    ref, cal = [], []
    for (role, d, _), doc in zip(todo, docs):
        ref += reference_rows(role, d, doc)
        if role == "calibration":
            cal += calibration_rows(d, doc)
        print(
            f"{role:11s} {d.material:4s} {d.fiber_turns:3d} turns: complete {doc['complete']}, "
            f"{len(doc['points'])} points, {doc['solver'].get('elapsed_s', 0):.0f} s",
            file=sys.stderr,
        )
    OUT.mkdir(parents=True, exist_ok=True)
    rf = pd.DataFrame(ref)
    write_text(
        OUT / "fem_reference.csv",
        _header([], "FEM reference points of the paper's tube (SI)") + rf.to_csv(index=False, float_format="%.8g"),
    )
    cf = pd.DataFrame(cal).sort_values(["fiber_turns", "p_over_mu0"])
    write_text(
        OUT / "fem_calibration.csv",
        _header(
            [f"# calibration turns: {', '.join(str(n) for n in CALIBRATION_TURNS)} (PDMS)"],
            "FEM correction of the reduced model: c_kappa = theta_FEM/theta_closed, c_volume = dV_FEM/dV_closed",
        )
        + cf.to_csv(index=False, float_format="%.8g"),
    )
    print(OUT / "fem_reference.csv")
    print(OUT / "fem_calibration.csv")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
