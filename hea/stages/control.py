"""Stage 4: the drive simulation of the chosen design, the paper's experiments."""

from __future__ import annotations

from hea.context import Section
from hea.stages.design import design_file
from hea_core.atomic import write_table, write_text
from hea_core.output import dumps

#: the earlier stages whose files this stage reads (it reads design/design.json)
DEPENDS_ON: tuple[str, ...] = ("design",)

SCENARIO_CAPTIONS = {
    "chirp": "Model-based open-loop pressure control of a 150-250 kPa chirp 0 -> 1 Hz (no pressure feedback; "
    "paper Fig. 'Open-loop pressure control response', simulation)",
    "chirp-mismatch": "The controller presuming the valve paths' flow factors 8 % (HP) and 58 % (LP) below the "
    "plant's, before and after identifying them from a noisy logged response",
    "position": "Switching position control (100 ms, the chosen valve opened for 20 % of each period in one "
    "block) to two targets from the depressurised state",
    "loaded": "Position control with a 10 g tip payload beside the unloaded run",
    "hysteresis": "Tip position vs tube pressure over pressure staircases in different orders (paper Fig. "
    "'System Hysteresis')",
    "cascade": "PI position loop over the model-based pressure loop (no pressure sensor), vision feedback",
    "fusion": "Cascade on the Kalman-fused estimate: vision (30 fps, delayed) fused with the pressure model",
}


def _scalars(metrics: dict) -> dict:
    """The JSON-friendly headline part of a scenario's metrics (numbers, strings, short lists)."""
    out = {}
    for k, v in metrics.items():
        if isinstance(v, (bool, int, float, str)):
            out[k] = v
        elif isinstance(v, (list, tuple)) and len(v) <= 8 and all(isinstance(x, (int, float)) for x in v):
            out[k] = list(v)
        elif isinstance(v, dict) and len(v) <= 12 and all(isinstance(x, (int, float)) for x in v.values()):
            out[k] = dict(v)
    return out


def _position_statistics(ctx, sec, out, act, summary) -> None:
    from control.statistics.findings import MIN_REPEATS_FOR_FINDINGS, plot_findings, position_findings

    quick = bool(ctx.cfg.get("quick"))
    repeats = int(ctx.cfg["control"]["repeats"])
    ctx.progress(f"      control: position statistics ({repeats} runs per setting)")
    table, stats, sentences, runs = position_findings(act, repeats=repeats, duration_s=4.0 if quick else 8.0)
    # the targets' range is the one the runs used (the design's own limit may cut the default 100-250 kPa)
    lo, hi = next(iter(stats.values()))["target_pressure_range_kPa"] if stats else (float("nan"),) * 2
    ctx.add_figure(
        sec,
        plot_findings(runs, stats, out / "position_statistics.png"),
        f"Final position errors of {repeats} runs per setting (random targets in {lo:g}-{hi:g} kPa, camera noise "
        "seeds), settled runs and runs still switching, with each setting's dead band and the paper's errors",
    )
    ctx.add_table(sec, "control", "position_statistics", table, "Switching position control: statistics per setting")
    write_table(runs, out / "position_statistics_runs.csv")
    if repeats < MIN_REPEATS_FOR_FINDINGS:
        sentences = [
            f"{repeats} runs per setting: too few for findings (they need {MIN_REPEATS_FOR_FINDINGS})."
        ] + sentences
    sec.paragraphs.extend(sentences)
    summary["position_statistics"] = {k: _scalars(v) for k, v in stats.items()}
    summary["conclusions"] = sentences


def run(ctx) -> None:
    """The drive simulation of the chosen design: the paper's experiments."""
    from control.formats.designfile import load_actuator
    from control.scenarios.run import run_scenario

    c = ctx.cfg["control"]
    out = ctx.stage_dir("control")
    dfile = design_file(ctx)
    sec = Section("4. Digital hydraulic drive: the paper's experiments in simulation")
    sec.paragraphs.append(
        f"Design: {dfile.relative_to(ctx.out) if dfile.is_relative_to(ctx.out) else dfile.name}"
        " (its nonlinear p(V) and tip map). Water supply from a diaphragm pump on a 12 V motor, "
        "pressure switch at about 600 kPa, accumulator, 0.7 mm on/off valves (Cd 0.65) with delay, movement "
        "and sticking times; controller period 5 ms, error tolerance 10 kPa. Pressure sensors (for the "
        "identification only): 2 kPa RMS noise, 12-bit quantisation (assumed)."
    )
    summary = {}
    # position also runs at 4 % modulation and the statistics over every setting
    n_runs = len(c["scenarios"]) + 2 * ("position" in c["scenarios"])
    bar = ctx.bar(n_runs, "control", unit="scenario")
    for name in c["scenarios"]:
        ctx.progress(f"      control: {name}")
        bar.set_description(f"control: {name}", refresh=False)
        kw = {"duration_s": c["duration_s"]} if name in ("chirp", "chirp-mismatch") else {}
        if ctx.cfg.get("quick") and name not in ("chirp", "chirp-mismatch"):
            kw["duration_s"] = 4.0
        res = run_scenario(name, design=dfile, **kw)
        png = res.plot(out / f"{name}.png")
        ctx.add_figure(sec, png, SCENARIO_CAPTIONS.get(name, name))
        write_table(res.log, out / f"{name}_log.parquet")
        write_text(out / f"{name}_log.provenance.json", dumps(res.provenance) + "\n")
        for tname, table in res.tables.items():
            if tname == "errors":
                ctx.add_table(
                    sec,
                    "control",
                    f"{name}_errors",
                    table,
                    f"{name}: final position errors of two runs (paper Table: 0.30 mm and 0.36 mm)",
                )
        summary[name] = _scalars(res.metrics)
        summary[name]["actuator"] = dfile.name
        bar.update()
        if name == "chirp-mismatch":
            m = res.metrics
            sec.paragraphs.append(
                f"Flow-factor mismatch made physical: the plant's seats discharge at Cd {m['plant_cd_lp']:.2f}; the "
                f"paper's +8 % / +58 % correction lives in the controller's model of the whole valve path (valve, "
                f"fittings, hose), which presumed Cd-equivalents of {m['presumed_cd_equivalent_hp']:.2f} (HP) and "
                f"{m['presumed_cd_equivalent_lp']:.2f} (LP). On the orifice itself it would need Cd "
                f"{m['cd_if_the_mismatch_were_the_orifice_lp']:.2f}, which no valve seat has (<= 0.8). Identified "
                f"from the noisy log with the controller's linear p(V) (the design's p(V) unknown to the "
                f"identifier) and the initial state unknown: HP x{m['identified_factor_hp']:.3f} "
                f"(95 % {m['identified_factor_hp_ci95'][0]:.3f}-{m['identified_factor_hp_ci95'][1]:.3f}), LP "
                f"x{m['identified_factor_lp']:.3f} ({m['identified_factor_lp_ci95'][0]:.3f}-"
                f"{m['identified_factor_lp_ci95'][1]:.3f}); effective factors of the linear model, which is what "
                f"the controller uses. Chirp RMS error {m['rms_error_before_kPa']:.1f} kPa before, "
                f"{m['rms_error_after_kPa']:.1f} kPa after."
            )
        if name == "position":
            # the two-run table beside one 5 ms pulse per period, then the statistics that findings need
            bar.set_description("control: position at 4 % modulation", refresh=False)
            low = run_scenario("position", design=dfile, duty=0.05, **kw)
            ctx.add_table(
                sec,
                "control",
                "position_low_duty_errors",
                low.tables["errors"],
                "position with one 5 ms pulse per period (4 % of capacity): final errors of two runs",
            )
            summary["position_low_duty"] = {**_scalars(low.metrics), "actuator": dfile.name}
            bar.update()
            bar.set_description("control: position statistics", refresh=False)
            _position_statistics(ctx, sec, out, load_actuator(dfile), summary)
            bar.update()
    bar.close()
    ctx.summary["control"] = summary
    ctx.save_section("control", sec)
