"""Run the FEM of segmented tubes; write data/design/fem_segments.csv and fem_segments_reference.csv.

    .venv/bin/python scripts/make_fem_segments.py [--executor serial|dask|tcp://...] [--cache DIR]

Deterministic model output (no random numbers). The FEM (``actuator_design.fem``, coarse mesh as the
uniform reference of ``scripts/make_fem_calibration.py``, free bending only) runs segmented tubes of the
paper's section, Shore-A neo-Hookean walls, 0..500 kPa in 25 kPa steps:

- :data:`CALIBRATION`: the paper's tube (PDMS, 170 mm) as one extending and one bending half, in both
  orders: ``fem_segments.csv`` holds the end-zone losses of :mod:`actuator_design.junction`,
  ``delta = (1 - t_FEM / (kappa L_b)) L_b / r_o`` over p/mu0 (proximal: extend-then-bend; distal:
  bend-then-extend).
- :data:`HELD_OUT`: other materials, lengths, orders, three and four segments, two bending segments of
  different pitch and a tube without a bending segment; never used by the calibration. ``hea design
  validate`` compares the reduced model (:func:`actuator_design.evaluate.evaluate`) with all of them.

Results are cached by a hash of their inputs (``actuator_design.fem.sweep``), so a rerun only computes what is
missing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "design"
PRESSURES_PA = np.arange(0.0, 500e3 + 1.0, 25e3)
MESH = "coarse"
E, B = "extending", "bending"
#: (name, material, [(kind, length_m, turns), ...] base to tip)
CALIBRATION = (
    ("PDMS extend-bend", "PDMS", [(E, 0.085, 120), (B, 0.085, 120)]),
    ("PDMS bend-extend", "PDMS", [(B, 0.085, 120), (E, 0.085, 120)]),
)
HELD_OUT = (
    ("NR bend-extend", "NR", [(B, 0.10, 140), (E, 0.07, 100)]),
    ("TPE extend-bend", "TPE", [(E, 0.06, 90), (B, 0.11, 150)]),
    ("PDMS bend-extend-bend", "PDMS", [(B, 0.06, 80), (E, 0.05, 70), (B, 0.06, 80)]),
    ("PDMS bend15-bend120", "PDMS", [(B, 0.085, 15), (B, 0.085, 120)]),
    ("PDMS extending", "PDMS", [(E, 0.17, 240)]),
    ("NR extend-bend-extend-bend", "NR", [(E, 0.04, 60), (B, 0.045, 60), (E, 0.04, 60), (B, 0.045, 60)]),
    ("PUR extend-bend", "PUR", [(E, 0.085, 120), (B, 0.085, 120)]),
)


def design_of(material, segs):
    from actuator_design.geometry import Design, Segment

    return Design.from_segments([Segment(L, n, k) for k, L, n in segs], material=material)


def spec(segs) -> str:
    """``kind:length_mm:turns`` joined by ``,`` (the CLI's ``--segments``)."""
    return ",".join(f"{k}:{L * 1e3:g}:{n}" for k, L, n in segs)


def tasks():
    from actuator_design.fem.sweep import make_task

    out = []
    for role, group in (("calibration", CALIBRATION), ("held-out", HELD_OUT)):
        for name, mat, segs in group:
            d = design_of(mat, segs)
            out.append((role, name, segs, d, make_task(d, PRESSURES_PA, MESH)))
    return out


def reference_rows(role, name, segs, design, doc):
    """The rows of :mod:`make_fem_calibration`'s reference, named by tube and segments instead of turns."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from make_fem_calibration import reference_rows as uniform_rows

    keep = ("mu0_Pa", "pressure_Pa", "p_over_mu0", "angle_rad", "tip_x_m", "tip_y_m", "volume_m3")
    keep += ("wall_stretch_far_side_max", "complete")
    first = {"role": role, "name": name, "material": design.material, "segments": spec(segs)}
    return [first | {k: r[k] for k in keep} for r in uniform_rows(role, design, doc)]


def end_losses(design, doc):
    """(p/mu0, delta) of a calibration tube's one bending segment (:mod:`actuator_design.junction`)."""
    from actuator_design.evaluate import evaluate

    pts = [pt for pt in doc["points"] if pt["pressure_kPa"] > 0]
    p = np.array([pt["pressure_kPa"] * 1e3 for pt in pts])
    r = evaluate(design, p)
    i = next(k for k, s in enumerate(design.segments) if s.bending)
    Lb = design.segments[i].length_m
    th_fem = np.radians([pt["angle_deg"] for pt in pts])
    delta = (1.0 - th_fem / (r.segment_curvature_1_per_m[i] * Lb)) * Lb / design.r_out_m
    return p / float(design.model().mu0), delta


def _header(what):
    import felupe

    from actuator_design.fem.sweep import FEM_VERSION

    return [
        f"# {what}",
        "# generator: scripts/make_fem_segments.py (model output of actuator_design.fem, not a measurement)",
        f"# felupe: {felupe.__version__}",
        f"# fem_version: {FEM_VERSION}",
        f"# mesh: {MESH} (trilinear hexahedra, three-field u-p-J, half model; see actuator_design.fem.mesh)",
        "# section: paper tube r_out 8 mm, r_in 5 mm, VHB4910 cap as a stiff plug, Technora T-240 d_f 0.45 mm",
        "# material: Shore-A neo-Hookean (elastomers.hardness.default_model, Gent 1958)",
        f"# pressures: 0..{PRESSURES_PA[-1] / 1e3:g} kPa in {PRESSURES_PA[1] / 1e3:g} kPa steps",
        "# segments: kind:length_mm:turns, base to tip",
    ]


def main(argv=None) -> int:
    import pandas as pd

    from actuator_design.fem.sweep import run
    from hea_core.atomic import write_text

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--executor", default="serial")
    ap.add_argument("--cache", default=None)
    args = ap.parse_args(argv)
    ts = tasks()
    docs = run([t[-1] for t in ts], args.executor, cache_dir=args.cache)
    rows, loss = [], {}
    for (role, name, segs, d, _), doc in zip(ts, docs):
        rows += reference_rows(role, name, segs, d, doc)
        if role == "calibration":
            loss[name] = end_losses(d, doc)
    (qp, dp), (qd, dd) = loss["PDMS extend-bend"], loss["PDMS bend-extend"]
    q = np.intersect1d(qp, qd)
    cal = pd.DataFrame({"p_over_mu0": q, "delta_proximal": dp[np.isin(qp, q)], "delta_distal": dd[np.isin(qd, q)]})
    head = _header("end-zone losses of a free fibre end (units of r_out), actuator_design.junction")
    write_text(OUT / "fem_segments.csv", "\n".join(head) + "\n" + cal.to_csv(index=False, float_format="%.8g"))
    head = _header("FEM reference points of segmented tubes (SI)")
    ref = pd.DataFrame(rows)
    write_text(
        OUT / "fem_segments_reference.csv", "\n".join(head) + "\n" + ref.to_csv(index=False, float_format="%.8g")
    )
    sys.stdout.write(
        f"wrote {OUT / 'fem_segments.csv'} ({len(cal)} rows) and fem_segments_reference.csv ({len(ref)})\n"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
