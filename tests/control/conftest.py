"""Fixtures of the control tests: a small design.json that follows the hea-design/1 schema."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest


def _arc(theta, L):
    th = np.where(np.abs(theta) < 1e-9, 1e-9, theta)
    return L * np.sin(th) / th, L * (1 - np.cos(th)) / th


@pytest.fixture()
def design_json(tmp_path):
    """A hand-made (synthetic) design: softening p(V), angle linear in pressure to 80 deg at 400 kPa."""
    p = np.linspace(0.0, 400e3, 9)
    dv = p / 3.3e11 * (1.0 + p / 400e3)  # twice as much volume per Pa at the top as at 0
    theta = math.radians(80.0) * p / 400e3
    x, y = _arc(theta, 0.17)
    doc = {
        "schema": "hea-design/1",
        "design": {"material": "PDMS", "length_m": 0.17, "r_out_m": 0.008, "r_in_m": 0.005, "fiber_turns": 240},
        "bore_volume_m3": math.pi * 0.005**2 * 0.17,
        "tables": {
            "pressure_Pa": p.tolist(),
            "volume_m3": dv.tolist(),
            "angle_rad": theta.tolist(),
            "curvature_1_per_m": (theta / 0.17).tolist(),
            "blocked_force_N": (p * 1e-5).tolist(),
            "tip_x_m": x.tolist(),
            "tip_y_m": y.tolist(),
        },
        "payload_tables": {
            "0.01": {
                "angle_rad": (theta * 0.9).tolist(),
                "tip_x_m": _arc(theta * 0.9, 0.17)[0].tolist(),
                "tip_y_m": _arc(theta * 0.9, 0.17)[1].tolist(),
            }
        },
        "operating_pressure_Pa": 2.0e5,
        "compliance_Pa_per_m3": 3.3e11,
        "note": "synthetic test fixture (tests/control/conftest.py), not a computed design",
    }
    path = tmp_path / "design.json"
    path.write_text(json.dumps(doc))
    return path
