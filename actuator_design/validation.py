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


def summary(table) -> dict:
    """Largest errors per role and the points beyond the goal (for the report and ``--json``)."""
    res = {"goal": GOAL, "n_points": int(len(table)), "n_beyond_full_turn": int(table["beyond_full_turn"].sum())}
    inside = table[~table["beyond_full_turn"]]
    for role in ("calibration", "held-out"):
        t = inside[(inside["role"] == role) & (inside["reduced_status"] == "ok")]
        if t.empty:
            continue
        res[role] = {
            "n_points": int(len(t)),
            "max_abs_err_angle": float(np.max(np.abs(t["err_angle"]))),
            "max_abs_err_volume": float(np.max(np.abs(t["err_volume"]))),
            "median_abs_err_angle": float(np.median(np.abs(t["err_angle"]))),
            "median_abs_err_volume": float(np.median(np.abs(t["err_volume"]))),
            "max_abs_err_angle_closed_form": float(np.max(np.abs(t["err_angle_closed_form"]))),
            "max_abs_err_volume_closed_form": float(np.max(np.abs(t["err_volume_closed_form"]))),
        }
    bad = inside[(np.abs(inside["err_angle"]) > GOAL) | (np.abs(inside["err_volume"]) > GOAL)]
    res["beyond_goal"] = [
        {
            "role": r.role,
            "material": r.material,
            "fiber_turns": int(r.fiber_turns),
            "pressure_kPa": float(r.pressure_kPa),
            "err_angle": float(r.err_angle),
            "err_volume": float(r.err_volume),
            "reduced_status": r.reduced_status,
        }
        for r in bad.itertuples()
    ]
    out_of_model = inside[inside["reduced_status"] != "ok"]
    res["reduced_out_of_model"] = int(len(out_of_model))
    return res


def figure(table, path):
    """Angle and volume, reduced vs FEM, per material and turns, with the +-5 % band."""
    from hea_core import plotting

    fig, axes = plotting.new_figure(1, 2, size=(10.0, 4.2))
    for ax, col, lab in ((axes[0], "angle_deg", "bending angle (deg)"), (axes[1], "volume_ml", "volume added (ml)")):
        fem = table[f"fem_{col}"].to_numpy(float)
        red = table[f"reduced_{col}"].to_numpy(float)
        top = float(np.nanmax(np.concatenate([fem, red]))) * 1.05
        ax.fill_between([0, top], [0, top * (1 - GOAL)], [0, top * (1 + GOAL)], color="0.9", label="+-5 %")
        ax.plot([0, top], [0, top], color="0.5", lw=0.8)
        for (role, mat), g in table.groupby(["role", "material"]):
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
    n, pk = table["fiber_turns"], table["pressure_kPa"]
    fig.suptitle(
        f"Reduced model (FEM-corrected) against the FEM: paper's tube, {n.min():.0f}-{n.max():.0f} turns, "
        f"{pk.min():.0f}-{pk.max():.0f} kPa\n"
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
    return s
