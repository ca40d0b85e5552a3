"""One inverse run from plain options to ``design.json`` and the answer document (the CLI's ``--json``).

:func:`run_request` reads the request (:mod:`.request`), runs :func:`.answer.design_inverse`, writes the
chosen design as ``design.json`` (:func:`actuator_design.designfile.write_design`, with the inverse choice
in ``choice``: the targets, the probabilities, the FEM check; the file feeds ``hea control simulate
--design`` like any other) and returns the answer with a few summary lines for a terminal.
"""

from __future__ import annotations

from actuator_design.designfile import write_design
from actuator_design.inverse.answer import design_inverse
from actuator_design.inverse.curves import curves
from actuator_design.inverse.request import request_from_options
from hea_core.errors import InputError

_SEARCH = {
    "pop_size": None,  # the search's default for the problem's kind (search.budget)
    "generations": None,
    "seed": 1,
    "samples": 64,
    "fem_check": 3,
    "fem_mesh": "coarse",
    "fem_rounds": 4,
}


def _int(opts, key, minimum):
    v = opts.get(key)
    v = _SEARCH[key] if v is None else v
    if v is None:
        return None  # the search's default for the problem's kind
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise InputError(f"--{key.replace('_', '-')} {v!r}: expected a whole number >= {minimum}")
    return v


def run_request(opts: dict, out, executor="dask", cache_dir=None, progress=None) -> dict:
    """Run the request ``opts`` (the CLI's option names) and write ``out`` (design.json)."""
    req = {k: v for k, v in opts.items() if k not in _SEARCH}
    req["targets_file"] = req.pop("targets", None)
    targets, space = request_from_options(**req)
    res = design_inverse(
        targets,
        space,
        pop_size=_int(opts, "pop_size", 4),
        n_gen=_int(opts, "generations", 1),
        seed=_int(opts, "seed", 0),
        n_samples=_int(opts, "samples", 0),
        n_fem=_int(opts, "fem_check", 0),
        fem_rounds=_int(opts, "fem_rounds", 0),
        fem_mesh=opts.get("fem_mesh") or "coarse",
        executor=executor,
        cache_dir=cache_dir,
        progress=progress,
    )
    doc = res.to_dict()
    ch = res.chosen
    top = max(targets.max_pressure_Pa or 0.0, max(targets.pressures_Pa()))
    design_doc = write_design(
        out,
        ch.design,
        operating_pressure_Pa=targets.operating_pressure_Pa,
        p_max_Pa=max(top, 600e3),
        n_pressures=31,  # 20 kPa steps: the tables control reads; the payload elastica costs per pressure
        choice=res.choice(),
        model=ch.option.model,
    )
    doc["chosen"]["curves"] = curves(ch.design, max(targets.pressures_Pa()), ch.option.model)
    doc["out"] = str(out)
    doc["pressure_limit"] = design_doc.get("pressure_limit")
    doc["summary"] = summary_lines(doc)
    return doc


def summary_lines(doc: dict) -> list[str]:
    """A few lines for a terminal: the chosen design, its checks, the verdict."""
    c = doc["chosen"]
    segs = ", ".join(f"{s['kind']} {s['length_mm']:.1f} mm / {s['fiber_turns']} turns" for s in c["segments"])
    lines = [
        f"chosen: {c['material']}, r_in {c['r_in_mm']:.1f} mm, wall {c['wall_mm']:.1f} mm, {segs}",
    ]
    fem_errors = (c["fem"] or {}).get("errors") or []
    for j, (lab, e) in enumerate(zip(doc["target_labels"], c["model"]["target_errors"])):
        fe = fem_errors[j] if j < len(fem_errors) else None
        lines.append(f"  {lab}: model {e:.2f} of tolerance" + ("" if fe is None else f", FEM {fe:.2f} of tolerance"))
    p = c["probabilities"]
    if p:
        lines.append(f"  probability of meeting every target: {p['all']:.2f} ({p['n_samples']} modulus samples)")
    s = c["strength"]
    lines.append(f"  largest wall strain {s['max_wall_strain_pct']:.0f} %: {s['verdict']}")
    if c["fem"]:
        me = c["fem"]["model_error"]
        if me.get("largest_angle_rel") is not None:
            lines.append(
                f"  model against the FEM ({c['fem']['mesh']} mesh): angle {100 * me['largest_angle_rel']:.2f} %"
            )
    lines.append(doc["verdict"])
    return lines
