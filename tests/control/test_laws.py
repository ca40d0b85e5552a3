"""The control laws against hand-worked cases: model-based choice, switching law, PI with anti-windup, Kalman."""

from __future__ import annotations

import math

import numpy as np
import pytest

from control.components.actuator import linear_table
from control.controllers.fusion import BiasKalman
from control.controllers.mbc import MBCParams
from control.laws.kalman import kalman_update, steady_state_gain
from control.laws.model_based import model_based_step
from control.laws.pi import pi_step
from control.laws.switching import switching_law
from control.plant import loop
from control.plant.params import C_A_PAPER, KV_PAPER


# ----------------------------------------------------------------------------------- model-based choice
def _decide(p_hat, p_ref, tol=10e3, ps=575e3):
    v_tab, p_tab = linear_table(C_A_PAPER)
    choice, v, p = model_based_step(
        p_ref, p_hat / C_A_PAPER, p_hat, ps, 0.0, KV_PAPER, KV_PAPER, 1e3, 5e-3, tol, v_tab, p_tab
    )
    return choice, p


def test_model_based_choice_by_hand():
    # from 150 kPa at the assumed 575 kPa supply, pressures held over the 5 ms period (the paper's
    # assumption), an HP pulse predicts C_A Kv sqrt(425 kPa) T = 3.3e11 * 1.1198e-8 * 651.92 * 0.005
    # = 12.05 kPa; an LP pulse C_A Kv sqrt(150 kPa) T = 7.16 kPa
    choice, p = _decide(150e3, 170e3)
    assert choice == 1
    assert p - 150e3 == pytest.approx(C_A_PAPER * KV_PAPER * math.sqrt(425e3) * 5e-3, rel=1e-12)
    assert p - 150e3 == pytest.approx(12.045e3, rel=1e-3)
    choice, p = _decide(150e3, 130e3)
    assert choice == 2
    assert 150e3 - p == pytest.approx(7.156e3, rel=1e-3)
    assert _decide(150e3, 158e3)[0] == 0  # inside the 10 kPa tolerance: hold
    assert _decide(150e3, 159.9e3)[0] == 0  # just inside
    assert _decide(150e3, 160.2e3)[0] == 1  # just outside: |160.2 - 162.05| < 10.2
    assert _decide(150e3, 162e3, tol=0.0)[0] == 1  # |162 - 162.05| < |162 - 150|
    assert _decide(150e3, 155e3, tol=0.0)[0] == 0  # closer to staying than to a +12 kPa pulse
    assert _decide(150e3, 146e3, tol=0.0)[0] == 2  # |146 - 142.8| < |146 - 150|
    # the supply the controller assumes matters: at 300 kPa supply the HP prediction is sqrt(150/425) smaller
    _, p_low = _decide(150e3, 170e3, ps=300e3)
    assert p_low - 150e3 == pytest.approx(12.045e3 * math.sqrt(150 / 425), rel=1e-3)


def test_plant_schedules_the_law_every_period():
    # the compiled plant's scheduler stores the law's decision and estimate in the controller state
    m = MBCParams(tol_Pa=10e3)
    settings, model_volume, model_pressure, _ = m.arrays(1e-3)
    mbc_state = m.initial_state(150e3)
    x = np.zeros(loop.X_SIZE)
    loop.mbc_decide(x, settings, model_volume, model_pressure, mbc_state, 170e3)
    assert (mbc_state[loop.CS.u_hp], mbc_state[loop.CS.u_lp]) == (1.0, 0.0)
    assert mbc_state[loop.CS.p_hat] == pytest.approx(_decide(150e3, 170e3)[1], rel=1e-12)


# -------------------------------------------------------------------------------- switching law, eq. (2)
def test_switching_law_with_dead_band():
    thr = 0.5e-3
    assert switching_law(0.6e-3, thr) == 1
    assert switching_law(0.51e-3, thr) == 1  # just outside the band
    assert switching_law(0.5e-3, thr) == 0  # on the band's edge: inside
    assert switching_law(0.0, thr) == 0
    assert switching_law(-0.5e-3, thr) == 0
    assert switching_law(-0.51e-3, thr) == -1
    assert switching_law(1e-9, 0.0) == 1


# ---------------------------------------------------------------------------------- PI with anti-windup
def test_pi_by_hand():
    # kp 1e5 Pa/m, ki 1e6 Pa/(m s), h 0.05 s, e 2 mm, ff 100 kPa: I = 1e-4 m s, u = 100e3 + 200 + 100 Pa
    u, integ = pi_step(0.0, 2e-3, 0.05, 1e5, 1e6, 100e3, 0.0, 500e3)
    assert integ == pytest.approx(1e-4)
    assert u == pytest.approx(100e3 + 200.0 + 100.0)


def test_pi_integrator_does_not_grow_while_saturated():
    # a large error for 100 periods: the output sits at the limit and the integrator holds still
    integ = 0.0
    us = []
    for _ in range(100):
        u, integ = pi_step(integ, 50e-3, 0.05, 5e5, 2.5e6, 480e3, 0.0, 500e3)  # 480 + 25 kPa > 500
        us.append(u)
    assert all(u == 500e3 for u in us)
    assert integ == 0.0  # without anti-windup it would be 100 * 50 mm * 0.05 s = 0.25 m s
    # when the error changes sign the output leaves the limit at once (no wound-up integral to unwind)
    u, _ = pi_step(integ, -1e-3, 0.05, 5e5, 2.5e6, 480e3, 0.0, 500e3)
    assert u == pytest.approx(480e3 - 500.0 - 125.0)


# -------------------------------------------------------------------------------------------------- Kalman
def test_kalman_update_by_hand():
    # P- = 1e-6 + 4e-6 * 0.25 = 2e-6, K = 2e-6 / (2e-6 + 2e-6) = 0.5, b = 0 + 0.5 * (3e-3 - 1e-3 - 0) = 1e-3
    b, P, K = kalman_update(0.0, 1e-6, 3e-3, 1e-3, 4e-6, 2e-6, 0.25)
    assert K == pytest.approx(0.5) and b == pytest.approx(1e-3) and P == pytest.approx(1e-6)


def test_kalman_gain_converges_to_the_closed_form_steady_state():
    q, r, h = (2e-3) ** 2, (0.3e-3) ** 2, 1 / 30
    # by hand: Q = 1.3333e-7, P- = (Q + sqrt(Q^2 + 4 Q r)) / 2 = 1.9490e-7, K = P- / (P- + r) = 0.68409
    Q = q * h
    P_prior = 0.5 * (Q + math.sqrt(Q * Q + 4 * Q * r))
    assert P_prior == pytest.approx(1.9490e-7, rel=1e-4)
    assert steady_state_gain(q, r, h) == pytest.approx(P_prior / (P_prior + r), rel=1e-12)
    assert steady_state_gain(q, r, h) == pytest.approx(0.68409, rel=1e-4)
    kf = BiasKalman(q_m2_per_s=q, r_m2=r)
    for k in range(1, 200):
        kf.update(k * h, 0.0, 0.0)
    assert kf.gain == pytest.approx(steady_state_gain(q, r, h), rel=1e-9)
