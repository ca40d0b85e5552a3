"""Helpers of the app's tests: small bench files written with bench.writers (a good one and a bad one)."""

from __future__ import annotations

import numpy as np

from bench.protocol import step_sequence
from bench.writers import with_units, write_csv

STEPS_BAR = {"start": 0.5, "stop": 2.0, "step": 0.5, "unit": "bar"}


def force_frame(seed=1, repeats=2, samples=2, gain_N_per_bar=0.4):
    """A hand-made stepped force test in SI: F = gain * p plus a little noise (as tests/bench's fixture)."""
    rng = np.random.default_rng(seed)
    df = step_sequence(0.5e5, 2.0e5, 0.5e5, repeats=repeats, samples_per_step=samples)
    p = df["nominal_Pa"].to_numpy() + rng.normal(0, 200.0, len(df))
    f = gain_N_per_bar * df["nominal_Pa"].to_numpy() / 1e5 + rng.normal(0, 0.005, len(df))
    out = df[["time_s", "direction", "repeat"]].copy()
    out.insert(1, "pressure_Pa", p)
    out.insert(2, "force_N", f)
    return out


def write_good(path, seed=1):
    """A valid force test (PDMS, 200 turns: a group of its own in the store); returns the path."""
    meta = {"material": "PDMS", "fiber_turns": 200, "steps": STEPS_BAR, "sample_id": f"app-test-{path.stem}"}
    return write_csv(path, with_units(force_frame(seed), {"pressure": "kPa", "force": "N"}), meta)


def write_bad(path, bad_row_value="abc", data_row=3):
    """A force test whose ``data_row``-th data row has a force that is not a number; returns (path, file line)."""
    good = write_good(path)
    lines = good.read_text().splitlines()
    header = next(i for i, ln in enumerate(lines) if not ln.startswith("#"))
    col = lines[header].split(",").index("force_N")
    k = header + data_row
    cells = lines[k].split(",")
    cells[col] = bad_row_value
    lines[k] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path, k + 1
