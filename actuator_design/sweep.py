"""Design sweeps: vectorised evaluation over turns, material, wall, bore, length and pressure; constraints,
objectives, the Pareto front and the rule that picks a design.

One *task* is one (material, r_in, wall thickness, length) group: every turns x pressure point of it is
solved by a single call of :func:`actuator_design.bending.solve`. Tasks run through an executor: in this
process (``"serial"``), local processes (``"processes"``, the default) or a Dask distributed cluster
(a scheduler address ``tcp://host:port``, or a ``distributed.Client``). Each task is a pure function of
plain values, so every executor returns identical rows (tested).

Constraints (per design, over the swept pressures up to the supply limit):
    ``supply``: pressures above the 600 kPa supply (Kelageri et al., Section II-B) are not evaluated;
    ``in_model``: status ok (no overstretch, no ballooning beyond the shell model) at every pressure;
    ``winding_fits``: N d_f <= L (one layer of turns);
    ``payload``: lateral-torsional buckling payload >= ``payload_kg`` (default the paper's 30 g).
Objectives at the operating pressure (default 200 kPa, mid of the paper's 150-250 kPa chirp): bending
angle (max), straight blocked force (max), fill volume dV (min: the valves fill a smaller volume faster,
t ~ dV / flow, so it stands for the speed of response; it equals p / C_A).

Rules (:func:`choose`): ``max-angle``: the feasible design with the largest angle at the operating
pressure (ties: larger force, then fewer turns); ``max-force``: the largest force (ties: larger angle);
``paper``: the paper's chosen design (PDMS, 240 turns, r_i 5 mm, wall 3 mm, L 170 mm), reported with
its feasibility and whether it is on the Pareto front. No rule is tuned to return the paper's design.
"""

from __future__ import annotations

import math

import numpy as np

from elastomers.library import get_material
from hea_core import paper
from hea_core.cliargs import number_list
from hea_core.errors import InputError
from hea_core.sizes import check_fits, format_bytes

SUPPLY_LIMIT_PA = paper.SUPPLY_MAX_PA
OPERATING_PRESSURE_PA = 200e3
PAYLOAD_KG = 0.030
RULES = ("max-angle", "max-force", "paper")
PAPER_DESIGN = {
    "material": paper.CHOSEN_MATERIAL,
    "fiber_turns": paper.CHOSEN_TURNS,
    "r_in_m": paper.R_IN_M,
    "wall_thickness_m": paper.R_OUT_M - paper.R_IN_M,
    "length_m": paper.LENGTH_M,
}

COLUMNS = [
    "material",
    "fiber_turns",
    "r_in_m",
    "r_out_m",
    "wall_thickness_m",
    "length_m",
    "winding_stiffening",
    "pressure_Pa",
    "angle_rad",
    "curvature_1_per_m",
    "blocked_force_N",
    "volume_m3",
    "hoop_stretch",
    "hoop_strain_mid",
    "status",
    "winding_fits",
    "buckling_payload_kg",
    "mu0_Pa",
    "fem_calibrated",
]


#: most points (designs x pressures) of one sweep: the default sweep has 5124, the perf benchmark's 80 200
MAX_POINTS = 20_000_000
#: bytes a sweep point holds at the peak, over the whole sweep: its row of :data:`COLUMNS` (17 values of 8
#: bytes: float64, int64, the object columns' pointers; two bools of 1) three times over: the tasks'
#: result arrays, their DataFrames, and the concatenated table (or its Arrow copy while it is written)
POINT_BYTES = 3 * ((len(COLUMNS) - 2) * 8 + 2)
#: bytes a point of the largest task holds while :func:`actuator_design.bending.solve` runs (the turns x
#: pressures grids and the solution's 10 fields of float64, with about as many temporaries)
SOLVE_POINT_BYTES = 24 * 8


def sweep_bytes(n_points: int, largest_task_points: int) -> float:
    """Peak memory (bytes) of a sweep of ``n_points``, whose largest task has ``largest_task_points``:
    ``n_points * POINT_BYTES + largest_task_points * SOLVE_POINT_BYTES`` (a process pool holds one task a
    worker, a few at once; tested against tracemalloc's peak of a small serial sweep)."""
    return float(n_points) * POINT_BYTES + float(largest_task_points) * SOLVE_POINT_BYTES


def check_sweep_size(n_groups: int, n_turns: int, n_pressures: int, options: str) -> None:
    """Refuse a sweep of more than :data:`MAX_POINTS` points, or one this machine cannot hold, before its task
    list is built; the message names ``options`` (as typed) and what the sweep would need."""
    n = float(n_groups) * n_turns * n_pressures
    need = sweep_bytes(n, float(n_turns) * n_pressures)
    what = f"a sweep of {n:.3g} points ({n_groups:g} groups x {n_turns} turns x {n_pressures} pressures)"
    if n > MAX_POINTS:
        raise InputError(
            f"{options}: {what}; at most {MAX_POINTS:.3g} points (it would need about {format_bytes(need)})"
        )
    check_fits(need, what, options)


def evaluate_task(task: dict) -> dict:
    """All turns x pressures of one (material, r_in, wall, length) group; returns columns as arrays.

    ``task`` keys: material, r_in_m, wall_thickness_m, length_m, turns (list), pressures_Pa (list),
    winding_stiffening (bool), fiber_diameter_m.
    """
    from actuator_design.bending import STATUS_NAMES, solve
    from actuator_design.elastica import buckling_payload_kg

    base = task_design(task)
    r_in, r_out = base.r_in_m, base.r_out_m
    model = base.model()
    turns = np.asarray(task["turns"], dtype=int)
    p = np.asarray(task["pressures_Pa"], dtype=float)
    N, P = np.meshgrid(turns, p, indexing="ij")
    sol = solve(base, P, N, model=model)
    l2 = sol.lam2
    dV = sol.volume_m3
    fits = N * base.fiber_diameter_m <= base.length_m
    # the buckling payload depends on turns only through the fiber's mass: one value per turns count
    buck = np.atleast_1d(buckling_payload_kg(base, model, fiber_turns=turns))
    n_pts = N.size

    def full(v):
        return np.full(n_pts, v)

    return {
        "material": np.full(n_pts, base.material, dtype=object),
        "fiber_turns": N.ravel(),
        "r_in_m": full(r_in),
        "r_out_m": full(r_out),
        "wall_thickness_m": full(r_out - r_in),
        "length_m": full(base.length_m),
        "winding_stiffening": full(base.winding_stiffening),
        "pressure_Pa": P.ravel(),
        "angle_rad": sol.angle_rad.ravel(),
        "curvature_1_per_m": sol.kappa_1_per_m.ravel(),
        "blocked_force_N": sol.blocked_force_straight_N.ravel(),
        "volume_m3": dV.ravel(),
        "hoop_stretch": l2.ravel(),
        "hoop_strain_mid": sol.hoop_strain_mid.ravel(),
        "status": np.array([STATUS_NAMES[k] for k in range(4)], dtype=object)[sol.status.ravel()],
        "winding_fits": fits.ravel(),
        "buckling_payload_kg": np.repeat(buck, p.size),
        "mu0_Pa": full(float(model.mu0)),
        "fem_calibrated": full(bool(sol.calibrated)),
    }


def task_design(task: dict):
    """The :class:`~actuator_design.geometry.Design` of a task's group, with no turns (the turns are swept)."""
    from actuator_design.geometry import Design

    r_in = float(task["r_in_m"])
    return Design(
        length_m=float(task["length_m"]),
        r_out_m=r_in + float(task["wall_thickness_m"]),
        r_in_m=r_in,
        fiber_turns=0,
        material=str(task["material"]),
        fiber_diameter_m=float(task["fiber_diameter_m"]),
        winding_stiffening=bool(task["winding_stiffening"]),
    )


def make_tasks(
    materials,
    turns,
    pressures_Pa,
    r_in_m=(0.005,),
    wall_thickness_m=(0.003,),
    length_m=(0.17,),
    winding_stiffening=False,
    fiber_diameter_m=None,
    options="materials x r_in x wall x length x turns x pressures",
):
    """The task list of a full-factorial sweep (pressures above the supply limit are refused); a size
    refusal names ``options``, the lists as the caller's user typed them."""
    from actuator_design.geometry import FIBER_DIAMETER_M

    if not materials:
        raise InputError("no materials given", column="materials")
    p = np.asarray(pressures_Pa, dtype=float)
    if p.size == 0 or np.any(~np.isfinite(p)) or np.any(p < 0):
        raise InputError("pressures must be finite and >= 0 Pa", column="pressure")
    if np.any(p > SUPPLY_LIMIT_PA):
        raise InputError(f"pressure {p.max():g} Pa above the {SUPPLY_LIMIT_PA:g} Pa supply limit", column="pressure")
    t = np.asarray(turns)
    if t.size == 0 or np.any(t < 0) or np.any(t != np.round(t)):
        raise InputError("turns must be integers >= 0", column="turns")
    from actuator_design.bending import layer_compliance

    fd = FIBER_DIAMETER_M if fiber_diameter_m is None else float(fiber_diameter_m)
    check_sweep_size(
        len(materials) * len(r_in_m) * len(wall_thickness_m) * len(length_m),
        t.size,
        p.size,
        options,
    )
    tasks = []
    for m in materials:
        for ri in r_in_m:
            for w in wall_thickness_m:
                for L in length_m:
                    task = {
                        "material": str(m),
                        "r_in_m": float(ri),
                        "wall_thickness_m": float(w),
                        "length_m": float(L),
                        "turns": [int(x) for x in t],
                        "pressures_Pa": p.tolist(),
                        "winding_stiffening": bool(winding_stiffening),
                        "fiber_diameter_m": fd,
                    }
                    # validate here, in the caller's process: a bad group fails before any work with a
                    # project error naming the parameter (exceptions raised in workers lose their type)
                    # the model's range (a yarn that limits strain: bending.DELTA_MAX) and the winding's
                    # (geometry.max_turns) before any work
                    probe = task_design(task)
                    layer_compliance(probe)
                    probe.replace(fiber_turns=int(t.max()))
                    tasks.append(task)
    return tasks


def tasks_from_options(
    materials, turns, pressure_kPa, r_in_mm="5", wall_mm="3", length_mm="170", winding_stiffening=False
) -> list:
    """:func:`make_tasks` from the options of ``hea design sweep`` as typed (the app's Design page takes the
    same): ``materials`` a comma list (or a list of names), the others ``a,b,c`` or ``start:stop:step`` in
    the unit their name carries. Errors name the option and its unit (``--pressure-kPa``); an unknown
    material fails here, before any work.
    """
    names = materials.split(",") if isinstance(materials, str) else materials
    names = [m.strip() for m in names if m.strip()]
    for m in names:
        get_material(m)

    def mm(text, flag):
        return [x * 1e-3 for x in number_list(text, flag, "mm", above=0.0, maximum=2000.0)]

    n = number_list(turns, "--turns", None, minimum=0, maximum=20000, integer=True)
    p = np.asarray(number_list(pressure_kPa, "--pressure-kPa", "kPa", minimum=0.0)) * 1e3  # <= supply: make_tasks
    r_in, wall, length = mm(r_in_mm, "--r-in-mm"), mm(wall_mm, "--wall-mm"), mm(length_mm, "--length-mm")
    return make_tasks(
        names,
        n,
        p,
        r_in_m=r_in,
        wall_thickness_m=wall,
        length_m=length,
        winding_stiffening=bool(winding_stiffening),
        options="--materials x --r-in-mm x --wall-mm x --length-mm x --turns x --pressure-kPa",
    )


def run(tasks, executor="processes", workers=None, progress=None):
    """Evaluate ``tasks``; returns a DataFrame with :data:`COLUMNS`, rows in task order.

    ``executor``: ``"serial"``, ``"processes"`` (local ``ProcessPoolExecutor``), a Dask scheduler address
    (``"tcp://..."``) or a ``distributed.Client``. ``progress``: a bar with ``update(n)`` advanced once per
    finished task (default: a tqdm bar on stderr when it is a terminal, :mod:`hea_core.progress`);
    ``False`` for none.
    """
    import pandas as pd

    from hea_core.progress import bar as progress_bar

    own = progress is None or progress is False
    bar = (
        progress_bar(len(tasks), "sweep", unit="task", enabled=None if progress is None else False) if own else progress
    )
    try:
        results = _evaluate(tasks, executor, workers, bar)
    finally:
        if own:
            bar.close()
    frames = [pd.DataFrame(r, columns=COLUMNS) for r in results]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COLUMNS)


def _evaluate(tasks, executor, workers, bar) -> list:
    results = [None] * len(tasks)
    if executor == "serial" or (executor == "processes" and len(tasks) == 1):
        for i, t in enumerate(tasks):
            results[i] = evaluate_task(t)
            bar.update(1)
    elif executor == "processes":
        import os
        from concurrent.futures import ProcessPoolExecutor, as_completed

        n = workers or min(len(tasks), os.cpu_count() or 1)
        with ProcessPoolExecutor(max_workers=n) as pool:
            futs = {pool.submit(evaluate_task, t): i for i, t in enumerate(tasks)}
            for f in as_completed(futs):
                results[futs[f]] = f.result()
                bar.update(1)
    else:
        results = _run_dask(tasks, executor, bar)
    return results


def _run_dask(tasks, executor, bar):
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - dask is an optional extra
        raise InputError(
            "a Dask scheduler was given but dask[distributed] is not installed (pip install 'hea-toolkit[dask]')",
            column="scheduler",
        ) from exc
    own = False
    if isinstance(executor, str):
        if not executor.startswith(("tcp://", "tls://", "inproc://", "ws://")):
            raise InputError(
                f"unknown executor {executor!r}; expected serial, processes or a scheduler address tcp://host:port",
                column="scheduler",
            )
        try:
            client = Client(executor, timeout="10s")
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler {executor}: {exc}", column="scheduler") from exc
        own = True
    else:
        client = executor
    try:
        futs = client.map(evaluate_task, tasks, pure=False)
        index = {f.key: i for i, f in enumerate(futs)}
        results = [None] * len(tasks)
        for f in as_completed(futs):
            results[index[f.key]] = f.result()
            bar.update(1)
        return results
    finally:
        if own:
            client.close()


# --- per-design summary, Pareto front and the choice ----------------------------------------------------
DESIGN_KEYS = ["material", "fiber_turns", "r_in_m", "r_out_m", "wall_thickness_m", "length_m", "winding_stiffening"]


def summarise(df, operating_pressure_Pa=OPERATING_PRESSURE_PA, payload_kg=PAYLOAD_KG):
    """One row per design: objectives at the operating pressure (interpolated in pressure), constraints.

    Columns added: ``angle_op_rad``, ``force_op_N``, ``volume_op_m3``, ``compliance_op_Pa_per_m3``,
    ``in_model``, ``feasible``, ``pareto``.
    """
    import pandas as pd

    p_op = float(operating_pressure_Pa)
    rows = []
    for key, g in df.groupby(DESIGN_KEYS, sort=False):
        g = g.sort_values("pressure_Pa")
        p = g["pressure_Pa"].to_numpy()
        if not (p.min() <= p_op <= p.max()):
            raise InputError(
                f"operating pressure {p_op:g} Pa outside the swept pressures {p.min():g}..{p.max():g} Pa",
                column="operating_pressure",
            )
        ok = (g["status"].to_numpy() == "ok") | (g["status"].to_numpy() == "no-bending")
        row = dict(zip(DESIGN_KEYS, key))
        row["in_model"] = bool(ok.all())
        below = p <= p_op
        row["in_model_to_op"] = bool(ok[below].all())
        ang = np.interp(p_op, p, g["angle_rad"].to_numpy())
        vol = np.interp(p_op, p, g["volume_m3"].to_numpy())
        row["angle_op_rad"] = float(ang)
        row["force_op_N"] = float(np.interp(p_op, p, g["blocked_force_N"].to_numpy()))
        row["volume_op_m3"] = float(vol)
        row["compliance_op_Pa_per_m3"] = float(p_op / vol) if vol > 0 else float("inf")
        row["winding_fits"] = bool(g["winding_fits"].iloc[0])
        row["buckling_payload_kg"] = float(g["buckling_payload_kg"].iloc[0])
        row["max_pressure_Pa"] = float(p.max())
        rows.append(row)
    s = pd.DataFrame(rows)
    s["payload_ok"] = s["buckling_payload_kg"] >= payload_kg
    s["feasible"] = s["in_model"] & s["winding_fits"] & s["payload_ok"] & s["in_model_to_op"]
    s["pareto"] = False
    feas = s.index[s["feasible"]]
    if len(feas):
        obj = np.column_stack([-s.loc[feas, "angle_op_rad"], -s.loc[feas, "force_op_N"], s.loc[feas, "volume_op_m3"]])
        s.loc[feas, "pareto"] = pareto_mask(obj)
    return s


def pareto_mask(obj) -> np.ndarray:
    """Non-dominated rows of ``obj`` (n, k), every objective minimised (a row dominated by another that is
    no worse in all objectives and better in one is off the front)."""
    obj = np.asarray(obj, dtype=float)
    n = obj.shape[0]
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        if not keep[i]:
            continue
        dominated = np.all(obj <= obj[i], axis=1) & np.any(obj < obj[i], axis=1)
        if dominated.any():
            keep[i] = False
    return keep


def choose(summary, rule="max-angle") -> dict:
    """Pick one design from :func:`summarise` output by ``rule``; returns the row as a dict plus ``rule``,
    ``rule_text`` and ``n_feasible``."""
    if rule not in RULES:
        raise InputError(f"unknown rule {rule!r}; expected one of {', '.join(RULES)}", column="rule")
    s = summary
    feas = s[s["feasible"]]
    if rule == "paper":
        m = np.ones(len(s), dtype=bool)
        for k, v in PAPER_DESIGN.items():
            col = s[k].to_numpy()
            m &= (col == v) if isinstance(v, str) else np.isclose(col.astype(float), v)
        if not m.any():
            raise InputError(
                "the sweep does not contain the paper's design (PDMS, 240 turns, r_i 5 mm, wall 3 mm, L 170 mm)",
                column="rule",
            )
        row = s[m].iloc[0]
        text = (
            "the paper's chosen design (Kelageri et al.: PDMS, 240 turns per 170 mm), evaluated by this model; "
            "feasible and pareto say whether the model agrees it is a good choice"
        )
    else:
        if feas.empty:
            raise InputError("no feasible design in the sweep (see in_model, winding_fits, payload_ok)", column="rule")
        if rule == "max-angle":
            order = feas.sort_values(["angle_op_rad", "force_op_N", "fiber_turns"], ascending=[False, False, True])
            text = "largest bending angle at the operating pressure among feasible designs (ties: force, fewer turns)"
        else:
            order = feas.sort_values(["force_op_N", "angle_op_rad", "fiber_turns"], ascending=[False, False, True])
            text = "largest blocked force at the operating pressure among feasible designs (ties: angle, fewer turns)"
        row = order.iloc[0]
    out = {k: (v.item() if hasattr(v, "item") else v) for k, v in row.to_dict().items()}
    out.update({"rule": rule, "rule_text": text, "n_feasible": int(len(feas)), "n_designs": int(len(s))})
    return out


def chosen(df, operating_pressure_Pa, payload_kg, rule, sweep_name) -> tuple:
    """Summarise the sweep table ``df`` (:func:`summarise`) and pick one design by ``rule`` (:func:`choose`).

    Returns ``(summary, choice)``; the choice also records where it came from: ``sweep`` (``sweep_name``,
    the table's file or the program that swept), ``operating_pressure_Pa`` and ``required_payload_kg``.
    ``hea design choose``, the app's Design page and the pipeline's design stage all choose through here.
    """
    summary = summarise(df, operating_pressure_Pa, payload_kg)
    choice = choose(summary, rule)
    choice.update(
        {
            "sweep": str(sweep_name),
            "operating_pressure_Pa": float(operating_pressure_Pa),
            "required_payload_kg": float(payload_kg),
        }
    )
    return summary, choice


def design_of(row):
    """The :class:`~actuator_design.geometry.Design` of one sweep row: a row of :func:`run`'s table, of
    :func:`summarise` or the dict of :func:`choose` (keys :data:`DESIGN_KEYS`).

    Every geometry field the sweep varies comes from the row (length, both radii, turns, material, the
    winding option); the fibre diameter and the cap, which the sweep does not vary, keep the defaults
    :func:`make_tasks` sweeps with.
    """
    from actuator_design.geometry import Design

    return Design(
        length_m=float(row["length_m"]),
        r_out_m=float(row["r_out_m"]),
        r_in_m=float(row["r_in_m"]),
        fiber_turns=int(row["fiber_turns"]),
        material=str(row["material"]),
        winding_stiffening=bool(row["winding_stiffening"]),
    )


def parse_range(text: str, name: str):
    """``"0:400:20"`` (inclusive stop) or ``"10,20,40"`` -> list of numbers."""
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3 or parts[2] <= 0:
                raise ValueError
            a, b, step = parts
            n = int(math.floor((b - a) / step + 1e-9)) + 1
            return [a + i * step for i in range(n)]
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"cannot read {text!r}; expected start:stop:step or a comma list", column=name) from None
