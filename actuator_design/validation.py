"""The reduced model's agreement with the FEM reference: a table of errors and a figure (``hea design validate``).

The FEM is the project's own reference model, so this is agreement between two models of the project,
not a validation against measurements (the name of the command and files is kept for compatibility).

Reference: ``data/design/fem_reference.csv`` (``scripts/make_fem_calibration.py``: the FEM of
:mod:`actuator_design.fem`, coarse mesh, paper's tube, Shore-A neo-Hookean PDMS, NR, TPE, PUR, 20-400
turns, 25-500 kPa, where it converged). Each reference point is recomputed with the reduced model
(:func:`actuator_design.bending.solve`, FEM correction on) and compared:

    err_angle = theta_reduced / theta_FEM - 1,      err_volume = dV_reduced / dV_FEM - 1

Points where the FEM tube has bent past a full turn (``fem_angle_deg > 360``) are kept in the table but
left out of the goal: the FEM has no contact, so there the tube passes through itself, which no real tube
does. Rows carry their ``role``: ``calibration`` points (PDMS at the calibration turns) agree by construction
up to interpolation in p/mu0, so they are a self-consistency check; ``held-out`` points (PDMS at other
turns, NR/TPE/PUR) were never used by the calibration. The goal is ``|err| <= 5 %`` over 20-400 turns and
0-500 kPa wherever the FEM converged; the summary says where it is missed and by how much. The closed form
alone (``fem_correction=False``) is in the table too, to show what the correction does.

Segmented tubes (:func:`compare_segments`): ``data/design/fem_segments_reference.csv``
(``scripts/make_fem_segments.py``: coarse mesh, free bending, 1-4 segments of the paper's section, PDMS, NR,
TPE, PUR) against :func:`actuator_design.evaluate.evaluate`, the same errors and the same 5 % goal (for a
tube without a bending segment the extension ``err_extension = (x_tip - L)_reduced / (x_tip - L)_FEM - 1``
takes the angle's place in ``err_angle``), plus the tip's distance between the two (mm). The two
``calibration`` tubes carry the end-zone losses of :mod:`actuator_design.junction` (self-consistency); the
``held-out`` ones do not.

:func:`against_fem` states a design file's error against a FEM run of its design (``hea design fem
--design``): the file's tables interpolated at the FEM's pressures.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

GOAL = 0.05
#: beyond this FEM angle the tube would touch itself (the FEM has no contact): outside the goal
FULL_TURN_DEG = 360.0


#: the columns of a FEM reference file that the comparison reads
REFERENCE_COLUMNS = (
    "role",
    "material",
    "fiber_turns",
    "pressure_Pa",
    "p_over_mu0",
    "angle_rad",
    "volume_m3",
    "blocked_force_N",
    "bulge_between_turns_per_r_out",
    "complete",
)


def load_reference(path=None):
    """The FEM reference points as a DataFrame (SI; ``#`` header lines hold the provenance)."""
    from hea_core.paths import data_path
    from hea_core.tablefile import read_csv_table

    path = Path(path) if path is not None else data_path("design", "fem_reference.csv")
    return read_csv_table(path, "FEM reference", REFERENCE_COLUMNS)


def compare(ref):
    """One row per FEM point with p > 0: reduced model (corrected and closed form) against the FEM."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.geometry import Design

    out = []
    for (mat, n), g in ref[ref["pressure_Pa"] > 0].groupby(["material", "fiber_turns"], sort=False):
        d = Design(material=str(mat), fiber_turns=int(n))
        p = g["pressure_Pa"].to_numpy(float)
        cor = solve(d, p)
        cf = solve(d, p, fem_correction=False)
        f = g.reset_index(drop=True)
        out.append(
            pd.DataFrame(
                {
                    "role": f["role"],
                    "material": mat,
                    "fiber_turns": int(n),
                    "pressure_kPa": p / 1e3,
                    "p_over_mu0": f["p_over_mu0"],
                    "fem_angle_deg": np.degrees(f["angle_rad"]),
                    "reduced_angle_deg": np.degrees(cor.angle_rad),
                    "closed_form_angle_deg": np.degrees(cf.angle_rad),
                    "err_angle": cor.angle_rad / f["angle_rad"] - 1.0,
                    "err_angle_closed_form": cf.angle_rad / f["angle_rad"] - 1.0,
                    "fem_volume_ml": f["volume_m3"] * 1e6,
                    "reduced_volume_ml": cor.volume_m3 * 1e6,
                    "err_volume": cor.volume_m3 / f["volume_m3"] - 1.0,
                    "err_volume_closed_form": cf.volume_m3 / f["volume_m3"] - 1.0,
                    "fem_blocked_force_N": f["blocked_force_N"],
                    "reduced_blocked_force_N": cor.blocked_force_straight_N,
                    "reduced_status": [STATUS_NAMES[int(s)] for s in cor.status],
                    "fem_bulge_per_r_out": f["bulge_between_turns_per_r_out"],
                    "fem_complete": f["complete"],
                    "beyond_full_turn": np.degrees(f["angle_rad"]) > FULL_TURN_DEG,
                }
            )
        )
    return pd.concat(out, ignore_index=True)


#: what compare_segments reads of a segmented reference table
SEGMENT_COLUMNS = (
    "role",
    "name",
    "material",
    "segments",
    "pressure_Pa",
    "p_over_mu0",
    "angle_rad",
    "tip_x_m",
    "tip_y_m",
    "volume_m3",
    "wall_stretch_far_side_max",
    "complete",
)


def load_segment_reference(path=None):
    """The segmented FEM reference points (SI) as a DataFrame."""
    from hea_core.tablefile import read_csv_table

    path = Path(path) if path is not None else _data("fem_segments_reference.csv")
    return read_csv_table(path, "segmented FEM reference", SEGMENT_COLUMNS)


def _data(name):
    from hea_core.paths import data_path

    return data_path("design", name)


def segmented_design(material, spec):
    """The Design of a reference row: ``spec`` is ``kind:length_mm:turns,...`` base to tip."""
    from actuator_design.geometry import Design, Segment

    segs = []
    for item in str(spec).split(","):
        kind, length_mm, turns = item.split(":")
        segs.append(Segment(float(length_mm) * 1e-3, int(turns), kind))
    return Design.from_segments(segs, material=str(material))


def compare_segments(ref):
    """One row per segmented FEM point with p > 0 against :func:`actuator_design.evaluate.evaluate`."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES
    from actuator_design.evaluate import evaluate

    out = []
    for (name, mat, spec), g in ref[ref["pressure_Pa"] > 0].groupby(["name", "material", "segments"], sort=False):
        d = segmented_design(mat, spec)
        p = g["pressure_Pa"].to_numpy(float)
        r = evaluate(d, p, force=False)
        f = g.reset_index(drop=True)
        bends = any(s.bending for s in d.segments)
        fem_ext = f["tip_x_m"].to_numpy(float) - d.length_m
        err_ext = (r.tip_x_m - d.length_m) / np.where(fem_ext != 0, fem_ext, np.nan) - 1.0
        err_angle = r.angle_rad / f["angle_rad"].to_numpy(float) - 1.0 if bends else err_ext
        out.append(
            pd.DataFrame(
                {
                    "role": f["role"],
                    "name": name,
                    "material": mat,
                    "segments": spec,
                    "pressure_kPa": p / 1e3,
                    "p_over_mu0": f["p_over_mu0"],
                    "fem_angle_deg": np.degrees(f["angle_rad"]),
                    "reduced_angle_deg": np.degrees(r.angle_rad),
                    # a tube without a bending segment: its extension takes the angle's place
                    "err_angle": err_angle if bends else err_ext,
                    "err_extension": err_ext,
                    "fem_volume_ml": f["volume_m3"] * 1e6,
                    "reduced_volume_ml": r.volume_m3 * 1e6,
                    "err_volume": r.volume_m3 / f["volume_m3"] - 1.0,
                    "fem_tip_x_mm": f["tip_x_m"] * 1e3,
                    "fem_tip_y_mm": f["tip_y_m"] * 1e3,
                    "tip_error_mm": np.hypot(r.tip_x_m - f["tip_x_m"], r.tip_y_m - f["tip_y_m"]) * 1e3,
                    "fem_wall_stretch_max": f["wall_stretch_far_side_max"],
                    "reduced_max_stretch": r.max_stretch,
                    "reduced_status": [STATUS_NAMES[int(s)] for s in r.status],
                    "fem_complete": f["complete"],
                    "beyond_full_turn": np.degrees(f["angle_rad"]) > FULL_TURN_DEG,
                }
            )
        )
    return pd.concat(out, ignore_index=True)


def against_fem(design_file, fem_doc) -> dict:
    """A design file's tables against a FEM run of its design: largest relative errors of the angle and the
    added volume (FEM points with p > 0 inside the tables' range) and the tip's RMS distance (mm)."""
    t = design_file.tables
    pts = [pt for pt in fem_doc["points"] if 0 < pt["pressure_kPa"] * 1e3 <= t["pressure_Pa"][-1]]
    if not pts:
        return {"n_points": 0, "max_abs_err_angle": None, "max_abs_err_volume": None, "tip_rms_mm": None}
    p = np.array([pt["pressure_kPa"] * 1e3 for pt in pts])

    def at(key):
        return np.interp(p, t["pressure_Pa"], t[key])

    a_fem = np.radians([pt["angle_deg"] for pt in pts])
    v_fem = np.array([pt["volume_added_m3"] for pt in pts])
    dx = at("tip_x_m") * 1e3 - np.array([pt["tip_x_mm"] for pt in pts])
    dy = at("tip_y_m") * 1e3 - np.array([pt["tip_y_mm"] for pt in pts])
    bends = np.abs(a_fem) > 1e-6
    return {
        "n_points": int(p.size),
        "pressure_kPa": (p / 1e3).tolist(),
        "err_angle": [float(e) if b else None for e, b in zip(at("angle_rad") / np.where(bends, a_fem, 1) - 1, bends)],
        "err_volume": (at("volume_m3") / v_fem - 1.0).tolist(),
        "max_abs_err_angle": float(np.max(np.abs(at("angle_rad")[bends] / a_fem[bends] - 1))) if bends.any() else None,
        "max_abs_err_volume": float(np.max(np.abs(at("volume_m3") / v_fem - 1.0))),
        "tip_rms_mm": float(np.sqrt(np.mean(dx**2 + dy**2))),
        "goal": GOAL,
        "note": "the file's model tables against this FEM run (agreement with the project's own FEM)",
    }


def summary(table) -> dict:
    """Largest errors per role and the points beyond the goal (for the report and ``--json``); the uniform
    table's closed-form errors and the segmented table's tip distance where the table has them."""
    res = {"goal": GOAL, "n_points": int(len(table)), "n_beyond_full_turn": int(table["beyond_full_turn"].sum())}
    inside = table[~table["beyond_full_turn"]]
    ok = inside[inside["reduced_status"] == "ok"]
    for role in ("calibration", "held-out"):
        t = ok[ok["role"] == role]
        if t.empty:
            continue
        r = res[role] = {"n_points": int(len(t))}
        if "name" in t:
            r["n_designs"] = int(t["name"].nunique())
        for col in ("err_angle", "err_volume", "err_angle_closed_form", "err_volume_closed_form"):
            if col in t:
                r[f"max_abs_{col}"] = float(np.max(np.abs(t[col])))
                if "closed_form" not in col:
                    r[f"median_abs_{col}"] = float(np.median(np.abs(t[col])))
        if "tip_error_mm" in t:
            r["max_tip_error_mm"] = float(np.max(t["tip_error_mm"]))
    bad = ok[(np.abs(ok["err_angle"]) > GOAL) | (np.abs(ok["err_volume"]) > GOAL)]
    keys = [
        k for k in ("role", "name", "material", "fiber_turns", "pressure_kPa", "err_angle", "err_volume") if k in bad
    ]
    res["beyond_goal"] = [
        {k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()} for row in bad[keys].to_dict("records")
    ]
    res["reduced_out_of_model"] = int(len(inside) - len(ok))
    return res


def figure(table, path, title=None):
    """Angle and volume, reduced vs FEM, per role and material (segmented: per design), with the +-5 % band."""
    from hea_core import plotting

    fig, axes = plotting.new_figure(1, 2, size=(10.0, 4.2))
    for ax, col, lab in ((axes[0], "angle_deg", "bending angle (deg)"), (axes[1], "volume_ml", "volume added (ml)")):
        fem = table[f"fem_{col}"].to_numpy(float)
        red = table[f"reduced_{col}"].to_numpy(float)
        top = float(np.nanmax(np.concatenate([fem, red]))) * 1.05
        ax.fill_between([0, top], [0, top * (1 - GOAL)], [0, top * (1 + GOAL)], color="0.9", label="+-5 %")
        ax.plot([0, top], [0, top], color="0.5", lw=0.8)
        for (role, mat), g in table.groupby(["role", "name" if "name" in table else "material"]):
            past = g["beyond_full_turn"].to_numpy(bool)
            marker = "o" if role == "held-out" else "x"
            (line,) = ax.plot(
                g.loc[~past, f"fem_{col}"], g.loc[~past, f"reduced_{col}"], marker, ms=4, ls="", label=f"{mat} ({role})"
            )
            if past.any():  # hollow: past a full turn (outside the goal)
                ax.plot(
                    g.loc[past, f"fem_{col}"],
                    g.loc[past, f"reduced_{col}"],
                    marker,
                    ms=4,
                    ls="",
                    mfc="none",
                    color=line.get_color(),
                )
        ax.set_xlabel(f"FEM {lab}")
        ax.set_ylabel(f"reduced model {lab}")
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
    axes[0].legend(loc="upper left", fontsize=7)
    pk = table["pressure_kPa"]
    if title is None:
        n = table["fiber_turns"]
        title = f"Reduced model (FEM-corrected) against the FEM: paper's tube, {n.min():.0f}-{n.max():.0f} turns"
    fig.suptitle(
        f"{title}, {pk.min():.0f}-{pk.max():.0f} kPa\n"
        "(hollow: past a full turn, where the FEM has no contact; outside the 5 % goal)",
        fontsize=10,
    )
    return plotting.save(fig, path)


def write(out_dir, reference=None) -> dict:
    """Write ``validation.csv`` and ``validation.png`` into ``out_dir``; returns the summary with paths."""
    from hea_core.atomic import write_table

    out = Path(out_dir)
    table = compare(load_reference(reference))  # read and compared before the folder appears
    out.mkdir(parents=True, exist_ok=True)
    write_table(table, out / "validation.csv")
    figure(table, out / "validation.png")
    s = summary(table)
    s["table"] = str(out / "validation.csv")
    s["figure"] = str(out / "validation.png")
    if reference is None:  # the bundled set has segmented tubes beside it
        seg = compare_segments(load_segment_reference())
        write_table(seg, out / "validation_segments.csv")
        figure(seg, out / "validation_segments.png", "Segmented tubes (1-4 segments), reduced model against the FEM")
        s["segmented"] = summary(seg)
        s["segmented"]["table"] = str(out / "validation_segments.csv")
        s["segmented"]["figure"] = str(out / "validation_segments.png")
    return s
