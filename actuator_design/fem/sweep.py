"""FEM sweeps (turns x material x pressure ramp) in this process or on Dask distributed, cached on disk.

One *task* is one FEM ramp: a design (material, turns, geometry), a material model, a mesh preset, the
output pressures and whether the blocked force is computed. :func:`task_key` hashes exactly these inputs
plus the felupe version and :data:`FEM_VERSION` (bumped when the model changes); the result document
(:meth:`~actuator_design.fem.simulate.FemResult.to_dict`) is stored as ``<key>.json`` in the cache folder,
so a repeated task costs one file read. Executors: ``"serial"``, ``"dask"`` (a ``distributed.LocalCluster``
on this machine, one thread per worker, started and closed here) or a scheduler address
``tcp://host:port`` for a real cluster. Each task is a pure function of plain values, so every executor
gives the same documents (tested on a tiny mesh).

Progress: a tqdm bar on stderr (``progress=False`` silences it; the CLI does with ``--json``).
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

from actuator_design.fem import require_felupe
from elastomers.hyperelastic import model_from_dict
from hea_core.errors import InputError, ModelError

#: version of the FEM model and its outputs; part of every cache key
FEM_VERSION = "hea-fem/4"
#: earlier versions whose free ramps and straight point stop this version reproduces unchanged (the bundled
#: tables of ``data/design`` name the version that made them; ``tests/actuator_design/test_fem_tables.py``
#: re-runs one of their points): hea-fem/3 changed only the stop at a contact angle (free ramp to the
#: contact, then the stop switched on in that converged state), which no bundled table holds; hea-fem/4
#: only the load stepping (felupe's Job and cut-back, :mod:`.stepping`): the same equilibria within the
#: Newton tolerance (angles to 7e-5 relative, perf/RESULTS.md)
REPRODUCES = ("hea-fem/3", "hea-fem/2")


#: most load steps (designs x pressures) of one FEM sweep: 100 designs of 200 pressures
MAX_STEPS = 20_000


def check_sweep_size(designs, n_pressures: int, mesh, element, executor, options: str) -> None:
    """Refuse a FEM sweep of more than :data:`MAX_STEPS` load steps (with the time they would take), or whose
    meshes this machine cannot hold as many at once as the executor runs (a LocalCluster: one a core; this
    process: one; a scheduler's workers are its own), before any task is made; messages name ``options``."""
    from actuator_design.fem.mesh import check_fem_size, fem_seconds
    from hea_core.sizes import format_seconds

    n_steps = len(designs) * n_pressures
    if n_steps > MAX_STEPS:
        took = format_seconds(fem_seconds(designs[0], mesh, element, n_steps))
        raise InputError(
            f"{options}: {len(designs)} designs x {n_pressures} pressures is {n_steps} FEM load steps; at most "
            f"{MAX_STEPS} (they would take about {took} on the {mesh} mesh)"
        )
    at_once = min(len(designs), os.cpu_count() or 1) if executor == "dask" else 1
    for d in designs:
        check_fem_size(d, mesh, element, 0, f"--mesh {mesh} --element {element} (a {d.length_m * 1e3:g} mm tube)",
                       runs_at_once=at_once)  # fmt: skip


def default_cache_dir() -> Path:
    """``$HEA_FEM_CACHE`` or ``~/.cache/hea-toolkit/fem``."""
    env = os.environ.get("HEA_FEM_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "hea-toolkit" / "fem"


def make_task(design, pressures_Pa, mesh="default", blocked_force=False, model=None, element="linear") -> dict:
    """A task (plain values) for ``design`` (its model: ``model`` or ``design.model()``). ``element``
    ``"quadratic"`` (20-node hexahedra) enters the task, and so its key, only when it is not the default
    linear one, so the keys of linear tasks are those cached before the option existed; likewise a uniform
    tube's one segment stays out of its design (segmented designs carry their ``segments``)."""
    m = design.model() if model is None else model
    task = {
        "design": {k: v for k, v in design.to_dict().items() if k != "segments" or not design.uniform},
        "material_model": {k: v for k, v in m.to_dict().items() if k in ("model", "params", "convention")},
        "mesh": mesh if isinstance(mesh, str) else list(mesh),
        "pressures_Pa": [float(p) for p in pressures_Pa],
        # True (tip held straight), False, or a contact angle (rad): see actuator_design.fem.simulate
        "blocked_force": blocked_force if isinstance(blocked_force, bool) else float(blocked_force),
    }
    if element != "linear":
        task["element"] = str(element)
    return task


def task_key(task: dict) -> str:
    felupe = require_felupe()
    blob = json.dumps({"task": task, "felupe": felupe.__version__, "version": FEM_VERSION}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


def run_task(task: dict, cache_dir=None) -> dict:
    """Run (or read from the cache) one task; returns the result document. Never raises for a ramp that
    stops early: the document says ``complete: false`` and where it stopped."""
    from actuator_design.fem.simulate import simulate
    from actuator_design.geometry import design_from_dict
    from hea_core.atomic import write_text
    from hea_core.output import dumps

    key = task_key(task)
    path = None
    if cache_dir is not None:
        path = Path(cache_dir) / f"{key}.json"
        doc = read_cached(path, key)
        if doc is not None:
            return doc
    model = model_from_dict(task["material_model"])
    design = design_from_dict(task["design"], material_model=model)
    mesh = task["mesh"] if isinstance(task["mesh"], str) else tuple(task["mesh"])
    res = simulate(
        design,
        task["pressures_Pa"],
        mesh=mesh,
        blocked_force=task["blocked_force"],
        partial=True,
        element=task.get("element", "linear"),
    )
    doc = res.to_dict()
    doc["task_key"] = key
    doc["task"] = task
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text(path, dumps(doc) + "\n")
    return doc


def read_cached(path: Path, key: str) -> dict | None:
    """The cached document at ``path``, or None when there is none or it is damaged (truncated, not JSON,
    another task's, an older layout): a damaged entry is removed and its task computed again, never
    allowed to break every later sweep of that design."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        doc = None
    if isinstance(doc, dict) and doc.get("task_key") == key and isinstance(doc.get("task"), dict):
        return doc
    try:
        path.unlink()
    except OSError:  # a read-only cache: computed again each time, still correct
        pass
    return None


def run(tasks, executor="serial", cache_dir=None, progress=True, n_workers=None) -> list[dict]:
    """Documents of ``tasks`` in order (cached ones read, the rest computed by ``executor``)."""
    from tqdm import tqdm

    cache = None if cache_dir is False else Path(cache_dir or default_cache_dir())
    out = [None] * len(tasks)
    todo = []
    for i, t in enumerate(tasks):
        doc = None if cache is None else read_cached(cache / f"{task_key(t)}.json", task_key(t))
        if doc is not None:
            out[i] = doc
        else:
            todo.append(i)
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc="fem", file=sys.stderr, disable=not progress)
    try:
        if executor == "serial" or not todo:
            for i in todo:
                out[i] = run_task(tasks[i], cache)
                bar.update(1)
        else:
            for i, doc in _run_dask([tasks[i] for i in todo], executor, cache, n_workers):
                out[todo[i]] = doc
                bar.update(1)
    finally:
        bar.close()
    return out


def _run_dask(tasks, executor, cache, n_workers):
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - dask is an optional extra
        raise InputError(
            "the dask executor needs dask[distributed] (pip install 'hea-toolkit[dask]')", column="scheduler"
        ) from exc
    cluster = None
    if executor == "dask":
        cluster = LocalCluster(
            n_workers=n_workers or min(len(tasks), os.cpu_count() or 1),
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    elif isinstance(executor, str) and executor.startswith(("tcp://", "tls://", "inproc://", "ws://")):
        try:
            client = Client(executor, timeout="10s")
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler {executor}: {exc}", column="scheduler") from exc
    else:
        raise InputError(
            f"unknown executor {executor!r}; expected serial, dask or a scheduler address tcp://host:port",
            column="scheduler",
        )
    try:
        futs = client.map(run_task, tasks, [str(cache) if cache else None] * len(tasks), pure=False)
        index = {f.key: i for i, f in enumerate(futs)}
        for f in as_completed(futs):
            try:
                yield index[f.key], f.result()
            except Exception as exc:  # a worker's error loses its type: name the task
                raise ModelError(f"FEM task {index[f.key]} failed on the cluster: {exc}") from None
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
