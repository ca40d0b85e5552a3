"""Speed of the drive simulator (targets in perf/RESULTS.md).

1. Full plant + model-based controller, the paper's chirp, default step 0.1 ms: real-time factor
   (target >= 2000x on one core).
2. The same loop interpreted (NUMBA_DISABLE_JIT=1, a subprocess, shorter run): what numba buys.
3. The independent solve_ivp reference (:mod:`control.plant.reference`, no code shared with the plant) on the same
   commands: wall-time ratio (target >= 200x) and the largest pressure deviation of the fixed-step loop from
   the reference and from a fine-step (10 us) fixed-step run (target <= 0.5 kPa).
4. Batch Monte Carlo: 1000 variants x 10 s serial; 10 000 variants x 10 s serial and on a Dask LocalCluster
   (``--dask local``, 2 worker processes), with the results compared.
5. Position statistics: 50 switching runs of 8 s, compiled loop and Python event loop.
6. What the numba rule costs: ``control.warmup.warm_up()`` in a fresh process with an empty numba cache
   (everything compiles) and with the cache filled (only the uncached assembled kernels compile).

Run: ``.venv/bin/python perf/bench_control.py`` (add ``--quick`` for a shorter smoke run).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

QUICK = "--quick" in sys.argv


def chirp_run(duration, dt=1e-4, p0=200e3):
    from control.controllers.mbc import MBCParams, chirp_reference
    from control.plant import loop
    from control.plant.drive import Drive
    from control.plant.params import DriveParams

    m = MBCParams()
    t = (np.arange(int(round(duration * 1000))) + 1) * 1e-3
    ref = chirp_reference(t, duration_s=duration)
    d = Drive(DriveParams(dt_s=dt), p_A0=p0)
    w0 = time.perf_counter()
    log = d.run_mbc(m.arrays(1e-3), m.initial_state(p0), ref, 1e-3)
    return time.perf_counter() - w0, log, loop


def interpreted_child():
    duration = 0.5
    wall, log, _ = chirp_run(duration)
    print(json.dumps({"wall": wall, "duration": duration}))


def warmup_child():
    t0 = time.perf_counter()
    import control.warmup

    t1 = time.perf_counter()
    control.warmup.warm_up()
    t2 = time.perf_counter()
    print(json.dumps({"import_s": t1 - t0, "warm_up_s": t2 - t1}))


def _warmup_cost(cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    p = subprocess.run([sys.executable, __file__, "--warmup-child"], capture_output=True, text=True, env=env)
    if p.returncode:
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


def main():
    from control.warmup import warm_up

    warm_up()
    out = {}
    # 1. real-time factor
    duration = 20.0
    walls = []
    for _ in range(7 if not QUICK else 1):  # best of 7: the machine is shared, the minimum is the loop
        w, log, plant = chirp_run(duration)
        walls.append(w)
    out["realtime_factor"] = duration / min(walls)
    print(
        f"1. chirp {duration:.0f} s, dt 0.1 ms, plant + MBC: best wall {min(walls) * 1e3:.1f} ms -> "
        f"{out['realtime_factor']:.0f}x real time (target >= 2000x)"
    )
    # 2. interpreted
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    p = subprocess.run([sys.executable, __file__, "--child"], capture_output=True, text=True, env=env)
    if p.returncode == 0:
        child = json.loads(p.stdout.strip().splitlines()[-1])
        rt_py = child["duration"] / child["wall"]
        out["interpreted_realtime_factor"] = rt_py
        print(
            f"2. same loop interpreted (NUMBA_DISABLE_JIT=1), {child['duration']} s: {rt_py:.2f}x real time -> "
            f"numba is {out['realtime_factor'] / rt_py:.0f}x faster"
        )
    else:
        print("2. interpreted run failed:", p.stderr.strip().splitlines()[-1:])
    # 3. reference
    from control.plant import loop
    from control.plant.params import DriveParams
    from control.plant.reference import simulate_reference

    dref = 5.0 if not QUICK else 1.0
    runs = [chirp_run(dref) for _ in range(3)]
    wf = min(r[0] for r in runs)
    logf = runs[0][1]
    cmd = logf[:, [loop.L.u_hp, loop.L.u_lp]]
    w0 = time.perf_counter()
    r = simulate_reference(cmd, 1e-3, DriveParams(), p_A0=200e3)
    wr = time.perf_counter() - w0
    _, logfine, _ = chirp_run(dref, dt=1e-5)
    dev_ref = float(np.max(np.abs(r["pressure_Pa"] - logf[:, loop.L.pressure_Pa])))
    dev_ref_s = float(np.max(np.abs(r["supply_Pa"] - logf[:, loop.L.supply_Pa])))
    dev_fine = float(np.max(np.abs(logfine[:, loop.L.pressure_Pa] - logf[:, loop.L.pressure_Pa])))
    same_cmd = bool(np.array_equal(logfine[:, [loop.L.u_hp, loop.L.u_lp]], cmd))
    out.update(
        ref_ratio=wr / wf, dev_ref_kPa=dev_ref / 1e3, dev_ref_supply_kPa=dev_ref_s / 1e3, dev_fine_kPa=dev_fine / 1e3
    )
    print(
        f"3. chirp {dref:.0f} s: fixed step {wf * 1e3:.1f} ms, independent solve_ivp reference (RK45, rtol 1e-9, "
        f"split at armature breakpoints, {r['nfev']} evaluations) {wr:.2f} s -> {wr / wf:.0f}x (target >= 200x); "
        f"largest |dp_A| vs the reference {dev_ref / 1e3:.4f} kPa (supply {dev_ref_s / 1e3:.4f} kPa), vs 10 us "
        f"fixed step {dev_fine / 1e3:.4f} kPa (same commands: {same_cmd}; target <= 0.5 kPa)"
    )
    # 4. batch
    from control.plant.batch import monte_carlo

    n, dur = (1000, 10.0) if not QUICK else (50, 2.0)
    df, s = monte_carlo(n, dur, seed=0)
    out["batch_wall_s"] = s["sim_wall_s"]
    print(
        f"4a. Monte Carlo {n} variants x {dur:.0f} s serial (Kv +-10 %, C_A +-10 %, timings +-20 %, 1 sigma): "
        f"{s['sim_wall_s']:.2f} s wall, {s['realtime_factor']:.0f}x real time; rms error p50 "
        f"{s['rms_error_kPa_p50']:.1f} kPa, p95 {s['rms_error_kPa_p95']:.1f} kPa"
    )
    n = 10_000 if not QUICK else 200
    w0 = time.perf_counter()
    df_s, s_s = monte_carlo(n, dur, seed=1)
    tot_s = time.perf_counter() - w0
    w0 = time.perf_counter()
    df_d, s_d = monte_carlo(n, dur, seed=1, executor="local", workers=2)
    tot_d = time.perf_counter() - w0
    same = bool(df_s.equals(df_d))
    out.update(batch10k_serial_s=s_s["sim_wall_s"], batch10k_dask_s=s_d["sim_wall_s"], batch10k_same=same)
    print(
        f"4b. Monte Carlo {n} variants x {dur:.0f} s: serial {s_s['sim_wall_s']:.1f} s simulation "
        f"({tot_s:.1f} s with drawing the variants), {s_s['realtime_factor']:.0f}x real time; Dask LocalCluster "
        f"2 workers {s_d['sim_wall_s']:.1f} s ({tot_d:.1f} s with cluster start and compiling on each worker), "
        f"{s_d['realtime_factor']:.0f}x; identical results: {same}"
    )
    # 5. position statistics
    from control.controllers.position import Camera, run_position
    from control.models.actuator import paper_actuator
    from control.scenarios.position import switching_controller
    from control.statistics.repeats import position_statistics

    act = paper_actuator()
    ctl = switching_controller()
    reps = 50 if not QUICK else 5
    w0 = time.perf_counter()
    position_statistics(act, ctl, Camera(), reps, 0, 8.0, keep_logs=0)
    wk = time.perf_counter() - w0
    w0 = time.perf_counter()
    for i in range(5):
        run_position([(0.0, 0.05)], 8.0, ctl, actuator=act, camera=Camera(seed=i))
    wp = (time.perf_counter() - w0) / 5
    out.update(position_stats_wall_s=wk, position_python_rt=8.0 / wp)
    print(
        f"5. position statistics, {reps} runs x 8 s (compiled switching loop): {wk:.2f} s wall, "
        f"{reps * 8.0 / wk:.0f}x real time; Python event loop (the vision-sensor path): {8.0 / wp:.0f}x real time"
    )
    # 6. compile costs of the numba rule
    with tempfile.TemporaryDirectory() as cache:
        cold = _warmup_cost(cache)
        warm = _warmup_cost(cache)
    if cold and warm:
        out.update(warm_up_cold_s=cold["warm_up_s"], warm_up_cached_s=warm["warm_up_s"])
        print(
            f"6. control.warmup.warm_up() in a fresh process: empty numba cache {cold['warm_up_s']:.1f} s (every "
            f"kernel compiles), cache filled {warm['warm_up_s']:.1f} s (the uncached assembled kernels: plant loop, "
            f"batch, identifier replay, switching loop); import control {warm['import_s']:.1f} s"
        )
    print(json.dumps(out))


if __name__ == "__main__":
    if "--child" in sys.argv:
        interpreted_child()
    elif "--warmup-child" in sys.argv:
        warmup_child()
    else:
        main()
