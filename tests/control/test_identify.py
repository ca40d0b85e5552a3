"""Flow-factor identification from realistic logs: noise, quantisation, unknown initial state, 95 % intervals,
and the mismatch placed where it can live. Recovering factors the simulation injected is a
self-consistency check, not a validation."""

from __future__ import annotations

import numpy as np
import pytest

from control.identify.kv import identify_kv
from control.models.sensors import PressureSensor
from control.plant.drive import Drive, log_frame
from control.plant.params import KV_PAPER, DriveParams
from control.scenarios.run import run_scenario
from hea_core.errors import InputError, ParameterError


def _logged_response(factors, seconds=4.0, p0=100e3, sensor=None, seed=0):
    """Random 5 ms decisions on a plant whose flow factors are ``factors`` x presumed (presumed = Cd 0.5)."""
    sensor = sensor or PressureSensor()
    presumed = KV_PAPER * 0.5 / 0.65
    true = DriveParams(kv_hp=presumed * factors[0], kv_lp=presumed * factors[1])
    d = Drive(true, p_A0=p0)
    rng = np.random.default_rng(seed)
    n = int(seconds * 200)
    u = rng.choice([-1, 0, 0, 1], n).repeat(5)
    cmd = np.zeros((u.size, 2))
    cmd[u > 0, 0] = 1
    cmd[u < 0, 1] = 1
    cmd[0] = 0
    log = d.run_commands(cmd, 1e-3)
    df = log_frame(log)
    r = np.random.default_rng(sensor.seed)
    df["pressure_sensor_kPa"] = sensor.read(log[:, 1], r) / 1e3
    df["supply_sensor_kPa"] = sensor.read(log[:, 2], r) / 1e3
    return df, (presumed, presumed)


@pytest.mark.parametrize("factors", [(1.08, 1.58), (0.9, 1.2)])
def test_identification_recovers_known_factors_from_a_noisy_log(factors):
    df, kv0 = _logged_response(factors, p0=137e3)
    res = identify_kv(df, kv0=kv0)
    assert res.factor_hp == pytest.approx(factors[0], rel=0.01)
    assert res.factor_lp == pytest.approx(factors[1], rel=0.01)
    assert res.factor_hp_ci95[0] < res.factor_hp < res.factor_hp_ci95[1]
    # the initial state is not read from the first (noisy) sample but fitted
    assert res.p0_Pa == pytest.approx(137e3, abs=1.5e3)
    assert res.rms_residual_Pa == pytest.approx(2e3, rel=0.1)  # the sensor's noise, nothing else


def test_intervals_cover_the_true_factors_over_fifty_noise_seeds():
    # 95 % intervals from the Jacobian, inflated for residual autocorrelation: over 50 logs with
    # independent sensor noise the true factors fall inside in about 95 % of them (binomial: >= 43 of 50
    # has probability 0.99 for a true 95 % interval)
    hits = np.zeros(2)
    for seed in range(50):
        df, kv0 = _logged_response((1.08, 1.58), seconds=2.0, sensor=PressureSensor(seed=seed), seed=seed)
        res = identify_kv(df, kv0=kv0)
        hits += [
            res.factor_hp_ci95[0] <= 1.08 <= res.factor_hp_ci95[1],
            res.factor_lp_ci95[0] <= 1.58 <= res.factor_lp_ci95[1],
        ]
    assert np.all(hits >= 43), hits


def test_mismatch_lives_in_the_controllers_model_of_the_valve_path():
    m = run_scenario("chirp-mismatch", duration_s=6.0).metrics
    # the plant's seats are physical; the controller presumed less than they pass
    assert m["plant_cd_hp"] == pytest.approx(0.65) and m["plant_cd_lp"] == pytest.approx(0.65)
    assert m["presumed_cd_equivalent_lp"] == pytest.approx(0.65 / 1.58, rel=1e-9)
    assert m["cd_if_the_mismatch_were_the_orifice_lp"] > 0.8  # 1.03: why it is not on the orifice
    # paper actuator: the identifier's linear p(V) is the plant's, so the factors come back (self-consistency)
    assert m["identified_factor_hp_ci95"][0] <= 1.08 * 1.002 and m["identified_factor_hp_ci95"][1] >= 1.08 / 1.002
    assert m["identified_factor_lp"] == pytest.approx(1.58, rel=0.005)
    assert m["identifier_model_is_plant"] is True  # so the report may compare with the injected 1.08 / 1.58
    matched = run_scenario("chirp", duration_s=6.0).metrics["rms_error_kPa"]
    assert m["rms_error_before_kPa"] > 1.5 * matched
    assert m["rms_error_after_kPa"] < 0.6 * m["rms_error_before_kPa"]


def test_with_the_designs_nonlinear_pv_unknown_the_factors_are_effective_ones(design_json):
    lin = run_scenario("chirp-mismatch", design=design_json, duration_s=6.0).metrics
    true = run_scenario("chirp-mismatch", design=design_json, duration_s=6.0, identifier_model="true").metrics
    # with the true p(V) the injected factors come back; with the controller's linear model they do not,
    # and their 95 % interval says so (it excludes 1.58): they absorb that model's error
    assert true["identified_factor_lp"] == pytest.approx(1.58, rel=0.005)
    lo, hi = lin["identified_factor_lp_ci95"]
    assert not (lo <= 1.58 <= hi)
    # either set corrects the controller
    assert lin["rms_error_after_kPa"] < 0.6 * lin["rms_error_before_kPa"]
    assert "linear" in lin["identifier_model"]
    # which the report's headline needs: only the second has the injected factors as its reference
    assert lin["identifier_model_is_plant"] is False and true["identifier_model_is_plant"] is True


def test_identification_input_errors():
    df, _ = _logged_response((1.0, 1.0), seconds=0.5)
    with pytest.raises(InputError, match="missing column"):
        identify_kv(df.drop(columns=["supply_kPa", "supply_sensor_kPa"]))
    bad = df.astype({"u_hp": float})
    bad.loc[7, "u_hp"] = 0.5
    with pytest.raises(InputError) as e:
        identify_kv(bad, file="log.csv")
    assert e.value.row == 9 and e.value.column == "u_hp"
    with pytest.raises(ParameterError):
        identify_kv(df, kv0=(-1.0, KV_PAPER))
    closed = df.assign(u_lp=0)
    with pytest.raises(InputError, match="both valves"):
        identify_kv(closed)
