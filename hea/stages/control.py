"""Stage 4: the drive simulation of the chosen design, the paper's experiments."""

from __future__ import annotations

from hea.context import Section
from hea.stages.design import design_file
from hea_core.atomic import write_table

SCENARIO_CAPTIONS = {
    "chirp": "Model-based open-loop pressure control of a 150-250 kPa chirp 0 -> 1 Hz (no pressure feedback; "
    "paper Fig. 'Open-loop pressure control response', simulation)",
    "chirp-mismatch": "The same with the plant's flow factors +8 % (HP) and +58 % (LP) above the controller's, "
    "before and after identifying them from the logged response",
    "position": "Switching position control (100 ms, valves modulated to 15-22 % of capacity) to two targets "
    "from the depressurised state",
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


def run(ctx) -> None:
    """The drive simulation of the chosen design: the paper's experiments."""
    from control.experiments import run_scenario

    c = ctx.cfg["control"]
    out = ctx.stage_dir("control")
    dfile = design_file(ctx)
    sec = Section("4. Digital hydraulic drive: the paper's experiments in simulation")
    sec.paragraphs.append(
        f"Design: {dfile.relative_to(ctx.out) if dfile.is_relative_to(ctx.out) else dfile.name}"
        " (its nonlinear p(V) and tip map). Water supply from a diaphragm pump on a 12 V motor, "
        "pressure switch at about 600 kPa, accumulator, 0.7 mm on/off valves with delay, movement "
        "and sticking times; controller period 5 ms, error tolerance 10 kPa."
    )
    summary = {}
    n_runs = len(c["scenarios"]) + ("position" in c["scenarios"])  # position also runs at 4 % modulation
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
        for tname, table in res.tables.items():
            if tname == "errors":
                ctx.add_table(
                    sec,
                    "control",
                    f"{name}_errors",
                    table,
                    f"{name}: final position errors (paper Table: 0.30 mm and 0.36 mm)",
                )
        summary[name] = _scalars(res.metrics)
        summary[name]["actuator"] = dfile.name
        bar.update()
        if name == "position":
            bar.set_description("control: position at 4 % modulation", refresh=False)
            # The paper's 15-22 % modulation moves the tip several mm per 100 ms period (see
            # tip_step_per_period_mm), far above its 0.3 mm errors; one 5 ms pulse per period (4 %) is the
            # setting under which the switching loop resolves sub-millimetre targets.
            low = run_scenario("position", design=dfile, duty=0.05, pwm_period_s=0.1, **kw)
            ctx.add_figure(
                sec,
                low.plot(out / "position_low_duty.png"),
                "Switching position control with one 5 ms pulse per 100 ms period (4 % of capacity)",
            )
            ctx.add_table(
                sec,
                "control",
                "position_low_duty_errors",
                low.tables["errors"],
                "position at 4 % valve capacity: final position errors (paper: 0.30 mm and 0.36 mm)",
            )
            summary["position_low_duty"] = {**_scalars(low.metrics), "actuator": dfile.name}
            bar.update()
            sec.paragraphs.append(
                "Switching position control at the paper's stated 15-22 % valve modulation moves the tip "
                + ", ".join(f"{v:.1f}" for v in res.metrics.get("tip_step_per_period_mm", []))
                + " mm per 100 ms controller period near the targets, so with a camera reading ~44 ms old it "
                "limit-cycles with final errors of "
                + ", ".join(f"{v:.2f}" for v in res.metrics["final_error_mm"])
                + " mm, not the paper's 0.30 and 0.36 mm. With one 5 ms pulse per period (4 %) the errors are "
                + ", ".join(f"{v:.2f}" for v in low.metrics["final_error_mm"])
                + " mm, close to the paper's: the paper's valves were likely modulated more than its text says, "
                "or its tube was softer than C_A = 3.3e11 Pa/m^3 implies."
            )
    bar.close()
    ctx.summary["control"] = summary
    ctx.save_section("control", sec)
