"""Batch (Monte-Carlo) mode: the model-based pressure controller against many plant variants at once.

Each variant draws its flow factors, actuator compliance and valve timings from independent log-normal
(factors) or normal (timings, clipped at 0) spreads around the nominal drive; a flow factor is capped at
the largest a real 0.7 mm seat can have (Cd 0.8, :data:`control.components.orifice.CD_MAX`). The
controller keeps its nominal model, so the spread of tracking error is the robustness of the open-loop
scheme to parameter error. All variants are drawn first (one seeded generator), then simulated by the
compiled kernel :func:`control.plant.loop.batch_mbc`:

* ``executor="serial"``: one call, one core;
* ``executor="local"``: a Dask ``LocalCluster`` on this machine (one worker process per core);
* ``executor="tcp://host:port"`` (or a ``distributed.Client``): an existing Dask cluster.

The variants are split into chunks of ``chunk`` rows, one task each; every variant is independent and
deterministic, so the distributed result equals the serial one exactly (tested). Each worker process
compiles the kernel once (see :mod:`control.warmup`).
"""

from __future__ import annotations

import os
import time
from dataclasses import replace

import numpy as np
import pandas as pd

from control.components.orifice import CD_MAX, kv_from_orifice
from control.controllers.mbc import MBCParams, chirp_reference
from control.models.actuator import paper_actuator
from control.plant import loop
from control.plant.drive import Drive, ticks_per
from control.plant.params import PARAMS, RHO_WATER, DriveParams, ValveTiming
from hea_core.errors import InputError, ParameterError
from hea_core.sizes import beyond_machine

TICK_S = 1e-3
#: most variants one batch accepts (the arrays stay below about 0.5 GB)
MAX_VARIANTS = 1_000_000


def draw_variants(n: int, seed: int = 0, kv_rel=0.1, c_a_rel=0.1, timing_rel=0.2, base: DriveParams | None = None):
    """``n`` plant variants: (list of DriveParams, array of C_A in Pa/m^3). Relative spreads are 1-sigma."""
    if not (isinstance(n, (int, np.integer)) and 1 <= n <= MAX_VARIANTS):
        raise ParameterError("n", n, f"an integer in [1, {MAX_VARIANTS}]")
    for name, v in (("kv_rel", kv_rel), ("c_a_rel", c_a_rel), ("timing_rel", timing_rel)):
        if not (np.isfinite(v) and 0 <= v < 1):
            raise ParameterError(name, v, "in [0, 1)")
    base = base or DriveParams()
    kv_max = kv_from_orifice(base.orifice_diameter_m, CD_MAX, RHO_WATER)
    rng = np.random.default_rng(seed)
    out = []
    c_a = paper_actuator().compliance_Pa_per_m3 * np.exp(rng.normal(0, c_a_rel, n))
    for _ in range(n):

        def tim(t: ValveTiming):
            f = np.clip(1 + rng.normal(0, timing_rel, 5), 0.0, None)
            return ValveTiming(*(t.as_array() * f).tolist())

        out.append(
            replace(
                base,
                kv_hp=min(kv_max, base.kv_hp * float(np.exp(rng.normal(0, kv_rel)))),
                kv_lp=min(kv_max, base.kv_lp * float(np.exp(rng.normal(0, kv_rel)))),
                valve_hp=tim(base.valve_hp),
                valve_lp=tim(base.valve_lp),
            )
        )
    return out, c_a


def _run_chunk(*args):
    """One task: the compiled batch over a chunk of variants (module level, so Dask can ship it); ``args``
    are :func:`control.plant.loop.batch_mbc`'s but ``skip`` (0: errors over every tick)."""
    return loop.batch_mbc(*args, 0)


def _client(executor, workers):
    """(client, cluster or None, owned) for a Dask executor."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask is an optional extra
        raise InputError(
            "a Dask executor was asked for but dask[distributed] is not installed (pip install 'hea-toolkit[dask]')",
            column="dask",
        ) from exc
    if not isinstance(executor, str):
        return executor, None, False
    if executor == "local":
        n = workers or min(2, os.cpu_count() or 1)
        beyond = beyond_machine(workers_bytes(n))
        if beyond:
            raise ParameterError(
                "workers", n, f"as many worker processes as this machine holds: {n} would need {beyond}"
            )
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
        return Client(cluster), cluster, True
    if not executor.startswith(("tcp://", "tls://", "inproc://", "ws://")):
        raise InputError(
            f"unknown executor {executor!r}; expected serial, local or a scheduler address tcp://host:port",
            column="dask",
        )
    try:
        return Client(executor, timeout="10s"), None, True
    except OSError as exc:
        raise InputError(f"cannot reach the Dask scheduler {executor}: {exc}", column="dask") from exc


#: bytes a variant holds: its drawn parameters as Python objects (the plant's dataclasses: valves, pump,
#: orifices, about 1 kB) and its packed rows (parameters, initial state, two table points: about 60 float64);
#: tracemalloc measured 1.5 kB a variant over 1000 (0.01 s chirps)
VARIANT_BYTES = 1024 + 60 * 8
#: simulated seconds a wall-clock second of the compiled batch covers in this process: perf/RESULTS.md
#: (control, item 3: 3798x real time, serial); an order of magnitude for refusals
REALTIME_FACTOR = 3798.0


#: resident memory of a LocalCluster worker process once it has run a chunk (Python with numpy, pandas,
#: numba, distributed and the compiled loop): 294 MiB measured (ru_maxrss, 2026-12-22), not tested (a worker
#: takes seconds to start)
WORKER_BYTES = 300 * 2**20


def workers_bytes(n: float) -> float:
    """Memory (bytes) of ``n`` LocalCluster worker processes: ``n * WORKER_BYTES``."""
    return float(n) * WORKER_BYTES


def batch_bytes(n: float) -> float:
    """Peak memory (bytes) of ``n`` variants besides the chirp reference: ``n * VARIANT_BYTES``."""
    return float(n) * VARIANT_BYTES


def batch_seconds(n: float, duration_s: float) -> float:
    """About how long (wall s) ``n`` variants of ``duration_s`` take in one process (time, not memory, is
    what limits a batch): ``n * duration_s / REALTIME_FACTOR``."""
    return float(n) * float(duration_s) / REALTIME_FACTOR


def monte_carlo(
    n: int = 1000,
    duration_s: float = 10.0,
    seed: int = 0,
    mbc: MBCParams | None = None,
    p0_Pa: float = 200e3,
    executor="serial",
    chunk: int | None = None,
    workers: int | None = None,
    **spreads,
) -> tuple[pd.DataFrame, dict]:
    """Run the paper's chirp for ``n`` variants; returns (per-variant DataFrame, summary dict).

    The DataFrame has the drawn parameters and ``rms_error_kPa``, ``max_error_kPa`` per variant; the
    summary has percentiles, ``sim_wall_s`` and ``realtime_factor`` (simulated s of all variants / wall s).
    ``executor``: "serial", "local", a scheduler address or a ``distributed.Client`` (module docstring).
    """
    if not (np.isfinite(duration_s) and 0 < duration_s <= 3600):
        raise ParameterError("duration_s", duration_s, "in (0, 3600] s per variant")
    beyond = beyond_machine(batch_bytes(n))
    if beyond:
        raise ParameterError("variants", n, f"as many variants as this machine holds: {n:g} would need {beyond}")
    variants, c_a = draw_variants(n, seed, **spreads)
    mbc = (mbc or MBCParams()).validate()
    nt = ticks_per(duration_s, TICK_S, "duration_s")
    ref = chirp_reference((np.arange(nt) + 1) * TICK_S, duration_s=duration_s)
    params_rows = np.empty((n, PARAMS.size))
    x0s = np.empty((n, loop.X_SIZE))
    table_volumes = np.empty((n, 2))
    table_pressures = np.empty((n, 2))
    for j, (v, c) in enumerate(zip(variants, c_a)):
        d = Drive(v, paper_actuator(C_A_Pa_per_m3=float(c)), p_A0=p0_Pa)
        params_rows[j] = d.packed_params
        x0s[j] = d.x
        table_volumes[j] = d.table_volume
        table_pressures[j] = d.table_pressure
    settings, model_volume, model_pressure, decim = mbc.arrays(TICK_S)
    mbc_state0 = mbc.initial_state(p0_Pa)
    spt = ticks_per(TICK_S, variants[0].dt_s, "dt_s")
    args = (settings, model_volume, model_pressure, mbc_state0, ref, spt, decim)
    # one variant over two ticks: compiles (or loads) the kernel before the clock starts
    first = (params_rows[:1], x0s[:1], table_volumes[:1], table_pressures[:1], *args[:4], ref[:2], spt, decim)
    if executor == "serial":
        _run_chunk(*first)
        w0 = time.perf_counter()
        res = _run_chunk(params_rows, x0s, table_volumes, table_pressures, *args)
        wall = time.perf_counter() - w0
        n_workers = 1
    else:
        client, cluster, owned = _client(executor, workers)
        try:
            n_workers = max(1, len(client.scheduler_info().get("workers", {})))
            size = int(chunk or max(1, -(-n // (4 * n_workers))))
            if size < 1:
                raise ParameterError("chunk", chunk, ">= 1")
            client.run(_run_chunk, *first)  # on every worker before the clock starts
            w0 = time.perf_counter()
            shared = client.scatter(args, broadcast=True)
            futs = [
                client.submit(_run_chunk, params_rows[i : i + size], x0s[i : i + size], table_volumes[i : i + size],
                              table_pressures[i : i + size], *shared, pure=False)
                for i in range(0, n, size)
            ]  # fmt: skip
            res = np.vstack(client.gather(futs))
            wall = time.perf_counter() - w0
        finally:
            if owned:
                client.close()
            if cluster is not None:
                cluster.close()
    if not np.all(np.isfinite(res)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(res), axis=1))[0])
        raise ParameterError("variant", bad, "a plant variant that simulates to finite pressures")
    df = pd.DataFrame(
        {
            "kv_hp": [v.kv_hp for v in variants],
            "kv_lp": [v.kv_lp for v in variants],
            "C_A_Pa_per_m3": c_a,
            "delay_open_hp_s": [v.valve_hp.delay_open_s for v in variants],
            "rms_error_kPa": res[:, 0] / 1e3,
            "max_error_kPa": res[:, 1] / 1e3,
        }
    )
    summ = {
        "n": n,
        "duration_s": duration_s,
        "seed": seed,
        "executor": executor if isinstance(executor, str) else "client",
        "workers": n_workers,
        "sim_wall_s": wall,
        "realtime_factor": n * duration_s / wall,
        "rms_error_kPa_p50": float(np.percentile(df.rms_error_kPa, 50)),
        "rms_error_kPa_p95": float(np.percentile(df.rms_error_kPa, 95)),
        "max_error_kPa_p95": float(np.percentile(df.max_error_kPa, 95)),
    }
    return df, summ
