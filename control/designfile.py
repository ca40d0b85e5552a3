"""The drive's actuator from ``design.json``: p(V) and the tip tables.

The file is checked by the one schema, :mod:`hea_core.designschema` (the drive's subset: ``design.length_m``,
``tables.pressure_Pa``, ``volume_m3``, ``angle_rad``, ``tip_x_m``, ``tip_y_m``, optional ``payload_tables``);
all problems are reported together as one :class:`hea_core.errors.ValidationError` naming file and field.
"""

from __future__ import annotations

from pathlib import Path

from control.actuator import Actuator
from hea_core.designschema import check_design_document
from hea_core.jsonfile import read_json_object


def load_actuator(path) -> Actuator:
    """Actuator model from a design file; see the module docstring for what is checked."""
    path = Path(path)
    return actuator_from_dict(read_json_object(path, "design file"), file=path)


def actuator_from_dict(doc: dict, file=None) -> Actuator:
    """Actuator model from a parsed design document (:func:`hea_core.designschema.check_design_document`,
    the drive's subset: ``complete=False``)."""
    d = check_design_document(doc, file=file, complete=False)
    t = d.tables
    payload = {
        m: (tab["pressure_Pa"], tab["angle_rad"], tab["tip_x_m"], tab["tip_y_m"]) for m, tab in d.payload_tables.items()
    }
    # the volume table is added volume dV over V0; the pressure is its function
    return Actuator(
        t["volume_m3"] - t["volume_m3"][0],
        t["pressure_Pa"],
        t["pressure_Pa"],
        t["angle_rad"],
        t["tip_x_m"],
        t["tip_y_m"],
        d.length_m,
        payload,
        source=str(file) if file is not None else "design dict",
    )
