"""A force test held straight (contact angle 0) whose interval does not bound the modulus: no overflow."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench.fit import fit_all
from bench.protocol import step_sequence
from bench.store import Store
from bench.writers import with_units, write_csv


def test_straight_force_test_is_not_identified_instead_of_overflowing(tmp_path):
    # F = 0.4 N/bar p plus noise, no contact angle in the metadata (held straight): the model's force
    # p Q / L barely depends on mu, and its 95 % interval of ln mu spans far more than e^50
    rng = np.random.default_rng(1)
    df = step_sequence(0.5e5, 2.0e5, 0.5e5, repeats=2, samples_per_step=2)
    frame = df[["time_s", "direction", "repeat"]].copy()
    frame.insert(1, "pressure_Pa", df["nominal_Pa"].to_numpy() + rng.normal(0, 200.0, len(df)))
    frame.insert(2, "force_N", 0.4 * df["nominal_Pa"].to_numpy() / 1e5 + rng.normal(0, 0.005, len(df)))
    meta = {"material": "PDMS", "fiber_turns": 200, "steps": {"start": 0.5, "stop": 2.0, "step": 0.5, "unit": "bar"}}
    path = write_csv(tmp_path / "straight.csv", with_units(frame, {"pressure": "kPa", "force": "N"}), meta)
    with Store(tmp_path / "s.db") as st:
        assert st.ingest([path]).rejected == []
        fits = fit_all(st, use_cache=False)
    row = fits.iloc[0]
    assert row["kind"] == "force" and pd.isna(row["mu_Pa"]) and pd.isna(row["mu_ci_low_Pa"])
    assert "not identifiable" in row["notes"]
