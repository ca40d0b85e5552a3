"""The named compiled layout (control.layout) and the blocks the components declare with it."""

from __future__ import annotations

import dataclasses
import importlib
import pkgutil

import numpy as np
import pytest

import control
from control.components import valve
from control.components.valve import valve_init
from control.controllers.mbc import MBCParams
from control.layout import Field, Layout
from control.plant import loop
from control.plant.params import P_ATM, PARAMS, DriveParams, P, ValveTiming
from hea_core.errors import ParameterError


def _layouts():
    """Every module-level Layout of the control package, by 'module.NAME'."""
    found = {}
    for m in pkgutil.walk_packages(control.__path__, "control."):
        if m.name.endswith((".cli", ".warmup")):
            continue
        mod = importlib.import_module(m.name)
        for k, v in vars(mod).items():
            if isinstance(v, Layout) and k.isupper():
                found.setdefault(id(v), (f"{m.name}.{k}", v))
    return dict(found.values())


LAYOUTS = _layouts()


def test_offsets_are_the_running_count_and_blocks_nest_under_their_prefix():
    inner = Layout("inner", [Field("a", "Pa", 1.0, ""), Field("b", "s", None, "")])
    outer = Layout("outer", [Field("t", "s", 0.0, ""), ("left", inner), ("right", inner), Field("z", "1", 2.0, "")])
    assert outer.size == 6
    assert outer.names == ("t", "left_a", "left_b", "right_a", "right_b", "z")
    at = outer.at
    assert (at.t, at.left, at.left_a, at.left_b, at.right, at.right_b, at.z) == (0, 1, 1, 2, 3, 4, 5)
    a = outer.pack(left_b=7.0, right_b=8.0)
    assert a.tolist() == [0.0, 1.0, 7.0, 1.0, 8.0, 2.0]
    assert outer.unpack(a)["right_b"] == 8.0


def test_pack_names_the_unknown_or_missing_field():
    lay = Layout("pump", [Field("q_max", "m^3/s", None, "free-flow delivery")])
    with pytest.raises(ParameterError, match="q_mx.*q_max"):
        lay.pack(q_mx=1.0)
    with pytest.raises(ParameterError, match=r"q_max.*m\^3/s.*free-flow delivery"):
        lay.pack()
    with pytest.raises(ValueError, match="distinct identifiers"):
        Layout("twice", [Field("a", "1", 0.0, ""), Field("a", "1", 0.0, "")])


@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_every_declared_block_fills_each_slot_once_with_a_unit_and_a_meaning(name):
    lay = LAYOUTS[name]
    offsets = sorted(o for _, o in lay.fields)
    assert offsets == list(range(lay.size)), name
    for f, _ in lay.fields:
        assert f.unit and f.doc, f"{name}.{f.name} needs a unit and a meaning"
        assert f.default is None or np.isfinite(f.default)


def test_the_drive_block_holds_the_hand_worked_derived_values():
    """DriveParams.pack by name: the derived slots are the SI values of the paper's and assumed defaults."""
    d = PARAMS.unpack(DriveParams().pack())
    assert d["supply_precharge_abs"] == pytest.approx(250e3 + 101325.0, rel=1e-15)
    assert d["switch_p_on"] == pytest.approx(600e3 - 50e3, rel=1e-15)
    assert d["pump_p_hyd"] == pytest.approx(36.0 * 0.6, rel=1e-15)
    assert d["supply_line_compliance"] == pytest.approx(20e-6 / 0.3e9, rel=1e-15)
    assert d["valve_lp_move_open"] == 2.0e-3 and d["dt"] == 1e-4
    tim = ValveTiming(1e-3, 2e-3, 3e-3, 4e-3, 5e-3)
    packed = DriveParams(valve_lp=tim).pack()
    assert packed[P.valve_lp : P.valve_lp + valve.TIMING.size].tolist() == [1e-3, 2e-3, 3e-3, 4e-3, 5e-3]


def test_dataclass_defaults_come_from_the_declarations():
    """A DriveParams / ValveTiming / MBCParams field that fills one slot has the slot's declared default."""
    one_to_one = {
        "dt_s": "dt", "p_tr_Pa": "orifice_p_tr", "pump_q_max_m3_per_s": "pump_q_max", "pump_p_stall_Pa": "pump_p_stall",
        "motor_tau_s": "pump_motor_tau", "switch_off_Pa": "switch_p_off", "acc_gas_volume_m3": "supply_gas_volume",
        "acc_polytropic_n": "supply_polytropic_n", "p_tank_Pa": "tank_pressure",
    }  # fmt: skip
    fields = {f.name: f.default for f in dataclasses.fields(DriveParams)}
    for attr, slot in one_to_one.items():
        assert fields[attr] == PARAMS.default(slot), attr
    assert P_ATM == PARAMS.default("supply_p_atm")
    assert ValveTiming().as_array().tolist() == valve.TIMING.pack().tolist()
    from control.laws import model_based

    m = MBCParams()
    assert (m.supply_Pa, m.tank_Pa, m.tol_Pa, m.period_s, m.p_tr_Pa) == tuple(
        model_based.PARAMETERS.default(k) for k in ("supply", "tank", "tolerance", "period", "p_tr")
    )


def test_a_closed_valve_at_rest_is_the_declared_state():
    vs = np.zeros(valve.V_SIZE)
    valve_init(vs, 0, 0.0)
    assert vs.tolist() == valve.STATE.pack().tolist()


def test_the_controllers_arrays_are_laid_out_by_the_laws_declaration():
    m = MBCParams(tol_Pa=3e3, use_measured_supply=True)
    settings, _, _, decim = m.arrays(1e-3)
    assert decim == 5
    assert settings[loop.C.tolerance] == 3e3 and settings[loop.C.use_measured_supply] == 1.0
    state = m.initial_state(200e3)
    assert state[loop.CS.p_hat] == 200e3
    assert state[loop.CS.v_hat] == pytest.approx(200e3 / 3.3e11, rel=1e-12)
    assert loop.LOG_COLUMNS[loop.L.pressure_Pa] == "pressure_Pa"
