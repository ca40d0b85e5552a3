"""The pipeline's report: ``out/index.html`` built only from what the run left in ``out/``.

Each stage saved ``out/<stage>/section.json`` (paragraphs, notes, CSV tables, image files); this module
inlines them into one self-contained page (no network: images are base64, tables are HTML) together with
the headline figures of ``out/summary.json`` and the run's parameters and software versions.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import pandas as pd

from hea.config import STAGES
from hea_core.html import Page, inline, table_html

STAGE_TITLES = {
    "bench": "1. Bench data: ingest and actuator-model fits",
    "materials": "2. Material comparison",
    "design": "3. Design sweep over fiber turns and the chosen design",
    "control": "4. Digital hydraulic drive: the paper's experiments in simulation",
    "loop": "5. Closed loop with vision in the loop",
}


#: (stage, key path in summary.json, label); the report and the README show these, summary.json has all
HEADLINES: tuple[tuple[str, str, str], ...] = (
    ("bench", "actuator_tests", "actuator tests in the store"),
    ("bench", "material_tests", "real tensile tests in the store"),
    ("bench", "synthetic_reference_data", "actuator data are the synthetic reference set"),
    ("design", "chosen_material", "chosen design: material"),
    ("design", "chosen_turns", "chosen design: fiber turns"),
    ("design", "angle_at_operating_deg", "bending at the operating pressure (deg)"),
    ("design", "blocked_force_at_operating_N", "blocked force at the operating pressure (N)"),
    ("design", "compliance_Pa_per_m3", "model compliance C_A (Pa/m^3; paper 3.3e11)"),
    ("design", "compliance_mesh_bias_pct", "C_A too stiff by (%): the calibration mesh's volume, mesh-converged FEM"),
    ("design", "fem_check_max_abs_err_angle_pct", "chosen design against the FEM: largest angle error (%)"),
    ("design", "fem_check_max_abs_err_volume_pct", "chosen design against the FEM: largest volume error (%)"),
    ("control", "chirp.rms_error_kPa", "chirp, open-loop pressure RMS error (kPa)"),
    ("control", "chirp.max_error_kPa", "chirp, largest pressure error (kPa)"),
    ("control", "chirp.min_command_ms", "shortest valve command (ms; limit 5)"),
    ("control", "chirp.realtime_factor", "simulation speed (x real time)"),
    ("control", "chirp-mismatch.rms_error_before_kPa", "Kv +8 %/+58 %: RMS error, presumed Kv (kPa)"),
    ("control", "chirp-mismatch.rms_error_after_kPa", "Kv +8 %/+58 %: RMS error, identified Kv (kPa)"),
    ("control", "chirp-mismatch.identified_factor_hp", "identified Kv_HP factor"),
    ("control", "chirp-mismatch.identified_factor_lp", "identified Kv_LP factor"),
    ("control", "position.final_error_mm", "switching control, 15-22 % modulation: final errors (mm)"),
    ("control", "position_low_duty.final_error_mm", "switching control, 4 % modulation: final errors (mm)"),
    ("control", "position.paper_final_error_mm", "paper's final errors (mm)"),
    ("control", "loaded.final_error_mm", "10 g payload: final errors (mm)"),
    ("control", "hysteresis.path_offset_range_mm", "hysteresis: tip spread at equal pressure (mm)"),
    ("control", "cascade.final_error_mm", "PI cascade, vision feedback: final errors (mm)"),
    ("control", "fusion.fused_rms_error_mm", "Kalman fusion: estimate RMS error (mm)"),
    ("control", "fusion.vision_rms_error_mm", "delayed vision alone: estimate RMS error (mm)"),
    ("loop", "final_error_ideal_mm", "closed loop, ideal sensor: final errors (mm)"),
    ("loop", "final_error_vision_mm", "closed loop, vision in the loop: final errors (mm)"),
    ("loop", "pulse_tip_step_mm", "tip step of one 5 ms valve pulse at the targets (mm)"),
    ("loop", "vision_tip_y_error_rms_mm", "vision's own tip error on delivered frames, RMS (mm)"),
    ("loop", "vision_frames_flagged", "frames withheld by the measurement's own flags"),
    ("loop", "fused_rms_error_vision_mm", "fused estimate RMS error with vision in the loop (mm)"),
)


def _get(d: dict, path: str):
    for part in path.split("."):
        if not isinstance(d, dict) or part not in d:
            return None
        d = d[part]
    return d


def format_value(v) -> str:
    """A headline value as text: floats to 4 significant digits, lists joined."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(format_value(x) for x in v)
    return str(v)


def kv_factor_reference(mismatch: dict, side: str) -> str:
    """What an identified Kv factor (``side`` "hp" or "lp") is to be compared with, for its label.

    The injected factor is its reference only when the identifier used the plant's own p(V) (the paper's
    linear actuator, or ``identifier_model="true"``); with a design's nonlinear p(V) unknown to the
    identifier the factor is an effective one of the controller's linear model, which has no true value
    (the bundled design gives x1.057 / x1.547 for the injected 1.08 / 1.58). A summary that does not say
    which (written before ``identifier_model_is_plant`` existed) gets no reference.
    """
    flag = mismatch.get("identifier_model_is_plant")
    injected = mismatch.get(f"true_factor_{side}")
    if flag is True and isinstance(injected, (int, float)):
        return f" (injected {injected:g}; identified on the plant's own p(V))"
    if flag is False:
        return " (effective, for the controller's linear p(V): no true value to compare)"
    return ""


def headline_rows(summary: dict) -> list[tuple[str, str, str]]:
    """(stage, label, value text) for each :data:`HEADLINES` entry present in the summary."""
    rows = []
    for stage, path, label in HEADLINES:
        v = _get(summary.get(stage, {}), path)
        if v is not None:
            if path.startswith("chirp-mismatch.identified_factor_"):
                mismatch = _get(summary.get(stage, {}), "chirp-mismatch") or {}
                label += kv_factor_reference(mismatch, path.rsplit("_", 1)[1])
            rows.append((stage, label, format_value(v)))
    return rows


def write_report(ctx) -> Path:
    """Assemble ``out/index.html`` from ``ctx.out``; returns its path."""
    out = Path(ctx.out)
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    stale = summary.get("stale") or {}
    page = Page("Hydraulic elastomer actuator: from bench to closed loop", meta={"generator": "hea pipeline"})
    page.p(
        "Generated by `hea pipeline`. Every figure and number below was produced by this run from the "
        "data named in each section. Data labelled synthetic was generated by the toolkit's own models "
        "(generator and seed named where it is used); the paper's figures carry no numbers.",
        cls="note",
    )
    running = summary.get("in_progress")
    if running:
        done = ", ".join(running.get("done", [])) or "none yet"
        page.p(
            f"RUN IN PROGRESS: `hea pipeline` (process {running.get('pid')}) started {running.get('started')} to run "
            f"{', '.join(running.get('stages', []))}; finished: {done}. Until it ends, this folder mixes its files "
            "with the previous run's. If that process is no longer running, the run was interrupted: run it again.",
            cls="stale",
        )
    if stale:
        page.p(
            "STALE SECTIONS: "
            + "; ".join(f"{STAGE_TITLES.get(s, s)}: {why}" for s, why in stale.items())
            + ". Their figures describe an earlier state of the stages they depend on.",
            cls="stale",
        )
    rows = headline_rows(summary)
    if rows:
        df = pd.DataFrame(
            [(f"{s} (stale)" if s in stale else s, label, v) for s, label, v in rows],
            columns=["stage", "figure", "value"],
        )
        page.h("Headline figures")
        page.table(df, caption="Every figure of this run is in summary.json; these are the headlines.")
    for stage in STAGES:
        sec_path = out / stage / "section.json"
        if not sec_path.exists():
            continue
        sec = json.loads(sec_path.read_text())
        page.h(sec.get("title") or STAGE_TITLES.get(stage, stage))
        if stage in stale:
            page.p(f"STALE: {stale[stage]}.", cls="stale")
        for note in sec.get("notes", []):
            page.p(note, cls="note")
        for para in sec.get("paragraphs", []):
            page.p(para)
        for t in sec.get("tables", []):
            csv = out / t["csv"]
            if csv.exists():
                page.table(pd.read_csv(csv), caption=t.get("caption"))
        for f in sec.get("figures", []):
            img = out / f["file"]
            if img.exists():
                page.image_file(img, caption=f.get("caption", ""))
        links = sec.get("links", [])
        if links:
            page.raw(
                "<ul>"
                + "".join(f'<li><a href="{html.escape(lk["href"])}">{inline(lk["text"])}</a></li>' for lk in links)
                + "</ul>"
            )
    run = summary.get("run", {})
    if run:
        page.h("Run parameters and software")
        records = summary.get("stages", {})
        if records:
            page.table(stage_table(records, run.get("stages_run", []), stale), caption="Stages in this folder")
        page.table(
            config_table(run.get("config", {})),
            caption="Configuration of this run (`hea pipeline --config`; every key in examples/pipeline.toml)",
        )
        sw = run.get("software", {})
        page.details(
            f"Software versions ({len(sw)} entries)",
            table_html(pd.DataFrame(sorted(sw.items()), columns=["software", "version"])),
        )
    return page.write(out / "index.html")


def config_table(cfg: dict) -> pd.DataFrame:
    """The run's configuration as rows ``[section].key | value | default?`` (lists inline, none spelt out)."""
    from hea.config import DEFAULTS

    rows = []
    for section, values in cfg.items():
        if not isinstance(values, dict):
            rows.append({"setting": section, "value": _config_value(values), "": ""})
            continue
        for key, v in values.items():
            d = DEFAULTS.get(section, {}).get(key, object())
            rows.append(
                {"setting": f"[{section}].{key}", "value": _config_value(v), "": "default" if v == d else "set"}
            )
    return pd.DataFrame(rows, columns=["setting", "value", ""])


def _config_value(v) -> str:
    if v is None:
        return "none (built-in default)"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_config_value(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def stage_table(records: dict, ran_now, stale: dict) -> pd.DataFrame:
    """One row per stage in the folder: when it ran, how long, and whether it is current."""
    rows = []
    for s in STAGES:
        r = records.get(s)
        if r is None:
            continue
        state = "stale" if s in stale else ("this run" if s in ran_now else "earlier run, current")
        rows.append({"stage": s, "state": state, "finished": r.get("finished", ""), "wall_s": r.get("wall_s")})
    return pd.DataFrame(rows, columns=["stage", "state", "finished", "wall_s"])
