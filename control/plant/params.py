"""Parameters of the digital hydraulic drive, in SI, with the paper's values as defaults.

Paper (Section II-B): 0.5 l tank, diaphragm pump on a 12 V DC motor (36 W max), 3.6 l/min max flow,
pressure switch limiting the supply to about 600 kPa, hydro-pneumatic accumulator on the supply line,
on/off valves with about 0.7 mm orifices, water. Section III: actuator ``p_A = C_A V_A`` with
``C_A = 3.3e11 Pa/m^3``, shortest valve command 5 ms, controller tolerance 10 kPa. Values not in the paper
are marked "assumed" below; pressures are gauge (Pa above atmosphere) except where named ``_abs``.

:func:`DriveParams.validate` raises :class:`hea_core.errors.ParameterError` naming the first bad parameter.
:func:`DriveParams.pack` gives the flat float array the compiled loop reads, laid out by :data:`PARAMS`: the
blocks the components declare beside their equations (:mod:`control.layout`; offsets by name in ``P``, e.g.
``P.pump_q_max``). A default the compiled block declares is the default of the field here that fills it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from control.components import accumulator, orifice, pressure_switch, pump, tank, valve
from control.components.orifice import CD_MAX, cd_from_kv, kv_from_orifice
from control.layout import Field, Layout
from hea_core import paper
from hea_core.errors import ParameterError

#: discharge coefficient assumed for the valves' seats (a sharp-edged orifice has about 0.61)
CD_VALVE = 0.65
#: density of water at 20 C (kg/m^3)
RHO_WATER = 998.0
#: Kv of the paper's 0.7 mm orifice with Cd = 0.65 (assumed) and water: 1.12e-8 m^3/(s sqrt(Pa))
KV_PAPER = kv_from_orifice(paper.ORIFICE_DIAMETER_M, CD_VALVE, RHO_WATER)
#: the paper's linear actuator compliance inverse, Pa/m^3
C_A_PAPER = paper.C_A_PA_PER_M3
P_ATM = accumulator.PARAMETERS.default("p_atm")

#: the compiled drive's parameter block, assembled from the components' declarations
PARAMS = Layout(
    "drive parameters",
    [
        Field("dt", "s", 1e-4, "simulation step of the explicit fixed-step loop"),
        ("orifice", orifice.PARAMETERS),
        ("valve_hp", valve.TIMING),
        ("valve_lp", valve.TIMING),
        ("pump", pump.PARAMETERS),
        ("switch", pressure_switch.PARAMETERS),
        ("supply", accumulator.PARAMETERS),
        ("tank", tank.PARAMETERS),
    ],
)
#: offsets of :data:`PARAMS` by name
P = PARAMS.at


@dataclass(frozen=True)
class ValveTiming:
    """Armature timings of one on/off valve (s); see :mod:`control.components.valve` for the model (assumed values)."""

    delay_open_s: float = valve.TIMING.default("delay_open")
    move_open_s: float = valve.TIMING.default("move_open")
    delay_close_s: float = valve.TIMING.default("delay_close")
    move_close_s: float = valve.TIMING.default("move_close")
    stick_s: float = valve.TIMING.default("stick")

    @classmethod
    def ideal(cls) -> ValveTiming:
        return cls(0.0, 0.0, 0.0, 0.0, 0.0)

    def as_dict(self) -> dict[str, float]:
        """The timings by the names of :data:`control.components.valve.TIMING`."""
        return {
            "delay_open": self.delay_open_s,
            "move_open": self.move_open_s,
            "delay_close": self.delay_close_s,
            "move_close": self.move_close_s,
            "stick": self.stick_s,
        }

    def as_array(self) -> np.ndarray:
        """The timings packed by :data:`control.components.valve.TIMING`."""
        return valve.TIMING.pack(self.as_dict())

    def validate(self, prefix: str) -> None:
        for k, v in asdict(self).items():
            if not (math.isfinite(v) and 0.0 <= v <= 0.05):
                raise ParameterError(f"{prefix}.{k}", v, "in [0, 0.05] s")


@dataclass(frozen=True)
class DriveParams:
    """Every plant parameter of the drive (SI). Defaults: the paper where it gives a value, else assumed.

    Attributes
    ----------
    dt_s : simulation step (s); default 0.1 ms resolves the fastest plant time constant (~5.7 ms for the
        laminar orifice region at p_tr = 1 kPa and the paper's C_A, see :mod:`control.components.orifice`) with margin.
    kv_hp, kv_lp : flow factors of the HP (supply -> actuator) and LP (actuator -> tank) valves; each must
        be one a real seat of ``orifice_diameter_m`` can have (discharge coefficient <= 0.8,
        :data:`control.components.orifice.CD_MAX`).
    orifice_diameter_m : the valves' orifice diameter, "around 0.7 mm" (paper).
    p_tr_Pa : laminar-turbulent transition pressure of eq. (1) (numerical setting).
    valve_hp, valve_lp : armature timings.
    pump_q_max_m3_per_s : free-flow pump delivery, 3.6 l/min (paper).
    pump_p_stall_Pa : pressure at which the diaphragm pump's delivery falls to zero (assumed 1.2 MPa).
    motor_power_W, pump_efficiency : 36 W (paper) and overall efficiency (assumed 0.6): hydraulic power
        ``Q p <= eta P``.
    motor_tau_s : DC motor speed time constant (assumed 50 ms).
    switch_off_Pa, switch_band_Pa : the pressure switch stops the motor at 600 kPa (paper) and restarts it
        ``band`` lower (assumed 50 kPa).
    acc_gas_volume_m3, acc_precharge_Pa, acc_polytropic_n : accumulator gas volume at precharge, gauge
        precharge pressure and polytropic exponent (assumed 0.16 l, 250 kPa, 1.4 adiabatic).
    line_volume_m3, line_bulk_modulus_Pa : supply line volume and effective bulk modulus of water in a
        plastic hose (assumed 20 ml, 0.3 GPa).
    tank_volume_m3, tank_fill_m3 : tank size 0.5 l (paper) and initial fluid in it (assumed 0.4 l).
    p_tank_Pa : tank (return) pressure, atmospheric (0 gauge).
    """

    dt_s: float = PARAMS.default("dt")
    kv_hp: float = KV_PAPER
    kv_lp: float = KV_PAPER
    orifice_diameter_m: float = paper.ORIFICE_DIAMETER_M
    p_tr_Pa: float = orifice.PARAMETERS.default("p_tr")
    valve_hp: ValveTiming = field(default_factory=ValveTiming)
    valve_lp: ValveTiming = field(default_factory=ValveTiming)
    pump_q_max_m3_per_s: float = pump.PARAMETERS.default("q_max")
    pump_p_stall_Pa: float = pump.PARAMETERS.default("p_stall")
    motor_power_W: float = paper.MOTOR_POWER_W
    pump_efficiency: float = 0.6
    motor_tau_s: float = pump.PARAMETERS.default("motor_tau")
    switch_off_Pa: float = pressure_switch.PARAMETERS.default("p_off")
    switch_band_Pa: float = 50e3
    acc_gas_volume_m3: float = accumulator.PARAMETERS.default("gas_volume")
    acc_precharge_Pa: float = 250e3
    acc_polytropic_n: float = accumulator.PARAMETERS.default("polytropic_n")
    line_volume_m3: float = 20e-6
    line_bulk_modulus_Pa: float = 0.3e9
    tank_volume_m3: float = paper.TANK_VOLUME_M3
    tank_fill_m3: float = 0.4e-3
    p_tank_Pa: float = tank.PARAMETERS.default("pressure")

    def with_(self, **kw) -> DriveParams:
        return replace(self, **kw)

    def validate(self) -> DriveParams:
        def pos(name, upper=None):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "> 0 and finite")
            if upper is not None and v > upper:
                raise ParameterError(name, v, f"<= {upper}")

        pos("dt_s", 1e-3)
        pos("kv_hp")
        pos("kv_lp")
        pos("orifice_diameter_m", 5e-3)
        for name in ("kv_hp", "kv_lp"):
            cd = cd_from_kv(getattr(self, name), self.orifice_diameter_m, RHO_WATER)
            if cd > CD_MAX * (1 + 1e-9):
                kv_max = kv_from_orifice(self.orifice_diameter_m, CD_MAX, RHO_WATER)
                raise ParameterError(
                    name,
                    getattr(self, name),
                    f"<= {kv_max:.4g} m^3/(s sqrt(Pa)): a {self.orifice_diameter_m * 1e3:g} mm orifice with "
                    f"Kv {getattr(self, name):.4g} would need a discharge coefficient of {cd:.2f} > {CD_MAX}",
                )
        pos("p_tr_Pa", 50e3)
        for name in (
            "pump_q_max_m3_per_s",
            "pump_p_stall_Pa",
            "motor_power_W",
            "motor_tau_s",
            "switch_off_Pa",
            "switch_band_Pa",
            "acc_gas_volume_m3",
            "acc_polytropic_n",
            "line_volume_m3",
            "line_bulk_modulus_Pa",
            "tank_volume_m3",
        ):
            pos(name)
        if not (0 < self.pump_efficiency <= 1):
            raise ParameterError("pump_efficiency", self.pump_efficiency, "in (0, 1]")
        if not (1.0 <= self.acc_polytropic_n <= 1.67):
            raise ParameterError("acc_polytropic_n", self.acc_polytropic_n, "in [1, 1.67]")
        if not (0 <= self.acc_precharge_Pa < self.switch_off_Pa - self.switch_band_Pa):
            raise ParameterError(
                "acc_precharge_Pa", self.acc_precharge_Pa, ">= 0 and below the switch's restart pressure"
            )
        if self.switch_band_Pa >= self.switch_off_Pa:
            raise ParameterError("switch_band_Pa", self.switch_band_Pa, "< switch_off_Pa")
        if not (0 <= self.tank_fill_m3 <= self.tank_volume_m3):
            raise ParameterError("tank_fill_m3", self.tank_fill_m3, "in [0, tank_volume_m3]")
        if not (math.isfinite(self.p_tank_Pa) and -P_ATM < self.p_tank_Pa < self.switch_off_Pa):
            raise ParameterError("p_tank_Pa", self.p_tank_Pa, "above vacuum and below the supply")
        self.valve_hp.validate("valve_hp")
        self.valve_lp.validate("valve_lp")
        return self

    def pack(self) -> np.ndarray:
        """Flat float64 array for the compiled loop, laid out by :data:`PARAMS` (offsets ``P``)."""
        self.validate()
        return PARAMS.pack(
            dt=self.dt_s,
            orifice_kv_hp=self.kv_hp,
            orifice_kv_lp=self.kv_lp,
            orifice_p_tr=self.p_tr_Pa,
            **{f"valve_hp_{k}": v for k, v in self.valve_hp.as_dict().items()},
            **{f"valve_lp_{k}": v for k, v in self.valve_lp.as_dict().items()},
            pump_q_max=self.pump_q_max_m3_per_s,
            pump_p_stall=self.pump_p_stall_Pa,
            pump_p_hyd=self.motor_power_W * self.pump_efficiency,
            pump_motor_tau=self.motor_tau_s,
            switch_p_off=self.switch_off_Pa,
            switch_p_on=self.switch_off_Pa - self.switch_band_Pa,
            supply_gas_volume=self.acc_gas_volume_m3,
            supply_precharge_abs=self.acc_precharge_Pa + P_ATM,
            supply_polytropic_n=self.acc_polytropic_n,
            supply_line_compliance=self.line_volume_m3 / self.line_bulk_modulus_Pa,
            supply_p_atm=P_ATM,
            tank_pressure=self.p_tank_Pa,
        )
