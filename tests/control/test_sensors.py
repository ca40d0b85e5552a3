"""The pressure sensor model (control.models.sensors) and the error as a device logs it (per controller
period, the mean of its readings), on hand-worked cases."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from control.models.sensors import PressureSensor
from control.scenarios.pressure import pressure_metrics
from hea_core.errors import ParameterError


def test_quantisation_on_a_shifted_grid():
    # z = -125 kPa, q = 1000 Pa, no noise: 10 300 Pa is 135.3 counts above z -> 135 -> -125 000 + 135 000
    s = PressureSensor(noise_Pa=0.0, quantum_Pa=1000.0, zero_Pa=-125e3)
    assert s.read([10_300.0, 10_600.0, -125e3]).tolist() == [10_000.0, 11_000.0, -125e3]
    # the grid of z = -124.5 kPa is offset by half a step: 10 300 Pa -> 134.8 -> 135 -> 10 500 Pa
    assert PressureSensor(0.0, 1000.0, zero_Pa=-124.5e3).read([10_300.0]).tolist() == [10_500.0]
    # z = 0 is the plain grid
    assert PressureSensor(0.0, 1000.0).read([1499.0, 1501.0]).tolist() == [1000.0, 2000.0]
    with pytest.raises(ParameterError, match="zero_Pa"):
        PressureSensor(zero_Pa=float("nan")).validate()


def test_noise_is_seeded_gaussian():
    p = PressureSensor(noise_Pa=2e3, quantum_Pa=0.0, seed=7).read(np.zeros(20_000))
    assert abs(np.std(p) - 2e3) < 50 and abs(np.mean(p)) < 50
    assert np.array_equal(p, PressureSensor(noise_Pa=2e3, quantum_Pa=0.0, seed=7).read(np.zeros(20_000)))


def test_period_error_is_the_reference_against_the_period_mean():
    # two periods of 5 rows after 2 skipped rows; period 1: ref 200, readings mean 197 -> 3; period 2: ref
    # 100, mean 104 -> -4; RMS sqrt((9 + 16) / 2)
    n = 12
    df = pd.DataFrame(
        {
            "time_s": np.arange(1, n + 1) * 1e-3,
            "p_ref_kPa": [0, 0, 200, 1, 1, 1, 1, 100, 1, 1, 1, 1],
            "pressure_kPa": np.zeros(n),
            "p_hat_kPa": np.zeros(n),
            "u_hp": np.zeros(n, int),
            "u_lp": np.zeros(n, int),
            "pressure_sensor_kPa": [50, 50, 195, 196, 197, 198, 199, 104, 102, 106, 100, 108],
        }
    )
    m = pressure_metrics(df, skip_rows=2, period_rows=5)
    assert m["sensor_period_rms_error_kPa"] == pytest.approx(np.sqrt(12.5))
    # the per-tick error skips the same rows
    e = df["p_ref_kPa"].to_numpy()[2:]
    assert m["rms_error_kPa"] == pytest.approx(np.sqrt(np.mean(e**2)))
