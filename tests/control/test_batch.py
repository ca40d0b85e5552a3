"""The Monte-Carlo batch: each variant equals its single run; a Dask cluster gives the serial result exactly."""

from __future__ import annotations

import numpy as np
import pytest

from control.components.orifice import kv_from_orifice
from control.controllers.mbc import MBCParams, chirp_reference
from control.models.actuator import paper_actuator
from control.plant import loop
from control.plant.batch import draw_variants, monte_carlo
from control.plant.drive import Drive
from hea_core.errors import InputError, ParameterError


def test_batch_equals_single_runs():
    variants, c_a = draw_variants(3, seed=5)
    m = MBCParams()
    ref = chirp_reference((np.arange(1000) + 1) * 1e-3, duration_s=1.0)
    settings, model_volume, model_pressure, decim = m.arrays(1e-3)
    drives = [Drive(v, paper_actuator(C_A_Pa_per_m3=float(c)), p_A0=200e3) for v, c in zip(variants, c_a)]
    out = loop.batch_mbc(
        np.array([d.packed_params for d in drives]),
        np.array([d.x for d in drives]),
        np.array([d.table_volume for d in drives]),
        np.array([d.table_pressure for d in drives]),
        settings,
        model_volume,
        model_pressure,
        m.initial_state(200e3),
        ref,
        10,
        decim,
        0,
    )
    for j, d in enumerate(drives):
        log = d.run_mbc((settings, model_volume, model_pressure, decim), m.initial_state(200e3), ref, 1e-3)
        e = ref - log[:, loop.L.pressure_Pa]
        assert out[j, 0] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-12)
        assert out[j, 1] == pytest.approx(np.max(np.abs(e)), rel=1e-12)


def test_variants_stay_physical():
    variants, _ = draw_variants(2000, seed=1, kv_rel=0.3)
    kv_max = kv_from_orifice(0.7e-3, 0.8)
    assert max(max(v.kv_hp, v.kv_lp) for v in variants) <= kv_max * (1 + 1e-12)
    for v in variants[:50]:
        v.validate()


def test_dask_gives_the_serial_result_exactly():
    distributed = pytest.importorskip("distributed")
    serial, s = monte_carlo(24, 0.5, seed=3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0") as lc:
        with distributed.Client(lc) as client:
            dist, d = monte_carlo(24, 0.5, seed=3, executor=client, chunk=5)
    assert d["workers"] == 2
    assert np.array_equal(
        serial[["rms_error_kPa", "max_error_kPa"]].to_numpy(), dist[["rms_error_kPa", "max_error_kPa"]].to_numpy()
    )
    assert serial.equals(dist)


def test_bad_executor_and_sizes():
    with pytest.raises(InputError, match="unknown executor"):
        monte_carlo(2, 0.1, executor="nowhere")
    with pytest.raises(ParameterError):
        monte_carlo(0, 0.1)
    with pytest.raises(ParameterError):
        monte_carlo(2, 1e7)
