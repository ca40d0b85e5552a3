"""FEM of the tube: invariants on tiny meshes (zero load, p/mu scaling, mirror symmetry, fluid work and
cavity volume), material conversions, the small-pressure limit against the hand-worked closed form, the
dense-winding rows, the error on non-convergence, and the mesh-convergence estimate."""

import math
import warnings

import numpy as np
import pytest

fem = pytest.importorskip("felupe")

from actuator_design.bending import bending_angle  # noqa: E402
from actuator_design.fem import measures  # noqa: E402
from actuator_design.fem.convergence import richardson  # noqa: E402
from actuator_design.fem.mesh import ring_rows, tube_mesh  # noqa: E402
from actuator_design.fem.simulate import simulate  # noqa: E402
from actuator_design.geometry import FIBER_MODULUS_PA, Design  # noqa: E402
from elastomers.hyperelastic import MooneyRivlin, NeoHookean, Ogden, Yeoh  # noqa: E402
from hea_core.errors import InputError, ModelError  # noqa: E402

MU = 0.5e6


def tube(**kw):
    kw.setdefault("material_model", NeoHookean(MU))
    kw.setdefault("fiber_turns", 240)
    return Design(**kw)


@pytest.fixture(scope="module")
def half_run():
    return simulate(tube(), [0.0, 25e3], mesh="tiny", keep_model=True)


def test_zero_pressure_gives_zero_deflection(half_run):
    assert abs(half_run.angle_rad[0]) < 1e-12
    assert half_run.volume_m3[0] == 0.0
    assert half_run.tip_x_m[0] == pytest.approx(0.17, abs=1e-12)
    assert half_run.tip_y_m[0] == pytest.approx(0.0, abs=1e-12)
    # the mesh's own cavity: the bore's polygonal section (8 chords a half) times L, within its chord error
    assert half_run.bore_volume_m3 == pytest.approx(math.pi * 0.005**2 * 0.17, rel=0.03)


def test_every_output_is_an_array_over_the_ramp_and_a_json_point_key(half_run):
    from actuator_design.fem.simulate import OUTPUTS

    doc = half_run.to_dict()
    keys = [key for o in OUTPUTS for key, _ in o.json]
    assert [list(pt) for pt in doc["points"]] == [keys, keys]
    for o in OUTPUTS:
        assert getattr(half_run, o.name).shape == (2,)
    # the JSON is the SI array converted (kPa, deg, mm, ml): checked by hand on the loaded point
    pt = doc["points"][1]
    assert pt["pressure_kPa"] == 25.0 and pt["angle_deg"] == pytest.approx(math.degrees(half_run.angle_rad[1]))
    assert pt["tip_y_mm"] == pytest.approx(half_run.tip_y_m[1] * 1e3)
    assert pt["volume_added_ml"] == pytest.approx(half_run.volume_m3[1] * 1e6) and pt["volume_added_ml"] > 0
    with pytest.raises(AttributeError, match="no attribute 'angle_deg'"):
        _ = half_run.angle_deg


def test_mesh_point_sets():
    tm = tube_mesh(tube(), "coarse")
    X = tm.mesh.points
    assert np.all(np.isclose(X[tm.layer, 1], 0.008)) and np.all(np.isclose(X[tm.layer, 2], 0.0))
    assert X[tm.layer, 0].min() == 0.0 and X[tm.layer, 0].max() == pytest.approx(0.17)
    assert np.isclose(X[tm.tip_point], [0.17 + 1.5e-3, 0.0, 0.0]).all()
    assert tm.lumped and len(tm.rings) == tm.ring_x.size
    assert float(np.sum(tm.turns_per_row)) == pytest.approx(240.0)
    assert np.all(fem.RegionHexahedron(tm.mesh).dV > 0)


def test_discrete_rings_at_the_turns_and_the_dense_winding_limit():
    x, rx, turns, lumped = ring_rows(0.17, 20, 2e-3)
    assert not lumped and rx.size == 20 and np.all(turns == 1)
    assert rx[0] == pytest.approx(0.17 / 40) and np.allclose(np.diff(rx), 0.17 / 20)
    assert np.all(np.isin(np.round(rx, 12), np.round(x, 12)))  # every turn is a row of nodes
    assert np.max(np.diff(x)) <= 2e-3 + 1e-12
    x, rx, turns, lumped = ring_rows(0.17, 240, 2e-3)
    assert lumped and turns.sum() == pytest.approx(240.0) and turns[0] == pytest.approx(turns[1] / 2)


def test_angle_depends_on_p_over_mu_only_for_neo_hookean():
    # exact when the fibers scale with the wall too (inextensible-fiber limit); Technora's fixed EA is not
    a = simulate(tube(), [25e3], mesh="tiny")
    b = simulate(tube(material_model=NeoHookean(3 * MU)), [75e3], mesh="tiny", fiber_modulus_Pa=3 * FIBER_MODULUS_PA)
    assert a.angle_rad[-1] > math.radians(5)
    assert b.angle_rad[-1] == pytest.approx(a.angle_rad[-1], rel=1e-6)
    assert b.volume_m3[-1] == pytest.approx(a.volume_m3[-1], rel=1e-6)


def test_mirror_symmetry_half_model_equals_full_model(half_run):
    full = simulate(tube(), [0.0, 25e3], mesh="tiny", half=False, keep_model=True)
    assert full.angle_rad[-1] == pytest.approx(half_run.angle_rad[-1], rel=1e-5)
    assert full.volume_m3[-1] == pytest.approx(half_run.volume_m3[-1], rel=1e-4)
    fm = full.model
    X = np.asarray(fm.tmesh.mesh.points)
    u = fm.field[0].values
    # each point's mirror image (z -> -z) moves as its mirror: u_x, u_y even, u_z odd
    key = {tuple(np.round(p, 9)): i for i, p in enumerate(X)}
    j = np.array([key[tuple(np.round(p * [1, 1, -1], 9))] for p in X])
    scale = np.abs(u).max()
    assert np.max(np.abs(u[:, :2] - u[j, :2])) < 1e-6 * scale
    assert np.max(np.abs(u[:, 2] + u[j, 2])) < 1e-6 * scale


def test_fluid_work_equals_stored_energy_and_cavity_is_consistent():
    r = simulate(tube(), np.linspace(0, 25e3, 6), mesh="tiny", keep_model=True)
    # the follower pressure on the closed cavity is conservative: int p dV = elastic energy stored
    work = float(np.trapezoid(r.pressure_Pa, r.volume_m3))
    assert work == pytest.approx(measures.stored_energy(r.model), rel=2e-3)
    # the cavity measured on the bore equals the outer envelope minus the deformed wall
    x = measures.positions(r.model)
    cav = measures.cavity_volume(r.model, x)
    assert cav == pytest.approx(measures.outer_volume(r.model, x) - measures.solid_volume(r.model), rel=1e-4)


def _random_F(n=50, seed=3):
    rng = np.random.default_rng(seed)
    F = np.eye(3)[:, :, None, None] + 0.3 * rng.normal(size=(3, 3, 1, n))
    return F[:, :, :, np.linalg.det(np.moveaxis(F, (0, 1), (-2, -1)))[0] > 0.2]


@pytest.mark.parametrize(
    "model",
    [Ogden([MU], [2.0]), MooneyRivlin(MU / 2, 0.0), Yeoh([MU / 2, 0.0])],
    ids=["ogden-alpha2", "mooney-rivlin-C01-0", "yeoh-1-term"],
)
def test_material_models_reduce_to_neo_hookean(model):
    # Ogden (alpha = 2), Mooney-Rivlin (C01 = 0) and Yeoh (C20 = 0) are the neo-Hookean mu: the felupe
    # materials built from them give its isochoric stress and tangent (and so the same FEM answer)
    from actuator_design.fem.material import isochoric_umat

    F = _random_F()
    nh = isochoric_umat(NeoHookean(MU))
    um = isochoric_umat(model)
    assert np.allclose(um.gradient([F, None])[0], nh.gradient([F, None])[0], rtol=1e-9, atol=1e-6 * MU)
    assert np.allclose(um.hessian([F, None])[0], nh.hessian([F, None])[0], rtol=1e-9, atol=1e-6 * MU)


def test_ogden_convention_is_converted():
    # Ogden 1972 (mu_i, alpha_i) against felupe's 2 mu'_i / alpha_i^2 form with mu'_i = mu_i alpha_i / 2:
    # the uniaxial stress difference sigma_11 - sigma_22 (free of the pressure) equals elastomers' own
    from actuator_design.fem.material import isochoric_umat

    model = Ogden([0.63e6, 0.0012e6, -0.01e6], [1.3, 5.0, -2.0])  # Ogden's Treloar fit (1972)
    um = isochoric_umat(model)
    for lam in (1.2, 1.8, 3.0):
        F = np.diag([lam, lam**-0.5, lam**-0.5])[:, :, None, None]
        P = um.gradient([F, None])[0][:, :, 0, 0]
        sigma = P @ F[:, :, 0, 0].T  # J = 1
        expected = float(model.nominal_stress(lam, "uniaxial")) * lam
        assert sigma[0, 0] - sigma[1, 1] == pytest.approx(expected, rel=1e-7)


def test_small_pressure_limit_matches_the_hand_worked_closed_form():
    # linear theory, slender tube, inextensible fibers: theta = p pi r_o^3 L / (mu (3 + rho^2) I_layer);
    # the paper's tube at 2 kPa: 2e3*pi*5.12e-7*0.17/(0.5e6*5.56*1.056753e-8) = 5.4689e-4/2.93777e-2 = 0.018616
    d = tube()
    hand = 2e3 * math.pi * 0.008**3 * 0.17 / (MU * (3 + 1.6**2) * d.I_layer_m4)
    assert hand == pytest.approx(0.018616, rel=1e-4)
    from actuator_design.bending import layer_compliance

    assert bending_angle(d, 2e3, fem_correction=False) == pytest.approx(hand * (1 - layer_compliance(d)), rel=5e-3)
    # twice as slender (the end effects of the clamp and the stiff cap halve) with 100x stiffer yarn: the
    # FEM is within 3 % of it (measured 1.020: what remains is the end effect, O(r_o / L))
    long = tube(length_m=0.34, fiber_turns=480)
    hand_long = 2 * hand
    r = simulate(long, [2e3], mesh="coarse", fiber_modulus_Pa=100 * FIBER_MODULUS_PA)
    assert r.angle_rad[-1] == pytest.approx(hand_long, rel=0.03)
    # the Polygerinos-type balance without the wall compression, p Q L / (4 mu I), is 46 % short of it
    assert 2e3 * long.Q_m3 * 0.34 / (4 * MU * long.I_layer_m4) < 0.6 * r.angle_rad[-1]


def test_non_convergence_is_a_model_error_naming_the_pressure_reached(monkeypatch):
    # Newton stops converging above 10 kPa (as it does where a tube balloons): the ramp cuts back to its
    # smallest step and raises, naming the last pressure it reached; partial=True keeps what converged
    from felupe.mechanics import _step

    real = _step.newtonraphson

    def failing(items, **kw):
        if items[1].results.pressure > 10e3:
            raise fem.NewtonConvergenceError("forced")
        return real(items=items, **kw)

    monkeypatch.setattr(_step, "newtonraphson", failing)  # the Newton solve of felupe's Step
    d = tube()
    with pytest.raises(ModelError, match="beyond 10000 Pa.*reached 10000 Pa"):
        simulate(d, [10e3, 20e3], mesh="tiny")
    r = simulate(d, [10e3, 20e3], mesh="tiny", partial=True)
    assert not r.complete and r.stopped_at_Pa == pytest.approx(10e3)
    assert r.to_dict()["complete"] is False and len(r.to_dict()["points"]) == 1


def test_ramp_substeps_hit_every_output_pressure_in_equal_increments():
    from actuator_design.fem.stepping import substeps

    # 0 -> 25 kPa in 10 kPa at most: 3 increments of 8.33 kPa; 25 -> 30 kPa: one; the start first
    g = substeps(0.0, [25e3, 30e3], 10e3)
    assert g.tolist() == pytest.approx([0.0, 25e3 / 3, 50e3 / 3, 25e3, 30e3], rel=1e-12)
    assert g[3] == 25e3 and g[-1] == 30e3  # the outputs exactly, not to round-off
    assert substeps(2e3, [4e3], 10e3).tolist() == [2e3, 4e3]


def test_an_inverted_trial_is_cut_back_without_numpy_warnings(monkeypatch):
    # felupe's J**(-2/3) on an inverted element (J < 0) of a too-large trial is NaN with numpy's
    # "invalid value encountered in power" (the two lines the first `make demo` printed); the ramp cuts
    # that increment back, so the warning is noise and must not reach the user. The first linear solve here
    # evaluates that power as felupe does and fails, as an inverted element makes it.
    from actuator_design.fem import stepping

    real = stepping._solver
    calls = []

    def inverting(A, b):
        calls.append(1)
        if len(calls) == 1:
            np.power(np.array([-0.2]), -2 / 3)
            raise ValueError("non-finite tangent or residual (an element inverted)")
        return real(A, b)

    monkeypatch.setattr(stepping, "_solver", inverting)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        r = simulate(tube(), [0.0, 25e3], mesh="tiny")
    assert r.complete and r.angle_rad[-1] > 0 and len(calls) > 2


def test_bad_pressures_are_input_errors():
    with pytest.raises(InputError):
        simulate(tube(), [10e3, 5e3], mesh="tiny")
    with pytest.raises(InputError):
        simulate(tube(), [0.0], mesh="tiny")


def test_richardson_estimate_on_a_hand_case():
    # f(h) = 2 + 3 h^2 sampled at h = 1, 0.5, 0.25: limit 2, order 2
    est = richardson([1.0, 0.5, 0.25], [5.0, 2.75, 2.1875])
    assert est["limit"] == pytest.approx(2.0, abs=1e-9)
    assert est["order"] == pytest.approx(2.0, abs=1e-9)


def test_yarn_stiffness_by_hand():
    # Technora T-240 (assumed 0.45 mm, packing 0.75): EA = 70e9 * 0.75 * pi/4 * (0.45e-3)^2 = 8349.6 N
    from actuator_design.fem.fibers import ring_chords, yarn_axial_stiffness_N

    assert yarn_axial_stiffness_N(0.45e-3) == pytest.approx(8349.6, rel=1e-4)
    tm = tube_mesh(tube(fiber_turns=20), "tiny")
    cells, turns = ring_chords(tm)
    # 20 discrete rings, n_phi = 8 chords around the half model each, one turn per chord
    assert len(cells) == 20 * 8 and np.all(turns == 1.0)


def test_mesh_convergence_study_default_mesh_within_2_percent():
    # perf/bench_fem.py, PDMS 240 turns, angle at 200 kPa on the three meshes (h = (V/cells)^(1/3)),
    # computed once and stored: felupe 11.3.0, 2026-12-18
    h = [2.436e-3, 1.682e-3, 1.215e-3]
    angle = [140.889, 142.445, 142.630]
    est = richardson(h, angle)
    assert est["monotone"] and est["limit"] == pytest.approx(142.665, abs=0.01)
    assert abs(angle[1] / est["limit"] - 1) < 0.02  # default: -0.15 %
    assert abs(angle[0] / est["limit"] - 1) < 0.02  # coarse (the reference set's mesh): -1.24 %
