"""The drive's actuator from ``design.json``: p(V) and the tip tables.

The file is checked by the one schema, :mod:`hea_core.designschema` (the drive's subset: ``design.length_m``,
``tables.pressure_Pa``, ``volume_m3``, ``angle_rad``, ``tip_x_m``, ``tip_y_m``, optional ``payload_tables``);
all problems are reported together as one :class:`hea_core.errors.ValidationError` naming file and field.
A tip mass without a payload table is solved by the elastica of the design's tube
(:func:`control.models.payload.direct_table`) when the file describes the tube completely and the tube is
uniform (that fallback maps the drive's angles through the uniform tube's arc; a segmented design,
``design.segments`` of schema version 2, has none: a tip mass needs its payload table, which design files
of segmented tubes carry like uniform ones, from the elastica of the segments in series).
"""

from __future__ import annotations

from pathlib import Path

from actuator_design.geometry import design_from_dict
from control.models.actuator import Actuator
from control.models.payload import direct_table
from elastomers.hyperelastic import model_from_dict
from hea_core.designschema import check_design_document
from hea_core.errors import InputError
from hea_core.jsonfile import read_json_object


def load_actuator(path) -> Actuator:
    """Actuator model from a design file; see the module docstring for what is checked."""
    path = Path(path)
    return actuator_from_dict(read_json_object(path, "design file"), file=path)


def _tube(doc: dict, file):
    """The design's uniform tube for the elastica, or None when the file does not describe one completely."""
    try:
        mm = doc.get("material_model")
        model = model_from_dict({k: v for k, v in mm.items() if k in ("model", "params", "convention")}) if mm else None
        tube = design_from_dict(doc["design"], material_model=model)
    except (InputError, KeyError, TypeError, AttributeError):
        return None
    return tube if tube.uniform else None


def actuator_from_dict(doc: dict, file=None) -> Actuator:
    """Actuator model from a parsed design document (:func:`hea_core.designschema.check_design_document`,
    the drive's subset: ``complete=False``)."""
    d = check_design_document(doc, file=file, complete=False)
    t = d.tables
    payload = {
        m: (tab["pressure_Pa"], tab["angle_rad"], tab["tip_x_m"], tab["tip_y_m"]) for m, tab in d.payload_tables.items()
    }
    tube = _tube(doc, file)
    gravity = tuple(doc.get("gravity", (0.0, -1.0)))
    model = None
    if tube is not None:

        def model(act, mass_kg):
            return direct_table(tube, act.tip_pressure_Pa, mass_kg, gravity)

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
        payload_model=model,
        source=str(file) if file is not None else "design dict",
    )
