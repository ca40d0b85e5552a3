"""Generate the bundled SYNTHETIC bench reference set in data/bench/ (fixed seed; rerun to reproduce).

    .venv/bin/python scripts/make_bench_reference.py [--out data/bench] [--executor serial|dask] [--cache DIR]

The paper's figures carry no numbers, so this set is made from the project's models with a neo-Hookean
wall of a stated "true" shear modulus per material (:data:`TRUE_MU_PA`): the **bending** tests from the
nonlinear FEM (``actuator_design.fem``, felupe, mesh :data:`MESH`; not the reduced model the bench fits,
so those fits measure the reduced model's form error instead of recovering their own input), and the
**force** tests from the same FEM: the tube bends freely until its tip angle is the contact angle, then a
point stop on the cap's end-face centre (a frictionless load cell normal to y) holds the tip's height
there and its reaction is the force (``actuator_design.fem.simulate``, ``blocked_force=theta_c``; 0 before
contact); the bench's force fits (reduced model, ``actuator_design.force.blocked_force``) then measure
that model's form error too; plus realistic imperfections:

- the paper's protocol: 0.5 to 5 bar in 0.5 bar steps (the pressure unit follows actuator_design's
  finding: only bar, i.e. 50-500 kPa, gives the paper's ~90 deg bending and forces a 10 N cell can read;
  0.5-5 kPa bends the tube by under 1 deg), up and back down, :data:`REPEATS` repeats,
  :data:`SAMPLES` samples per plateau;
- pressure-sensor noise (:data:`P_NOISE_BAR`), load-cell noise (:data:`F_NOISE_N`, inside the declared
  cell noise of 0.01 N), tip-measurement noise (:data:`TIP_NOISE_MM`);
- repeat scatter: each repeat scales the response by a factor N(1, :data:`REPEAT_SCATTER`);
- hysteresis: unloading lies above loading by ``H sin(pi (p - p0) / (p1 - p0))``, ``H`` =
  :data:`HYSTERESIS` of the test's largest value;
- force tests meet the load cell at a contact angle of :data:`CONTACT_DEG` deg (FEM contact stop).

The FEM runs (one free ramp, and one ramp free to the contact then stopped, per design, 0..500 kPa in 25
kPa steps) are cached by a hash of their inputs (``actuator_design.fem.sweep``); the sampled pressures are
mapped onto them by monotone cubic interpolation (PCHIP) in pressure, the force curve with its contact
point (p_c, 0 N) added so the kink at contact stays where the FEM put it.

Files: force tests of the four elastomers as tidy CSV, their bending tests as LabVIEW LVM (tip position
in a lab's own headers, mapped by a sidecar YAML; direction and repeat not logged, as LabVIEW logs only
channels), PDMS at 0, 60, 120, 180 and 300 turns as one TDMS file (force) and one tidy CSV (bending, tip
transition). A test whose model leaves its range (the unreinforced tube balloons) stops at the last step
inside it and says so in its notes.
"""

from __future__ import annotations

import argparse
import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from actuator_design.fem import sweep as fem_sweep
from actuator_design.geometry import Design
from actuator_design.kinematics import tip_from_angle
from bench.protocol import step_sequence
from bench.writers import write_csv, write_lvm, write_tdms
from elastomers.hyperelastic import NeoHookean

SEED = 20161
GENERATOR = "scripts/make_bench_reference.py"
#: stated synthetic "true" shear moduli (Pa): within about 25 % of the Shore-A (Gent 1958) estimates
#: (PUR 4.39, TPE 0.99, NR 0.68, PDMS 0.50 MPa), as real moduli scatter around such correlations
TRUE_MU_PA = {"PUR": 3.5e6, "TPE": 1.15e6, "NR": 0.80e6, "PDMS": 0.42e6}
MATERIALS = ("PUR", "TPE", "NR", "PDMS")
TURNS = (0, 60, 120, 180, 300)  # PDMS; 240 is the paper's tube of the four-elastomer files
STEPS = {"start": 0.5, "stop": 5.0, "step": 0.5, "unit": "bar"}
REPEATS = 3
SAMPLES = 3
P_NOISE_BAR = 0.004
F_NOISE_N = 0.004
TIP_NOISE_MM = 0.3
REPEAT_SCATTER = 0.02
HYSTERESIS = 0.04
CONTACT_DEG = 10.0
L_MM, RO_MM, RI_MM = 170.0, 8.0, 5.0
MESH = "coarse"
FEM_PRESSURES_PA = np.arange(0.0, 500e3 + 1.0, 25e3)
_FEM: dict = {}


def _meta(material, turns, kind, extra=None):
    m = {
        "synthetic": True,
        "generator": GENERATOR,
        "seed": SEED,
        "notes": "SYNTHETIC reference data, not a measurement: bending and force from the project's FEM "
        "(actuator_design.fem, felupe; force: point stop switched on at the contact angle)",
        "material": material,
        "fiber_turns": turns,
        "length_mm": L_MM,
        "r_out_mm": RO_MM,
        "r_in_mm": RI_MM,
        "true_mu_Pa": TRUE_MU_PA[material],
        "instrument": "synthetic: Kyowa LTS-1KA 10 N load cell, LabVIEW 2012"
        if kind == "force"
        else "synthetic: tip transition",
        "load_cell_capacity_N": 10.0,
        "load_cell_noise_N": 0.01,
        "steps": STEPS,
        "date": "2016-09-01",
        "operator": "synthetic",
    }
    if kind == "force":
        m["contact_angle_deg"] = CONTACT_DEG
    m.update(extra or {})
    return m


def _design(material, turns):
    return Design(
        material=material,
        fiber_turns=turns,
        length_m=L_MM / 1e3,
        r_out_m=RO_MM / 1e3,
        r_in_m=RI_MM / 1e3,
        material_model=NeoHookean(TRUE_MU_PA[material]),
    )


def fem_tasks(designs):
    return [fem_sweep.make_task(_design(m, n), FEM_PRESSURES_PA, MESH, math.radians(CONTACT_DEG)) for m, n in designs]


def _fem(material, turns):
    """(pressure_Pa, angle_rad, force_N, contact_Pa) of the FEM ramp of one design (computed by
    :func:`main`); contact_Pa is None when the free tube does not reach the contact angle."""
    doc = _FEM[(material, turns)]
    pts = doc["points"]
    p = np.array([q["pressure_kPa"] * 1e3 for q in pts])
    th = np.radians([q["angle_deg"] for q in pts])
    f = np.array([np.nan if q.get("blocked_force_N") is None else q["blocked_force_N"] for q in pts])
    c = (doc.get("contact") or {}).get("pressure_kPa")
    return p, th, f, None if c is None else c * 1e3


#: a free tube bent further than this would touch its own base (the FEM has no contact): the test stops
THETA_MAX_DEG = 300.0


def _valid_stop(p_fem, values, theta):
    """Highest step (bar) the FEM reached with a finite value and the free angle below THETA_MAX_DEG."""
    steps = np.arange(STEPS["start"], STEPS["stop"] + 1e-9, STEPS["step"]) * 1e5
    good = p_fem[np.isfinite(values) & (np.degrees(theta) <= THETA_MAX_DEG)]
    top = good.max() if good.size else 0.0
    inside = steps[steps <= top + 1e-6]
    return float(inside[-1] / 1e5) if inside.size else None


def _test(rng, material, turns, kind):
    """One synthetic test in SI: time_s, pressure_Pa, direction, repeat and the measured value(s)."""
    from scipy.interpolate import PchipInterpolator

    design = _design(material, turns)
    p_fem, th_fem, f_fem, p_contact = _fem(material, turns)
    values = f_fem if kind == "force" else th_fem
    # a stopped tube cannot curl onto itself: only the bending tests end at THETA_MAX_DEG
    stop = _valid_stop(p_fem, values, th_fem if kind == "bending" else np.zeros_like(th_fem))
    notes = {}
    if stop is None:
        raise SystemExit(f"{material} {turns} turns: the FEM reached no step of the protocol")
    if stop < STEPS["stop"]:
        notes["stopped_at_bar"] = stop
        notes["notes"] = (
            f"SYNTHETIC; the test stops at {stop:g} bar: beyond it the FEM did not converge (the wall balloons "
            f"between turns) or the free tube bends past {THETA_MAX_DEG:g} deg and would touch itself"
            if kind == "bending"
            else f"SYNTHETIC; the test stops at {stop:g} bar: beyond it the FEM's stopped ramp did not converge"
        )
    ok = np.isfinite(values)
    pc, vc = p_fem[ok], values[ok]
    if kind == "force" and p_contact is not None and not np.any(np.isclose(pc, p_contact)):
        i = int(np.searchsorted(pc, p_contact))
        pc, vc = np.insert(pc, i, p_contact), np.insert(vc, i, 0.0)
    curve = PchipInterpolator(pc, vc, extrapolate=True)
    seq = step_sequence(STEPS["start"] * 1e5, stop * 1e5, STEPS["step"] * 1e5, REPEATS, SAMPLES)
    n = len(seq)
    p = seq["nominal_Pa"].to_numpy() + rng.normal(0, P_NOISE_BAR * 1e5, n)
    p0, p1 = seq["nominal_Pa"].min(), seq["nominal_Pa"].max()
    gain = 1.0 + rng.normal(0, REPEAT_SCATTER, REPEATS)[seq["repeat"].to_numpy() - 1]
    shape = np.where(seq["direction"] == "unload", np.sin(np.pi * (seq["nominal_Pa"] - p0) / (p1 - p0)), 0.0)
    out = seq[["time_s", "direction", "repeat"]].copy()
    out["pressure_Pa"] = p
    if kind == "force":
        f = np.maximum(curve(np.maximum(p, 0.0)), 0.0)
        f = gain * f + HYSTERESIS * f.max() * shape + rng.normal(0, F_NOISE_N, n)
        out["force_N"] = f
    else:
        th = np.maximum(curve(p), 0.0)
        th = gain * th + HYSTERESIS * th.max() * shape
        x, y = tip_from_angle(th, design.length_m)
        out["tip_x_m"] = x + rng.normal(0, TIP_NOISE_MM / 1e3, n)
        out["tip_y_m"] = y + rng.normal(0, TIP_NOISE_MM / 1e3, n)
    return out, notes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "data" / "bench"))
    ap.add_argument("--executor", default="serial", help="FEM executor: serial (default), dask or tcp://...")
    ap.add_argument("--cache", default=None, help="FEM cache folder (default ~/.cache/hea-toolkit/fem)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    designs = [(m, 240) for m in MATERIALS] + [("PDMS", n) for n in TURNS]
    docs = fem_sweep.run(fem_tasks(designs), args.executor, cache_dir=args.cache, progress=True)
    _FEM.update(dict(zip(designs, docs)))
    rng = np.random.default_rng(SEED)
    warnings.simplefilter("ignore")
    written = []
    for mat in MATERIALS:
        t, notes = _test(rng, mat, 240, "force")
        frame = pd.DataFrame(
            {
                "time_s": t["time_s"],
                "pressure_bar": t["pressure_Pa"] / 1e5,
                "force_N": t["force_N"],
                "direction": t["direction"],
                "repeat": t["repeat"],
            }
        )
        written.append(
            write_csv(
                out / f"force_{mat}.csv", frame, _meta(mat, 240, "force", {"test_id": f"{mat}-240-force", **notes})
            )
        )
    for mat in MATERIALS:
        t, notes = _test(rng, mat, 240, "bending")
        frame = pd.DataFrame(
            {
                "time_s": t["time_s"],
                "Pressure (bar)": t["pressure_Pa"] / 1e5,
                "Tip X (mm)": t["tip_x_m"] * 1e3,
                "Tip Y (mm)": t["tip_y_m"] * 1e3,
            }
        )
        meta = _meta(mat, 240, "bending", {"test_id": f"{mat}-240-bending", **notes})
        head = {k: meta[k] for k in ("synthetic", "generator", "seed")}
        path = write_lvm(out / f"bending_{mat}.lvm", frame, head, operator="synthetic")
        # the LVM header already has Date and Operator (LabVIEW's own fields)
        side = {k: v for k, v in meta.items() if k not in head and k not in ("date", "operator")}
        side["column_map"] = {"Pressure (bar)": "pressure_bar", "Tip X (mm)": "tip_x_mm", "Tip Y (mm)": "tip_y_mm"}
        import yaml

        (out / f"bending_{mat}.yaml").write_text(
            f"# SYNTHETIC metadata of bending_{mat}.lvm ({GENERATOR}, seed {SEED})\n"
            + yaml.safe_dump(side, sort_keys=False),
            encoding="utf-8",
        )
        written.append(path)
    force_parts, bend_parts = [], []
    for n in TURNS:
        t, notes = _test(rng, "PDMS", n, "force")
        force_parts.append(
            pd.DataFrame(
                {
                    "test_id": f"PDMS-{n}-force",
                    "fiber_turns": float(n),
                    "time_s": t["time_s"],
                    "pressure_bar": t["pressure_Pa"] / 1e5,
                    "force_N": t["force_N"],
                    "direction": t["direction"],
                    "repeat": t["repeat"].astype(float),
                }
            )
        )
        t, notes_b = _test(rng, "PDMS", n, "bending")
        bend_parts.append(
            pd.DataFrame(
                {
                    "test_id": f"PDMS-{n}-bending",
                    "fiber_turns": n,
                    "time_s": t["time_s"],
                    "pressure_bar": t["pressure_Pa"] / 1e5,
                    "tip_dx_mm": (t["tip_x_m"] - L_MM / 1e3) * 1e3,
                    "tip_dy_mm": t["tip_y_m"] * 1e3,
                    "direction": t["direction"],
                    "repeat": t["repeat"],
                }
            )
        )
    meta = _meta("PDMS", None, "force")
    meta.pop("fiber_turns")
    meta["notes"] += "; one test per fiber_turns value; tests stop where the FEM stopped converging"
    written.append(write_tdms(out / "force_PDMS_turns.tdms", pd.concat(force_parts, ignore_index=True), meta))
    meta = _meta("PDMS", None, "bending")
    meta.pop("fiber_turns")
    meta["notes"] += "; tip transition from the straight position (L, 0); one test per fiber_turns value"
    written.append(write_csv(out / "bending_PDMS_turns.csv", pd.concat(bend_parts, ignore_index=True), meta))
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
