"""``cascade``: PI position loop over the model-based pressure loop (no pressure sensor), vision feedback."""

from __future__ import annotations

from control.controllers.mbc import MBCParams
from control.controllers.position import (
    CascadeController,
)
from control.scenarios.common import ScenarioResult, linearised
from control.scenarios.position import (
    POSITION_DURATION_S,
    plot,  # noqa: F401  (the registry's plot of this scenario)
    position_runs,
)

NAME = "cascade"


def run(
    act,
    duration_s=None,
    targets=None,
    feedback="vision",
    camera=None,
    sensor=None,
    kp_Pa_per_mm=500.0,
    ki_Pa_per_mm_s=2500.0,
    payload_kg=0.0,
    name="cascade",
    kalman_r_m2=None,
    hysteresis=None,
) -> ScenarioResult:
    """PI (gains per mm of tip error) over the model-based loop (tolerance 3 kPa); vision feedback."""
    ctl = CascadeController(
        kp_Pa_per_m=kp_Pa_per_mm * 1e3,
        ki_Pa_per_m_s=ki_Pa_per_mm_s * 1e3,
        feedback=feedback,
        mbc=MBCParams(tol_Pa=3e3, actuator=linearised(act)),
    )
    return position_runs(
        act,
        duration_s or POSITION_DURATION_S,
        ctl,
        payload_kg,
        targets,
        camera,
        sensor,
        name,
        kalman_r_m2=kalman_r_m2,
        hysteresis=hysteresis,
    )
