"""Speed of the drive simulator (targets in perf/RESULTS.md).

1. Full plant + model-based controller, the paper's chirp, default step 0.1 ms: real-time factor
   (target >= 2000x on one core).
2. The same loop interpreted (NUMBA_DISABLE_JIT=1, a subprocess, shorter run): what numba buys.
3. solve_ivp reference on the same commands: wall-time ratio (target >= 200x) and the largest pressure
   deviation of the fixed-step loop from the reference and from a fine-step (10 us) fixed-step run
   (target <= 0.5 kPa).
4. Batch Monte Carlo: 1000 variants x 10 s (target <= 10 s on one core).

Run: ``.venv/bin/python perf/bench_control.py`` (add ``--quick`` for a shorter smoke run).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np

QUICK = "--quick" in sys.argv


def chirp_run(duration, dt=1e-4, p0=200e3):
    from control import plant
    from control.mbc import MBCParams, chirp_reference
    from control.params import DriveParams
    from control.simulator import Drive

    m = MBCParams()
    t = (np.arange(int(round(duration * 1000))) + 1) * 1e-3
    ref = chirp_reference(t, duration_s=duration)
    d = Drive(DriveParams(dt_s=dt), p_A0=p0)
    w0 = time.perf_counter()
    log = d.run_mbc(m.arrays(1e-3), m.initial_state(p0), ref, 1e-3)
    return time.perf_counter() - w0, log, plant


def interpreted_child():
    duration = 0.5
    wall, log, _ = chirp_run(duration)
    print(json.dumps({"wall": wall, "duration": duration}))


def main():
    from control.mbc import warm_up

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
    from control.params import DriveParams
    from control.reference import simulate_reference

    dref = 5.0 if not QUICK else 1.0
    runs = [chirp_run(dref) for _ in range(3)]
    wf = min(r[0] for r in runs)
    logf, plant = runs[0][1], runs[0][2]
    cmd = logf[:, [plant.L_UHP, plant.L_ULP]]
    w0 = time.perf_counter()
    r = simulate_reference(cmd, 1e-3, DriveParams(), p_A0=200e3)
    wr = time.perf_counter() - w0
    _, logfine, _ = chirp_run(dref, dt=1e-5)
    dev_ref = float(np.max(np.abs(r["pressure_Pa"] - logf[:, plant.L_PA])))
    dev_fine = float(np.max(np.abs(logfine[:, plant.L_PA] - logf[:, plant.L_PA])))
    same_cmd = bool(np.array_equal(logfine[:, [plant.L_UHP, plant.L_ULP]], cmd))
    out.update(ref_ratio=wr / wf, dev_ref_kPa=dev_ref / 1e3, dev_fine_kPa=dev_fine / 1e3)
    print(
        f"3. chirp {dref:.0f} s: fixed step {wf * 1e3:.1f} ms, solve_ivp (RK45, rtol 1e-9, split at valve "
        f"breakpoints) {wr:.2f} s -> {wr / wf:.0f}x (target >= 200x); largest |dp| vs solve_ivp "
        f"{dev_ref / 1e3:.4f} kPa, vs 10 us fixed step {dev_fine / 1e3:.4f} kPa (same commands: {same_cmd}; "
        f"target <= 0.5 kPa)"
    )
    # 4. batch
    from control.batch import monte_carlo

    n, dur = (1000, 10.0) if not QUICK else (50, 2.0)
    df, s = monte_carlo(n, dur, seed=0)
    out["batch_wall_s"] = s["sim_wall_s"]
    print(
        f"4. Monte Carlo {n} variants x {dur:.0f} s (Kv +-10 %, C_A +-10 %, timings +-20 %, 1 sigma): "
        f"{s['sim_wall_s']:.2f} s wall (target <= 10 s), {s['realtime_factor']:.0f}x real time; "
        f"rms error p50 {s['rms_error_kPa_p50']:.1f} kPa, p95 {s['rms_error_kPa_p95']:.1f} kPa"
    )
    print(json.dumps(out))


if __name__ == "__main__":
    if "--child" in sys.argv:
        interpreted_child()
    else:
        main()
