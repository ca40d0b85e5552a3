"""The design report: the pressure-unit question, the fiber-turns effect (FEM and reduced model), the
paper's C_A and the modulus it implies, and the reduced model's agreement with the FEM.

:func:`units_question` computes, for each of the paper's elastomers, the free bending angle and the
blocked force (held straight, and at 10 deg contact) at 5 kPa and at 500 kPa (reduced model, FEM-corrected),
so the reader can see which reading of the paper's "0.5 to 5 KPa" fits "TPE and NR still bend about 90 deg"
and a 10 N load cell. :func:`turns_effect` runs N = 0..400 with the reduced model (the paper's Fig. 4 axes:
force and bending vs turns); :func:`fem_turns_answer` answers the paper's "240 turns gave the highest force
and bending" from the FEM reference points (``data/design/fem_reference.csv``) at 100, 200 and 500 kPa.
:func:`compliance_question` compares the paper's C_A = 3.3e11 Pa/m^3 with the FEM's and finds the PDMS
modulus that would give it. :func:`write_report` writes an HTML page, the figures and CSV tables.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from actuator_design.sweep import OPERATING_PRESSURE_PA
from elastomers.hyperelastic import NeoHookean
from hea_core import paper

PAPER_MATERIALS = ("PUR", "TPE", "NR", "PDMS")
TURNS_PRESSURES_PA = (100e3, 200e3, 500e3)


def units_question(materials=PAPER_MATERIALS, pressures_Pa=(5e3, 500e3), turns=240, contact_deg=10.0):
    """DataFrame: material, pressure, angle_deg, status, force_straight_N, force_10deg_N, mu0."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.force import blocked_force
    from actuator_design.geometry import Design

    rows = []
    for m in materials:
        d = Design(material=m, fiber_turns=turns)
        model = d.model()
        sol = solve(d, np.asarray(pressures_Pa, float), model=model)
        for i, p in enumerate(pressures_Pa):
            rows.append(
                {
                    "material": m,
                    "pressure_kPa": p / 1e3,
                    "mu0_MPa": model.mu0 / 1e6,
                    "angle_deg": float(np.degrees(sol.angle_rad[i])),
                    "status": STATUS_NAMES[int(sol.status[i])],
                    "force_straight_N": float(sol.blocked_force_straight_N[i]),
                    f"force_at_{contact_deg:g}deg_N": float(blocked_force(d, p, np.radians(contact_deg), model)),
                }
            )
    return pd.DataFrame(rows)


def turns_effect(material="PDMS", pressures_Pa=(5e3, *TURNS_PRESSURES_PA), turns=range(401)):
    """DataFrame over N of the reduced model's angle and straight blocked force at each pressure."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.geometry import Design

    n = np.asarray(list(turns))
    d = Design(material=material, fiber_turns=0)
    model = d.model()
    frames = []
    for p in pressures_Pa:
        sol = solve(d, np.full(n.shape, float(p)), n, model=model)
        frames.append(
            pd.DataFrame(
                {
                    "material": material,
                    "pressure_kPa": p / 1e3,
                    "fiber_turns": n,
                    "angle_deg": np.degrees(sol.angle_rad),
                    "force_straight_N": sol.blocked_force_straight_N,
                    "volume_ml": sol.volume_m3 * 1e6,
                    "hoop_strain_mid": sol.hoop_strain_mid,
                    "status": [STATUS_NAMES[int(c)] for c in sol.status],
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def fem_turns_answer(reference=None, material="PDMS", pressures_Pa=TURNS_PRESSURES_PA):
    """The FEM's angle and blocked force over turns at each pressure, and where each peaks.

    Returns ``(table DataFrame, summary list)``; a turns count whose FEM did not reach a pressure has no
    row there (its ramp stopped: the summary names it).
    """
    import pandas as pd

    from actuator_design.validation import load_reference

    ref = load_reference(reference)
    ref = ref[ref["material"] == material]
    rows, summ = [], []
    for p in pressures_Pa:
        at = ref[np.isclose(ref["pressure_Pa"], p)].sort_values("fiber_turns")
        reached = set(at["fiber_turns"])
        missing = sorted(set(ref["fiber_turns"]) - reached)
        for r in at.itertuples():
            rows.append(
                {
                    "pressure_kPa": p / 1e3,
                    "fiber_turns": int(r.fiber_turns),
                    "fem_angle_deg": float(np.degrees(r.angle_rad)),
                    "fem_blocked_force_N": None if pd.isna(r.blocked_force_N) else float(r.blocked_force_N),
                    "fem_volume_ml": float(r.volume_m3) * 1e6,
                    "fem_bulge_per_r_out": r.bulge_between_turns_per_r_out,
                }
            )
        if at.empty:
            summ.append({"pressure_kPa": p / 1e3, "reached_by": [], "not_reached_by": missing})
            continue
        ia = at["angle_rad"].idxmax()
        f = at.dropna(subset=["blocked_force_N"])
        jf = f["blocked_force_N"].idxmax() if len(f) else None
        a240 = at[at["fiber_turns"] == 240]
        summ.append(
            {
                "pressure_kPa": p / 1e3,
                "best_angle_turns": int(at.loc[ia, "fiber_turns"]),
                "best_angle_deg": float(np.degrees(at.loc[ia, "angle_rad"])),
                "angle_at_240_deg": float(np.degrees(a240["angle_rad"].iloc[0])) if len(a240) else None,
                "best_force_turns": None if jf is None else int(f.loc[jf, "fiber_turns"]),
                "best_force_N": None if jf is None else float(f.loc[jf, "blocked_force_N"]),
                "force_at_240_N": float(a240["blocked_force_N"].iloc[0]) if len(a240) else None,
                "force_spread_over_turns": None
                if not len(f)
                else float(f["blocked_force_N"].max() / f["blocked_force_N"].min() - 1),
                "reached_by": sorted(int(n) for n in reached),
                "not_reached_by": [int(n) for n in missing],
            }
        )
    return pd.DataFrame(rows), summ


def compliance_question(reference=None, p_op_Pa=OPERATING_PRESSURE_PA, turns=240):
    """The FEM's secant C_A of PDMS (Shore-A modulus) at ``p_op``, and the modulus that gives the paper's.

    For a neo-Hookean wall the FEM's volume depends on p/mu only (tested; the yarn's fixed EA aside), so
    ``dV(p; mu) = dV_ref(p mu_ref / mu)``: the modulus giving ``p_op / dV = C_A,paper`` is
    ``mu = p_op / q`` with ``dV_ref(q mu_ref) = p_op / C_A,paper``, interpolated on the FEM curve of PDMS at
    ``turns`` turns. Cross-checked with the reduced model (FEM-corrected), solved for mu by bisection.
    """
    from actuator_design.bending import DELTA_MAX, layer_compliance, solve
    from actuator_design.geometry import Design
    from actuator_design.validation import load_reference

    ref = load_reference(reference)
    g = ref[(ref["material"] == "PDMS") & (ref["fiber_turns"] == turns)].sort_values("pressure_Pa")
    mu_ref = float(g["mu0_Pa"].iloc[0])
    p, dv = g["pressure_Pa"].to_numpy(float), g["volume_m3"].to_numpy(float)
    ca_fem = p_op_Pa / float(np.interp(p_op_Pa, p, dv))
    target = p_op_Pa / paper.C_A_PA_PER_M3
    # dV_ref is increasing in p: invert at the target volume
    q = float(np.interp(target, dv, p)) / mu_ref
    mu_fem = p_op_Pa / q
    d = Design(material="PDMS", fiber_turns=turns)
    ca_red = p_op_Pa / float(solve(d, p_op_Pa).volume_m3)
    from scipy.optimize import brentq

    def gap(x):
        return np.log(p_op_Pa / float(solve(d, p_op_Pa, model=NeoHookean(np.exp(x))).volume_m3) / paper.C_A_PA_PER_M3)

    # a few evaluations (each builds a moment table): Brent on ln mu, to 0.1 %, up to 100 x the Shore modulus
    # or the stiffest wall whose yarn compliance the model holds for (delta is proportional to mu)
    mu_top = min(100 * mu_ref, 0.99 * DELTA_MAX / layer_compliance(d, NeoHookean(mu_ref)) * mu_ref)
    mu_red = float(np.exp(brentq(gap, np.log(mu_ref), np.log(mu_top), xtol=1e-3)))
    return {
        "operating_pressure_kPa": p_op_Pa / 1e3,
        "fiber_turns": turns,
        "shore_mu_MPa": mu_ref / 1e6,
        "fem_C_A_Pa_per_m3": ca_fem,
        "reduced_C_A_Pa_per_m3": ca_red,
        "paper_C_A_Pa_per_m3": paper.C_A_PA_PER_M3,
        "volume_for_paper_C_A_ml": target * 1e6,
        "implied_mu_fem_MPa": mu_fem / 1e6,
        "implied_mu_reduced_MPa": mu_red / 1e6,
        "implied_E_fem_MPa": 3 * mu_fem / 1e6,
        "implied_over_shore": mu_fem / mu_ref,
    }


def turns_figure(df, path, fem=None):
    """The paper's Fig. 4 axes: bending angle and blocked force vs turns (reduced model lines, FEM dots)."""
    from hea_core import plotting

    fig, (ax1, ax2) = plotting.new_figure(1, 2, size=(9.5, 4.4), layout="constrained")
    colour = {float(p): f"C{i}" for i, p in enumerate(sorted(df["pressure_kPa"].unique()))}  # one a pressure
    for p, g in df.groupby("pressure_kPa"):
        ok = g["status"].isin(["ok", "no-bending"])
        c = colour[float(p)]
        ax1.plot(g["fiber_turns"][ok], g["angle_deg"][ok], "-", color=c, label=f"{p:g} kPa, reduced model")
        ax2.plot(g["fiber_turns"][ok], g["force_straight_N"][ok], "-", color=c)
    if fem is not None and len(fem):
        for p, g in fem.groupby("pressure_kPa"):
            c = colour.get(float(p), "k")
            ax1.plot(g["fiber_turns"], g["fem_angle_deg"], "o", color=c, ms=5, label=f"{p:g} kPa, FEM")
            ax2.plot(g["fiber_turns"], g["fem_blocked_force_N"], "o", color=c, ms=5)
    for ax in (ax1, ax2):
        ax.axvline(240, color="0.5", lw=0.8)
        ax.set_xlabel("fiber turns N per 170 mm")
    ax1.set_ylabel("free bending angle (deg)")
    ax2.set_ylabel("blocked force (N)")
    ax2.set_title("lines: tip held straight, constant curvature; dots: FEM point stop", fontsize=8)
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=7)  # below the axes: no curve hidden
    fig.suptitle(f"{df['material'].iloc[0]}: effect of fiber turns (model output; grey line: the paper's 240)")
    return plotting.save(fig, path)


def write_report(out_dir) -> Path:
    """Write ``design_report.html`` and its figures and tables into ``out_dir``."""
    import pandas as pd

    from actuator_design import validation
    from hea_core.atomic import write_table, write_text
    from hea_core.html import Page

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    uq = units_question()
    write_table(uq, out / "units_question.csv")
    te = turns_effect()
    write_table(te, out / "turns_effect.csv")
    fem_tab, fem_sum = fem_turns_answer()
    write_table(fem_tab, out / "fem_turns_effect.csv")
    turns_figure(te[te["pressure_kPa"] > 5], out / "turns_effect.png", fem_tab)
    ca = compliance_question()
    val = validation.write(out)
    page = Page("Actuator design: the pressure unit, the fiber turns, C_A, and the reduced model against the FEM")
    page.p(
        "Model output (not measurements) for the paper's tube (L 170 mm, r_o 8 mm, r_i 5 mm): the nonlinear "
        "FEM (actuator_design.fem, felupe) and the reduced moment balance corrected by it; Shore-A "
        "neo-Hookean walls."
    )
    page.table(uq, caption="Bending and blocked force at 5 kPa and 500 kPa (reduced model)")
    page.image_file(out / "turns_effect.png", caption="Bending and force vs turns (PDMS): FEM dots, reduced lines")
    page.table(
        pd.DataFrame(fem_sum).drop(columns=["reached_by"], errors="ignore"),
        caption="FEM: where the optimum over turns falls",
    )
    page.table(fem_tab, caption="FEM points, PDMS")
    page.table(
        pd.DataFrame([ca]), caption="The paper's C_A = 3.3e11 Pa/m^3 against the FEM, and the modulus it implies"
    )
    page.image_file(out / "validation.png", caption="Reduced model against the FEM (+-5 % band)")
    summary = {k: v for k, v in val.items() if k in ("calibration", "held-out")}
    page.table(pd.DataFrame(summary).T.reset_index(names="role"), caption="Largest errors of the reduced model")
    path = out / "design_report.html"
    write_text(path, page.html())
    return path
