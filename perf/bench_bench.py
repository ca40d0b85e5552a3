"""Speed of the bench package: ingest throughput per format, fits and the report on the reference set.

    .venv/bin/python perf/bench_bench.py

Prints one line per figure. Files are synthetic (made here with bench.protocol, seed 0) in a temp folder.
"""

from __future__ import annotations

import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from bench.protocol import step_sequence
from bench.store import Store
from bench.writers import with_units, write_csv, write_lvm, write_tdms
from hea_core.paths import data_path

STEPS = {"start": 0.5, "stop": 5.0, "step": 0.5, "unit": "bar"}


def _frame(repeats, seed=0):
    df = step_sequence(0.5e5, 5e5, 0.5e5, repeats=repeats, samples_per_step=10)
    rng = np.random.default_rng(seed)
    df["pressure_Pa"] = df["nominal_Pa"] + rng.normal(0, 300, len(df))
    df["force_N"] = 0.3 * df["nominal_Pa"] / 1e5 + rng.normal(0, 0.003, len(df))
    return df


def main() -> int:
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        meta = {"material": "PDMS", "fiber_turns": 240, "steps": STEPS, "synthetic": True, "seed": 0}
        for fmt, writer in (("csv", write_csv), ("lvm", write_lvm), ("tdms", write_tdms)):
            df = _frame(500)
            cols = ["time_s", "pressure_Pa", "force_N"] + (["direction", "repeat"] if fmt == "csv" else [])
            path = writer(d / f"big.{fmt}", with_units(df[cols], {"pressure": "bar"}), meta)
            with Store(d / f"{fmt}.db") as st:
                t = time.perf_counter()
                rep = st.ingest([path])
                dt = time.perf_counter() - t
            n = rep.files[0].n_points
            print(
                f"ingest {fmt:4s}: {n} points in {dt:.2f} s = {n / dt:,.0f} points/s (read, validate, one transaction)"
            )
        with Store(d / "ref.db") as st:
            t = time.perf_counter()
            st.ingest([data_path("bench")])
            print(f"ingest reference set (10 files, 18 tests): {time.perf_counter() - t:.2f} s")
            from bench.fit import fit_all

            t = time.perf_counter()
            df = fit_all(st)
            print(f"fit_all reference set ({len(df)} groups): {time.perf_counter() - t:.2f} s")
        from bench.report import write_materials_report

        t = time.perf_counter()
        write_materials_report(d / "ref.db", d / "out")
        print(f"write_materials_report reference set (no tensile tests): {time.perf_counter() - t:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
