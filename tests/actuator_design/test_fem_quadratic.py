"""The 20-node (quadratic) hexahedra of the tube's FEM: the mesh, the fibers on it and its load (cheap
checks, no ramp; the accuracy per CPU second is measured in perf/bench_fem_quadratic.py)."""

import math
import warnings

import numpy as np
import pytest

fem = pytest.importorskip("felupe")

from actuator_design.fem.mesh import tube_mesh  # noqa: E402
from actuator_design.fem.model import build  # noqa: E402
from actuator_design.fem.sweep import make_task, task_key  # noqa: E402
from actuator_design.geometry import Design  # noqa: E402


def _load(fm):
    fm.set_pressure(1.0)
    v = fm.pressure.assemble.vector(field=fm.pressure.field)
    return np.asarray(v.todense()).ravel().reshape(-1, 3).sum(axis=0)


def test_quadratic_tube_carries_the_exact_pressure_resultants():
    d = Design(material="PDMS", fiber_turns=240)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fq = build(d, "tiny", element="quadratic")
        fl = build(d, "tiny")
    assert fq.tmesh.mesh.cell_type == "hexahedron20" and fq.tmesh.element == "quadratic"
    fx, fy, fz = _load(fq)
    # unit pressure on the half model: the cap's inner face pi r_i^2 / 2 along x, the half bore 2 r_i L
    # along z; the curved quadratic faces get the cap's area exactly, the trilinear octagon 2.6 % short
    assert fx == pytest.approx(math.pi * d.r_in_m**2 / 2, rel=1e-4)
    assert fz == pytest.approx(2 * d.r_in_m * d.length_m, rel=1e-9)
    assert abs(fy) < 1e-15
    assert _load(fl)[0] == pytest.approx(math.pi * d.r_in_m**2 / 2 * 0.9745, rel=1e-3)


def test_quadratic_dense_winding_puts_rings_on_the_mid_side_rows_too():
    d = Design(material="PDMS", fiber_turns=240)
    lin, quad = tube_mesh(d, "tiny"), tube_mesh(d, "tiny", element="quadratic")
    assert lin.lumped and quad.lumped
    assert quad.ring_x.size == 2 * lin.ring_x.size - 1
    assert quad.turns_per_row.sum() == pytest.approx(240)
    # Simpson's weights: interior corner rows 2, mid-side rows 4, ends 1
    w = quad.turns_per_row / quad.turns_per_row[0]
    assert w[1] == pytest.approx(4.0) and w[2] == pytest.approx(2.0) and w[-1] == pytest.approx(1.0)
    # discrete rings (pitch above h) stay at the corner rows only
    sparse = tube_mesh(Design(material="PDMS", fiber_turns=10), "tiny", element="quadratic")
    assert not sparse.lumped and sparse.ring_x.size == 10


def test_element_enters_the_cache_key_only_when_quadratic():
    d = Design(material="PDMS", fiber_turns=240)
    lin = make_task(d, [0.0, 1e3], "tiny")
    assert "element" not in lin and lin == make_task(d, [0.0, 1e3], "tiny", element="linear")
    quad = make_task(d, [0.0, 1e3], "tiny", element="quadratic")
    assert quad["element"] == "quadratic" and task_key(quad) != task_key(lin)
    with pytest.raises(Exception, match="element"):
        tube_mesh(d, "tiny", element="cubic")


def test_quadratic_tube_small_pressure_against_the_hand_worked_limit(tmp_path):
    import meshio

    from actuator_design.fem import export
    from actuator_design.fem.simulate import simulate

    d = Design(material="PDMS", fiber_turns=240)
    mu = float(d.model().mu0)
    # linear theory: theta = p pi r_o^3 L / (mu (3 + rho^2) I_layer) (test_fem_model); the FEM of this
    # short tube with Technora yarn sits 5 % below it (end effects, yarn stretch)
    hand = 5e3 * math.pi * d.r_out_m**3 * d.length_m / (mu * (3 + (d.r_out_m / d.r_in_m) ** 2) * d.I_layer_m4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = simulate(d, [0.0, 5e3], mesh="tiny", element="quadratic", keep_model=True, keep_states=True)
    assert r.mesh["element"] == "quadratic"
    assert 0.88 < r.angle_rad[-1] / hand < 0.97  # measured 0.918 (trilinear tiny 0.975)
    # ParaView files carry the 20-node cells
    m = meshio.read(export.write_vtu(tmp_path / "q.vtu", r.model, r.states[-1][1], 5e3))
    assert m.cells[0].type == "hexahedron20" and m.cells[0].data.shape == (200, 20)
    export.write_xdmf(tmp_path / "q.xdmf", r.model, r.states)
    assert (tmp_path / "q.xdmf").stat().st_size > 0
