"""The reduced model against FEM points computed once and stored here (felupe 11.3, coarse mesh, the paper's
tube, Shore-A neo-Hookean walls; ``scripts/make_fem_calibration.py``). These points are held out of the
calibration (other turns, other materials), so they test the reduced model, not its own table."""

import math

import numpy as np
import pytest

from actuator_design.bending import solve
from actuator_design.geometry import Design

# (material, turns, pressure Pa): (FEM angle deg, FEM volume added m^3)
FEM_POINTS = {
    ("PDMS", 120, 100e3): (60.39800, 1.7158498e-06),
    ("PDMS", 120, 200e3): (140.83395, 3.9788499e-06),
    ("PDMS", 120, 300e3): (248.03101, 6.9845554e-06),
    ("NR", 240, 100e3): (42.90149, 1.2240776e-06),
    ("NR", 240, 200e3): (95.80330, 2.7192248e-06),
    ("NR", 240, 400e3): (242.49940, 6.8382469e-06),
    # 400 turns, the top of the 20-400 range: on the coarse mesh in the lumped dense-winding limit (the FEM
    # gives 240 turns' answer within 0.3 %), so these test the reduced model's use of 240's factors
    ("PDMS", 400, 100e3): (60.44402, 1.7126550e-06),
    ("PDMS", 400, 200e3): (140.87742, 3.9692043e-06),
    ("PDMS", 400, 300e3): (248.08143, 6.9651083e-06),
    ("PUR", 400, 200e3): (11.57930, 3.6133196e-07),
    ("PUR", 400, 500e3): (30.45061, 9.4433501e-07),
}


@pytest.mark.parametrize("key", sorted(FEM_POINTS))
def test_reduced_model_within_5_percent_of_stored_fem_points(key):
    material, turns, p = key
    theta_fem, dv_fem = FEM_POINTS[key]
    sol = solve(Design(material=material, fiber_turns=turns), p)
    assert sol.calibrated
    assert math.degrees(float(sol.angle_rad)) == pytest.approx(theta_fem, rel=0.05)
    assert float(sol.volume_m3) == pytest.approx(dv_fem, rel=0.05)


def test_the_closed_form_alone_misses_some_of_them():
    # without the FEM correction the 300 kPa point is off by more than 5 %: the correction is doing work
    theta_fem, _ = FEM_POINTS[("NR", 240, 400e3)]
    sol = solve(Design(material="NR", fiber_turns=240), 400e3, fem_correction=False)
    assert abs(math.degrees(float(sol.angle_rad)) / theta_fem - 1) > 0.05
    assert np.all(sol.kappa_closed_1_per_m == sol.kappa_1_per_m)
