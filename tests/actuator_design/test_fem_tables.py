"""The bundled FEM tables name the FEM that made them, and today's FEM reproduces one of their points.

``data/design/fem_reference.csv`` and ``fem_calibration.csv`` are model output of ``actuator_design.fem``
(``scripts/make_fem_calibration.py``, about an hour of CPU); the reduced model reads them. A change to the
FEM that moves its answers must bump ``FEM_VERSION`` and regenerate them; this test catches one that does
not: it re-runs the PDMS 240-turn ramp's first step on the tables' mesh and compares it with the table.
"""

import numpy as np
import pytest

pytest.importorskip("felupe")

from actuator_design.fem.simulate import simulate
from actuator_design.fem.sweep import FEM_VERSION, REPRODUCES
from actuator_design.geometry import Design
from actuator_design.validation import load_reference
from hea_core.paths import data_path

TABLES = ("fem_reference.csv", "fem_calibration.csv")


def _header(name) -> dict:
    out = {}
    for line in data_path("design", name).read_text().splitlines():
        if not line.startswith("#"):
            break
        key, sep, value = line[1:].partition(":")
        if sep:
            out[key.strip()] = value.strip()
    return out


@pytest.mark.parametrize("name", TABLES)
def test_tables_name_the_fem_and_felupe_that_made_them(name):
    h = _header(name)
    assert h["fem_version"] in (FEM_VERSION, *REPRODUCES)
    # another felupe may run the tests; the re-run point below says whether it still gives the tables' answers
    assert h["felupe"].split(".")[0].isdigit()
    assert h["mesh"].startswith("coarse") and "actuator_design.fem" in h["generator"]


def test_the_fem_reproduces_a_bundled_reference_point():
    ref = load_reference()
    row = ref[(ref["material"] == "PDMS") & (ref["fiber_turns"] == 240) & np.isclose(ref["pressure_Pa"], 25e3)]
    assert len(row) == 1
    row = row.iloc[0]
    r = simulate(
        Design(material="PDMS", fiber_turns=240), [0.0, 25e3], mesh=_header("fem_reference.csv")["mesh"].split()[0]
    )
    assert r.angle_rad[-1] == pytest.approx(row["angle_rad"], rel=1e-5)
    assert r.volume_m3[-1] == pytest.approx(row["volume_m3"], rel=1e-5)
    assert r.tip_x_m[-1] == pytest.approx(row["tip_x_m"], rel=1e-6)
    assert r.tip_y_m[-1] == pytest.approx(row["tip_y_m"], rel=1e-5)
