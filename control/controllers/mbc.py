"""Model-based open-loop pressure control (paper, Section III-C), without a pressure measurement.

Every controller period ``T`` (5 ms, the shortest accepted valve command) the controller predicts, with
its *own* valve and actuator model and the pressures held over the period::

    dV_HP = Kv_HP,model Q1(p_S,model, p_hat) T,      dV_LP = -Kv_LP,model Q1(p_hat, p_T) T
    p_pred(c) = f_model(V_hat + dV_c),   c in {both closed, HP open, LP open}

(``Q1`` is eq. (1) with Kv = 1), chooses the combination whose prediction is nearest the reference,
keeps both valves closed while ``|p_ref - p_hat| <= tol`` (10 kPa in the paper) to avoid switching, and
integrates ``V_hat`` with the chosen ``dV``. Commands are whole periods, so no pulse is shorter than
``T``. The law is :func:`control.laws.model_based.model_based_step` (compiled), which the plant's loop
calls every period (:func:`control.plant.loop.mbc_decide`).

The supply pressure the controller assumes is a constant (the middle of the pressure switch's band) unless
``use_measured_supply`` is set; the paper does not say whether the supply was measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from control.laws.model_based import PARAMETERS, STATE
from control.models.actuator import Actuator, paper_actuator
from control.plant.drive import ticks_per
from control.plant.params import KV_PAPER
from hea_core import paper
from hea_core.errors import ParameterError


@dataclass(frozen=True)
class MBCParams:
    """The controller's model and settings (SI).

    Attributes
    ----------
    kv_hp, kv_lp : the flow factors the controller presumes (m^3/(s sqrt(Pa))).
    supply_Pa : assumed supply pressure (Pa); tank_Pa: tank pressure (Pa).
    tol_Pa : hold tolerance (Pa), 10 kPa in the paper.
    period_s : decision period (s), 5 ms in the paper.
    p_tr_Pa : transition pressure of the controller's eq. (1).
    use_measured_supply : use the plant's supply pressure instead of ``supply_Pa``.
    actuator : the controller's actuator model (default the paper's linear C_A).
    """

    kv_hp: float = KV_PAPER
    kv_lp: float = KV_PAPER
    supply_Pa: float = PARAMETERS.default("supply")
    tank_Pa: float = PARAMETERS.default("tank")
    tol_Pa: float = PARAMETERS.default("tolerance")
    period_s: float = PARAMETERS.default("period")
    p_tr_Pa: float = PARAMETERS.default("p_tr")
    use_measured_supply: bool = False
    actuator: Actuator = field(default_factory=paper_actuator)

    def validate(self) -> MBCParams:
        for name in ("kv_hp", "kv_lp", "supply_Pa", "period_s", "p_tr_Pa"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "> 0")
        if not (math.isfinite(self.tol_Pa) and self.tol_Pa >= 0):
            raise ParameterError("tol_Pa", self.tol_Pa, ">= 0")
        if self.period_s < paper.MIN_VALVE_COMMAND_S - 1e-12:
            raise ParameterError("period_s", self.period_s, ">= 0.005 s (the shortest accepted valve command)")
        return self

    def arrays(self, tick_s: float):
        """``(settings, model_volume, model_pressure, decim)`` for the compiled loop at the given tick: the
        settings packed by :data:`control.laws.model_based.PARAMETERS`, the controller's actuator p(V) table
        and the ticks per decision."""
        self.validate()
        settings = PARAMETERS.pack(
            kv_hp=self.kv_hp,
            kv_lp=self.kv_lp,
            p_tr=self.p_tr_Pa,
            supply=self.supply_Pa,
            tank=self.tank_Pa,
            tolerance=self.tol_Pa,
            use_measured_supply=1.0 if self.use_measured_supply else 0.0,
            period=self.period_s,
        )
        decim = ticks_per(self.period_s, tick_s, "period_s")
        return (
            settings,
            np.ascontiguousarray(self.actuator.volume_m3, dtype=float),
            np.ascontiguousarray(self.actuator.pressure_Pa, dtype=float),
            decim,
        )

    def initial_state(self, p0_Pa: float = 0.0) -> np.ndarray:
        """Controller state (:data:`control.laws.model_based.STATE`) believing the actuator is at ``p0_Pa``."""
        return STATE.pack(v_hat=float(self.actuator.volume(p0_Pa)), p_hat=float(p0_Pa))


def chirp_reference(
    t_s,
    p_min_Pa=paper.CHIRP_MIN_PA,
    p_max_Pa=paper.CHIRP_MAX_PA,
    f0_Hz=paper.CHIRP_F0_HZ,
    f1_Hz=paper.CHIRP_F1_HZ,
    duration_s=20.0,
):
    """The paper's reference: a sine between ``p_min`` and ``p_max`` whose frequency rises linearly from
    ``f0`` to ``f1`` over ``duration_s``; starts at the mean, phase ``2 pi (f0 t + (f1 - f0) t^2 / (2 D))``.

    The paper states the range (150-250 kPa) and the 0 -> 1 Hz sweep, not the duration; 20 s is assumed.
    """
    t = np.asarray(t_s, dtype=float)
    mid = 0.5 * (p_min_Pa + p_max_Pa)
    amp = 0.5 * (p_max_Pa - p_min_Pa)
    phase = 2 * np.pi * (f0_Hz * t + (f1_Hz - f0_Hz) * t**2 / (2 * duration_s))
    return mid + amp * np.sin(phase)
