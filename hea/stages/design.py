"""Stage 3: sweep fiber turns x materials, choose the design by the stated rule, write design.json, and check
the chosen design against the FEM (coarse mesh, cached)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from actuator_design.calibration import volume_mesh_error
from actuator_design.kinematics import self_contact_pressure
from hea.context import Section
from hea_core import paper
from hea_core.atomic import write_table
from hea_core.paths import data_path

#: the earlier stages whose files this stage reads (it reads library materials (Shore A models) and [design])
DEPENDS_ON: tuple[str, ...] = ()


def design_file(ctx) -> Path:
    """The chosen design of this run if the design stage ran, else the bundled one."""
    p = ctx.out / "design" / "design.json"
    return p if p.exists() else data_path("design", "design.json")


def run(ctx) -> None:
    """Sweep fiber turns x materials, pick the chosen design by the stated rule, write design.json."""
    from actuator_design import sweep
    from actuator_design.designfile import write_design
    from actuator_design.report import write_report

    d = ctx.cfg["design"]
    out = ctx.stage_dir("design")
    t0, t1, dt = d["turns"]
    turns = list(range(t0, t1 + 1, dt))
    p_max = d["max_pressure_kPa"] * 1e3
    pressures = np.linspace(0.0, p_max, 31 if ctx.cfg.get("quick") else 61)
    tasks = sweep.make_tasks(d["materials"], turns, pressures)
    # one bar over the stage: a step per sweep task, then the summary, design.json and the design report
    bar = ctx.bar(len(tasks) + 3, "design: sweep", unit="step")
    df = sweep.run(tasks, executor="serial", progress=bar)
    write_table(df, out / "sweep.parquet")
    bar.set_description("design: objectives and payload per design", refresh=False)
    summ, choice = sweep.chosen(
        df, d["operating_pressure_kPa"] * 1e3, d["payload_g"] * 1e-3, d["rule"], sweep_name="sweep.parquet"
    )
    bar.update()
    bar.set_description("design: design.json tables", refresh=False)
    write_table(summ, out / "sweep_summary.csv")
    paper_row = sweep.choose(summ, rule="paper") if ("PDMS" in d["materials"] and 240 in turns) else None
    design = sweep.design_of(choice)
    write_design(
        out / "design.json",
        design,
        p_max_Pa=p_max,
        operating_pressure_Pa=d["operating_pressure_kPa"] * 1e3,
        choice=choice,
    )
    bar.update()
    bar.set_description("design: design report", refresh=False)
    report = write_report(out)
    bar.update()
    bar.close()
    sec = Section("3. Design sweep over fiber turns and the chosen design")
    sec.paragraphs.append(
        f"{len(summ)} designs ({', '.join(d['materials'])} x {len(turns)} turn counts "
        f"{t0}..{t1}) evaluated at {len(pressures)} pressures up to {p_max / 1e3:g} kPa. Rule: "
        f"{choice['rule_text']}. Chosen: {choice['material']} with {int(choice['fiber_turns'])} "
        f"turns ({np.degrees(choice['angle_op_rad']):.1f} deg and {choice['force_op_N']:.2f} N "
        f"at {d['operating_pressure_kPa']:g} kPa)."
    )
    if paper_row is not None:
        sec.paragraphs.append(
            f"The paper's design (PDMS, 240 turns) in this model: "
            f"{np.degrees(paper_row['angle_op_rad']):.1f} deg, {paper_row['force_op_N']:.2f} N; "
            f"feasible={paper_row['feasible']}, on the Pareto front={paper_row['pareto']}."
        )
    for name, caption in (("turns_effect.png", "Bending and blocked force vs fiber turns (the paper's Fig. 4 axes)"),):
        if (out / name).exists():
            ctx.add_figure(sec, out / name, caption)
    uq = out / "units_question.csv"
    if uq.exists():
        sec.tables.append(
            {
                "caption": "The pressure-unit question: bending and blocked force at 5 kPa and at 500 kPa",
                "csv": str(uq.relative_to(ctx.out)),
            }
        )
    sec.links.append({"text": "design report", "href": str(report.relative_to(ctx.out))})
    fem = None
    if d.get("fem_check", True):
        # [design].fem_mesh (the quick configuration: tiny, same code path, seconds not tens)
        fem = _fem_check(ctx, sec, design, out, d["operating_pressure_kPa"] * 1e3, d["fem_mesh"])
    doc = json.loads((out / "design.json").read_text())
    contact = self_contact_pressure(doc["tables"]["pressure_Pa"], doc["tables"]["angle_rad"])
    sec.paragraphs.append(
        "Self-contact: the chosen design's bend stays below a full turn up to "
        f"{doc['tables']['pressure_Pa'][-1] / 1e3:g} kPa."
        if contact is None
        else f"Self-contact: the chosen design bends a full turn (360 deg) at {contact / 1e3:.0f} kPa, where its "
        "tip meets its base; above it a real tube touches itself, and the model's (and the FEM's, which has no "
        "contact) angles and meshes pass the tube through itself: not physical."
    )
    # the FEM factors were taken on the coarse mesh, whose volume is a few % low: C_A inherits it (stated)
    e_volume = float(volume_mesh_error(d["operating_pressure_kPa"] * 1e3 / float(design.model().mu0)))
    ctx.summary["design"] = {
        "n_designs": int(len(summ)),
        "n_feasible": int(choice["n_feasible"]),
        "chosen_material": choice["material"],
        "chosen_turns": int(choice["fiber_turns"]),
        "angle_at_operating_deg": round(float(np.degrees(choice["angle_op_rad"])), 2),
        "blocked_force_at_operating_N": round(float(choice["force_op_N"]), 3),
        "compliance_Pa_per_m3": float(doc.get("compliance_Pa_per_m3", float("nan"))),
        "self_contact_from_kPa": None if contact is None else round(contact / 1e3, 1),
        "paper_compliance_Pa_per_m3": paper.C_A_PA_PER_M3,
        "compliance_mesh_bias_pct": round(100.0 * (1.0 / (1.0 + e_volume) - 1.0), 1),
        **(fem or {}),
    }
    ctx.save_section("design", sec)


def fem_check_table(design, p_op_Pa, mesh="coarse", cache_dir=None):
    """The chosen design's reduced-model angle and volume against the FEM at 4 pressures up to p_op."""
    import pandas as pd

    from actuator_design.bending import solve
    from actuator_design.fem import sweep as fem_sweep

    p = np.linspace(0.0, p_op_Pa, 5)
    doc = fem_sweep.run([fem_sweep.make_task(design, p, mesh)], "serial", cache_dir=cache_dir, progress=False)[0]
    pts = [pt for pt in doc["points"] if pt["pressure_kPa"] > 0]
    pf = np.array([pt["pressure_kPa"] * 1e3 for pt in pts])
    red = solve(design, pf)
    return pd.DataFrame(
        {
            "pressure_kPa": pf / 1e3,
            "fem_angle_deg": [pt["angle_deg"] for pt in pts],
            "model_angle_deg": np.degrees(red.angle_rad),
            "fem_volume_ml": [pt["volume_added_ml"] for pt in pts],
            "model_volume_ml": red.volume_m3 * 1e6,
        }
    ).assign(
        err_angle_pct=lambda t: 100 * (t.model_angle_deg / t.fem_angle_deg - 1),
        err_volume_pct=lambda t: 100 * (t.model_volume_ml / t.fem_volume_ml - 1),
    ), doc


def _fem_check(ctx, sec, design, out, p_op_Pa, mesh="coarse"):
    from actuator_design import fem
    from hea_core.errors import ModelError

    if not fem.available():
        sec.paragraphs.append(
            f"FEM check of the chosen design: not run (felupe, the optional {fem.EXTRA}, is not installed)."
        )
        return None
    try:
        tab, doc = fem_check_table(design, p_op_Pa, mesh)
    except ModelError as exc:  # pragma: no cover - the chosen designs converge
        sec.paragraphs.append(f"FEM check of the chosen design: not available ({exc}).")
        return None
    write_table(tab, out / "fem_check.csv")
    worst_a = float(np.max(np.abs(tab["err_angle_pct"])))
    worst_v = float(np.max(np.abs(tab["err_volume_pct"])))
    sec.paragraphs.append(
        f"FEM check of the chosen design (felupe, {mesh} mesh, {doc['mesh']['n_cells']} hexahedra, "
        f"{'complete' if doc['complete'] else 'stopped at ' + str(doc['stopped_at_kPa']) + ' kPa'}): "
        f"the design tables' angle is within {worst_a:.1f} % and volume within {worst_v:.1f} % of the FEM up to "
        f"{p_op_Pa / 1e3:g} kPa."
    )
    sec.tables.append(
        {
            "caption": "The chosen design: reduced model against the FEM (coarse mesh)",
            "csv": str((out / "fem_check.csv").relative_to(ctx.out)),
        }
    )
    return {"fem_check_max_abs_err_angle_pct": round(worst_a, 2), "fem_check_max_abs_err_volume_pct": round(worst_v, 2)}
