"""The design report: the pressure-unit question, the fiber-turns effect, and the sweep's choice.

:func:`units_question` computes, for each of the paper's elastomers, the free bending angle and the
blocked force (held straight, and at 10 deg contact) at 5 kPa and at 500 kPa, with and without the
winding-stiffening assumption, so the reader can see which reading of the paper's "0.5 to 5 KPa" fits
"TPE and NR still bend about 90 deg" and a 10 N load cell. :func:`turns_effect` runs N = 0..400 (the
paper's Fig. 4 axes: force and bending vs turns). :func:`write_report` writes an HTML page, the figures
and CSV tables into a folder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from actuator_design.sweep import OPERATING_PRESSURE_PA

PAPER_MATERIALS = ("PUR", "TPE", "NR", "PDMS")


def units_question(materials=PAPER_MATERIALS, pressures_Pa=(5e3, 500e3), turns=240, contact_deg=10.0):
    """DataFrame: material, pressure, stiffening, angle_deg, status, force_straight_N, force_10deg_N, mu0."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.force import blocked_force
    from actuator_design.geometry import Design

    rows = []
    for m in materials:
        for stiff in (True, False):
            d = Design(material=m, fiber_turns=turns, winding_stiffening=stiff)
            model = d.model()
            sol = solve(d, np.asarray(pressures_Pa, float), model=model)
            for i, p in enumerate(pressures_Pa):
                rows.append(
                    {
                        "material": m,
                        "pressure_kPa": p / 1e3,
                        "winding_stiffening": stiff,
                        "mu0_MPa": model.mu0 / 1e6,
                        "angle_deg": float(np.degrees(sol.angle_rad[i])),
                        "status": STATUS_NAMES[int(sol.status[i])],
                        "force_straight_N": float(sol.blocked_force_straight_N[i]),
                        f"force_at_{contact_deg:g}deg_N": float(blocked_force(d, p, np.radians(contact_deg), model)),
                    }
                )
    return pd.DataFrame(rows)


def turns_effect(material="PDMS", pressures_Pa=(5e3, OPERATING_PRESSURE_PA, 500e3), turns=range(401)):
    """DataFrame over N of angle and straight blocked force at each pressure, with and without stiffening."""
    import pandas as pd

    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.geometry import Design

    n = np.asarray(list(turns))
    frames = []
    for stiff in (True, False):
        d = Design(material=material, fiber_turns=0, winding_stiffening=stiff)
        model = d.model()
        for p in pressures_Pa:
            sol = solve(d, np.full(n.shape, float(p)), n, model=model)
            frames.append(
                pd.DataFrame(
                    {
                        "material": material,
                        "winding_stiffening": stiff,
                        "pressure_kPa": p / 1e3,
                        "fiber_turns": n,
                        "angle_deg": np.degrees(sol.angle_rad),
                        "force_straight_N": sol.blocked_force_straight_N,
                        "hoop_strain_mid": sol.hoop_strain_mid,
                        "status": [STATUS_NAMES[int(c)] for c in sol.status],
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def turns_summary(df) -> list[dict]:
    """Where angle and force peak over N, per pressure and stiffening (in-model points only)."""
    out = []
    for (stiff, p), g in df.groupby(["winding_stiffening", "pressure_kPa"]):
        ok = g[g["status"].isin(["ok", "no-bending"])]
        if ok.empty:
            continue
        ia = ok["angle_deg"].idxmax()
        row240 = ok[ok["fiber_turns"] == 240]
        fmax = ok["force_straight_N"].max()
        # force saturates: report the fewest turns reaching 99 % of the best
        n99 = int(ok[ok["force_straight_N"] >= 0.99 * fmax]["fiber_turns"].min())
        out.append(
            {
                "winding_stiffening": bool(stiff),
                "pressure_kPa": float(p),
                "best_angle_turns": int(ok.loc[ia, "fiber_turns"]),
                "best_angle_deg": float(ok.loc[ia, "angle_deg"]),
                "angle_at_240_deg": float(row240["angle_deg"].iloc[0]) if len(row240) else None,
                "force_max_N": float(fmax),
                "force_99pct_from_turns": n99,
                "force_at_240_N": float(row240["force_straight_N"].iloc[0]) if len(row240) else None,
                "min_turns_in_model": int(ok["fiber_turns"].min()),
            }
        )
    return out


def turns_figure(df, path):
    """The paper's Fig. 4 axes: bending angle and blocked force vs turns (one line per pressure)."""
    from hea_core import plotting

    fig, (ax1, ax2) = plotting.new_figure(1, 2, size=(9.0, 4.2), layout="constrained")
    colour = {p: f"C{i}" for i, p in enumerate(sorted(df["pressure_kPa"].unique()))}  # one colour a pressure
    for (stiff, p), g in df.groupby(["winding_stiffening", "pressure_kPa"]):
        ok = g["status"].isin(["ok", "no-bending"])
        ls = "-" if stiff else "--"
        lab = f"{p:g} kPa, {'stiff skin' if stiff else 'loose turns'}"
        ax1.plot(g["fiber_turns"][ok], g["angle_deg"][ok], ls, color=colour[p], label=lab)
        ax2.plot(g["fiber_turns"][ok], g["force_straight_N"][ok], ls, color=colour[p], label=lab)
    for ax in (ax1, ax2):
        ax.axvline(240, color="0.5", lw=0.8)
        ax.set_xlabel("fiber turns N per 170 mm")
    ax1.set_ylabel("free bending angle (deg)")
    ax2.set_ylabel("blocked force, held straight (N)")
    ax1.set_yscale("log")
    ax2.set_yscale("log")
    for ax in (ax1, ax2):
        plotting.plain_log_ticks(ax)
    handles, labels = ax1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3)  # below the axes: no curve hidden
    fig.suptitle(f"{df['material'].iloc[0]}: effect of fiber turns (model; grey line: the paper's 240)")
    return plotting.save(fig, path)


def write_report(out_dir) -> Path:
    """Write ``design_report.html``, ``turns_effect.png``, ``units_question.csv``, ``turns_effect.csv``."""
    from hea_core.atomic import write_table, write_text
    from hea_core.html import Page

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    uq = units_question()
    write_table(uq, out / "units_question.csv")
    te = turns_effect()
    write_table(te, out / "turns_effect.csv")
    turns_figure(te, out / "turns_effect.png")
    page = Page("Actuator design: the pressure-unit question and the effect of fiber turns")
    page.p(
        "Model output (not measurements): free bending by moment balance, Shore-A neo-Hookean materials, "
        "240 turns, the paper's tube. 'stiff skin' applies the Halpin-Tsai winding-stiffening assumption; "
        "'loose turns' does not."
    )
    page.table(uq, caption="Bending and blocked force at 5 kPa and 500 kPa")
    page.image_file(out / "turns_effect.png", caption="Bending and force vs turns (PDMS)")
    import pandas as pd

    page.table(pd.DataFrame(turns_summary(te)), caption="Where the optimum over turns falls")
    path = out / "design_report.html"
    write_text(path, page.html())
    return path
