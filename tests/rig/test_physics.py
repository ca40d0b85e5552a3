"""The emulated bench's own laws, worked by hand: the ADC reading, the leak, the camera's layer/axis geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rig.camera import axis_of_layer, layer_arc, layer_tip_y
from rig.device import PAPER_CHANNELS
from rig.physics import EmulatedBench, to_counts

G, O = PAPER_CHANNELS[1].gain, PAPER_CHANNELS[1].offset


def test_adc_counts_of_the_papers_transducer_by_hand():
    """0.5-4.5 V over 0-10 bar on a 10-bit 5 V ADC: 0 Pa -> 0.5 V -> 102.3 counts; 400 kPa -> 2.1 V -> 429.7."""
    assert G == pytest.approx(5e6 / (4 * 1023)) and O == -125000.0
    assert to_counts([0.0, 400e3, -1e6, 2e6], G, O).tolist() == [102, 430, 0, 1023]


def test_leak_removes_k_sqrt_p_over_100kPa_per_second():
    b = EmulatedBench(seed=0)
    b.squeeze_to(200e3)
    v0, p0 = b.state.volume_m3, b.state.actuator_Pa
    b.leak_m3_per_s = 2e-6
    b.tick(0, 0.005, 5)  # both valves closed: only the leak moves the volume
    assert v0 - b.state.volume_m3 == pytest.approx(2e-6 * math.sqrt(p0 / 1e5) * 0.005, rel=1e-9)


def test_layer_and_axis_tips_at_90_degrees():
    """A layer arc of length L bent 90 deg ends at (2L/pi, 2L/pi); the axis r_o outside it at
    (2L/pi + r_o, 2L/pi + r_o); mapping the axis tip back gives the layer's y."""
    L, r = 0.17, 0.008
    x, y, phi = layer_arc(math.pi / 2, L, 201)
    assert (x[-1], y[-1]) == pytest.approx((2 * L / math.pi, 2 * L / math.pi), rel=1e-12)
    ax, ay = axis_of_layer(x, y, phi, r)
    assert (ax[0], ay[0]) == pytest.approx((0.0, 0.0), abs=1e-15)
    assert (ax[-1], ay[-1]) == pytest.approx((2 * L / math.pi + r, 2 * L / math.pi + r), rel=1e-12)
    assert layer_tip_y(ay[-1], math.pi / 2, r) == pytest.approx(2 * L / math.pi, rel=1e-12)
    assert np.all(np.diff(phi) > 0)
