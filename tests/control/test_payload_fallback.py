"""Tip payload without a design table: the elastica of actuator_design (about the layer, with self-weight)."""

import math

import numpy as np
import pytest

from actuator_design import calibration
from actuator_design.elastica import shapes
from actuator_design.geometry import FIBER_MODULUS_PA, FIBER_PACKING, Design
from control.models.actuator import paper_actuator
from hea_core import paper

# hand values for the paper's tube (r_o 8 mm, r_i 5 mm, L 170 mm) in PDMS (Shore A 37)
SHORE = 37.0
E_GENT = 0.0981 * (56 + 7.62336 * SHORE) / (0.137505 * (254 - 2.54 * SHORE)) * 1e6  # Gent 1958: 1.507 MPa
MU0 = E_GENT / 3.0  # 0.5024 MPa
RO, RI, L = 0.008, 0.005, 0.17
I_CENTROID = math.pi / 4 * (RO**4 - RI**4)  # 2.726e-9 m^4
I_LAYER = I_CENTROID + math.pi * (RO**2 - RI**2) * RO**2  # parallel axes to the layer: 1.0568e-8 m^4
F = 0.010 * paper.G_STANDARD
EA_YARN = FIBER_MODULUS_PA * FIBER_PACKING * math.pi * Design().fiber_diameter_m ** 2 / 4  # 8.35 kN


def test_hand_values():
    assert MU0 == pytest.approx(0.50241e6, rel=1e-4)
    assert I_LAYER == pytest.approx(1.05675e-8, rel=1e-4)
    assert I_LAYER / I_CENTROID == pytest.approx(3.876, rel=1e-3)  # the layer, not the centroid


def test_ten_grams_on_the_unpressurised_tube_match_the_cantilever_about_the_layer():
    # small-deflection cantilever about the layer, the wall held by the hoop turns (no winding stiffening):
    # the held tube's axial modulus is mu0 (3 + rho^2) (actuator_design.bending), so B = mu0 (3 + rho^2)
    # I_layer, and the section law takes back the yarn's stretch delta and the FEM factor c_kappa(240, 0):
    # kappa = (1 - delta) c_kappa M / B. Tip drop F L^3 / (3 B) = 5.44 mm, times 0.982 = 5.34 mm.
    # Bending about the centroid with 4 mu0 would give 29 mm.
    rho = RO / RI
    delta = (1 - math.pi * (RO**2 - RI**2) * RO**2 / I_LAYER) * MU0 * (3 + rho**2) * math.pi * (RO**2 - RI**2) / EA_YARN
    assert delta == pytest.approx(0.01057, rel=2e-3)
    c_kappa = float(calibration.factors(np.array([240.0]), np.array([0.0]))[0][0])  # FEM data, not hand
    assert 0.95 < c_kappa < 1.01
    hand = F * L**3 / (3 * MU0 * (3 + rho**2) * I_LAYER) * (1 - delta) * c_kappa
    assert hand == pytest.approx(5.342e-3, rel=2e-3)
    tube = Design(winding_stiffening=False)
    # the elastica alone, without self-weight: the linear cantilever to geometric-nonlinearity order
    (s0,), _ = shapes(tube, [0.0], 0.0, self_weight=False)
    (s1,), _ = shapes(tube, [0.0], 0.01, self_weight=False)
    assert s0.tip_y_m - s1.tip_y_m == pytest.approx(hand, rel=0.015)
    # the drive's payload map: the elastica carries the tube's own weight too (37 g), which stiffens the
    # geometry a little
    act = paper_actuator(tube=tube)
    drop = float(act.tip(0.0, 0.0)[2] - act.tip(0.0, 0.01)[2])
    assert drop == pytest.approx(hand, rel=0.04)


def test_winding_stiffening_makes_the_tube_stiffer_and_the_payload_lowers_the_tip():
    plain = paper_actuator()  # default: no winding stiffening (the FEM's rings give none)
    stiff = paper_actuator(tube=Design(winding_stiffening=True))
    d_plain = float(plain.tip(0.0, 0.0)[2] - plain.tip(0.0, 0.01)[2])
    d_stiff = float(stiff.tip(0.0, 0.0)[2] - stiff.tip(0.0, 0.01)[2])
    assert 0.3 * d_plain < d_stiff < 0.9 * d_plain
    # the unloaded map stays the assumed one (payload 0 is the map itself)
    ang, _, _ = plain.tip(150e3, 0.0)
    assert float(ang) == pytest.approx(math.pi / 2 * 150e3 / 300e3)
    # the payload lowers the tip at every pressure
    p = np.array([0.0, 100e3, 200e3])
    assert np.all(plain.tip(p, 0.01)[2] < plain.tip(p, 0.0)[2])


def test_payload_tables_are_computed_once_per_mass():
    act = paper_actuator()
    act.tip(0.0, 0.02)
    assert 0.02 in act.payload_tables
    table = act.payload_tables[0.02]
    act.tip(100e3, 0.02)
    assert act.payload_tables[0.02] is table


def test_tip_step_matches_a_direct_simulation():
    # paper actuator: p = C_A V, theta = (pi/2) p / 300 kPa; a 5 ms HP pulse from 100 kPa adds about
    # Kv sqrt(dp) * (open time) of volume; the tip step is the arc map's change over that pressure rise
    from control.plant.drive import Drive
    from control.plant.params import DriveParams
    from control.scenarios.position import tip_step_mm

    act = paper_actuator()
    y0 = float(act.tip(100e3)[2])
    d = Drive(DriveParams(), act, p_A0=100e3)
    d.run_commands(np.array([[1, 0]] * 5), 1e-3)
    d.run_commands(np.zeros((20, 2)), 1e-3)
    expected = (float(act.tip(d.pressure_Pa)[2]) - y0) * 1e3
    assert tip_step_mm(act, y0) == pytest.approx(expected, abs=1e-4)  # pressure_for_tip_y inverts a grid
    assert 1.0 < expected < 20.0  # several mm per pulse
