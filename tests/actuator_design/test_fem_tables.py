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

TABLES = ("fem_reference.csv", "fem_calibration.csv", "fem_mesh_convergence.csv")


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
    assert "not a measurement" in h["generator"]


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


def test_the_mesh_convergence_table_is_its_own_richardson_limit_and_is_carried():
    import pandas as pd

    from actuator_design.calibration import volume_mesh_error
    from actuator_design.fem.convergence import richardson

    h = _header("fem_mesh_convergence.csv")
    assert h["fem_version"] in (FEM_VERSION, *REPRODUCES)
    sizes = [float(part.split("h=")[1].split()[0]) for part in h["mesh"].split(" (")[0].split(", ")]
    df = pd.read_csv(data_path("design", "fem_mesh_convergence.csv"), comment="#")
    for _, row in df.iterrows():
        for q in ("angle_rad", "volume_m3"):
            vals = [row[f"{m}_{q}"] for m in ("coarse", "default", "fine")]
            if q == "volume_m3":
                assert vals[0] < vals[1] < vals[2]  # refining softens the tube: the volume converges from below
            lim = richardson(sizes, vals)["limit"]
            assert row[f"limit_{q}"] == pytest.approx(lim, rel=1e-4)  # h is printed to 1 um
            assert row[f"coarse_{q}_error"] == pytest.approx(vals[0] / lim - 1.0, rel=1e-3)
    # the coarse mesh's angle is within 1.3 % of the limit, its volume 3.7-4.5 % low (what the reports state)
    assert df["coarse_angle_rad_error"].between(-0.013, 0).all()
    assert df["coarse_volume_m3_error"].between(-0.046, -0.036).all()
    assert float(volume_mesh_error(df["p_over_mu0"].iloc[-1])) == pytest.approx(df["coarse_volume_m3_error"].iloc[-1])
