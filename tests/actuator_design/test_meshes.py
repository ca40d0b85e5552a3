"""Mesh checks: watertight parts, bore volume within 1 %, bent wall volume within 1 %."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actuator_design.elastica import shape
from actuator_design.geometry import Design
from actuator_design.meshes import (
    actuator_meshes,
    bend,
    bore_mesh,
    check_meshes,
    export,
    helix_mesh,
    mould_meshes,
    tube_mesh,
)
from elastomers.hyperelastic import NeoHookean
from hea_core.errors import InputError

D = Design(material_model=NeoHookean(0.5e6), fiber_turns=40)


def test_tube_and_bore_checks():
    c = check_meshes(D, theta=1.2)
    assert c["tube_watertight"] and c["bore_watertight"] and c["bent_watertight"]
    assert abs(c["bore_volume_rel_error"]) < 0.01
    assert abs(c["wall_volume_rel_error"]) < 0.01
    assert abs(c["bent_wall_volume_change"]) < 0.01
    assert c["ok"]


def test_tube_volume_is_polygon_exact():
    # a 96-gon of circumradius r has area (n/2) r^2 sin(2 pi/n): the mesh volume must match that exactly
    n = 96
    f = n / 2 * math.sin(2 * math.pi / n) / math.pi
    t = tube_mesh(D, sides=n)
    exact = f * math.pi * (D.r_out_m**2 * (D.length_m + D.cap_length_m) - D.r_in_m**2 * D.length_m)
    assert t.volume == pytest.approx(exact, rel=1e-9)
    assert bore_mesh(D, sides=n).volume == pytest.approx(f * D.bore_volume_m3, rel=1e-9)


def test_helix_turns_and_mould():
    h = helix_mesh(D)
    assert h.is_watertight
    # the yarn's length is N turns of the helix: volume = area x length within the sweep's discretisation
    r = D.r_out_m + D.fiber_diameter_m / 2
    length = math.hypot(2 * math.pi * r * 40, D.length_m - D.fiber_diameter_m)
    a = math.pi * (0.98 * D.fiber_diameter_m / 2) ** 2 * (8 / (2 * math.pi) * math.sin(2 * math.pi / 8))
    assert h.volume == pytest.approx(a * length, rel=0.02)
    assert helix_mesh(D.replace(fiber_turns=0)) is None
    parts = mould_meshes(D)
    for m in parts.values():
        assert m.is_watertight and m.is_winding_consistent and m.volume > 0
    # the two halves mirror each other and together leave a cylinder of radius r_o over L
    W = D.r_out_m + 0.006
    assert parts["mould_top"].volume == pytest.approx(parts["mould_bottom"].volume, rel=1e-12)
    assert parts["mould_top"].volume == pytest.approx((2 * W * W - math.pi * D.r_out_m**2 / 2) * D.length_m, rel=1e-3)


def test_bent_tip_follows_kinematics():
    theta = 1.0
    t = bend(tube_mesh(D), D, theta)
    # the layer's tip point (x=L, y=r_o, z=0) goes to (0, r_o) + arc(theta)
    L, ro = D.length_m, D.r_out_m
    tip = np.array([L * math.sin(theta) / theta, ro + L * (1 - math.cos(theta)) / theta, 0.0])
    d = np.linalg.norm(t.vertices - tip, axis=1)
    assert d.min() < 1e-9


def test_elastica_bend_and_export(tmp_path):
    sh = shape(D, 1.5e5, 0.01)
    parts = actuator_meshes(D, shape=sh)
    assert parts["tube"].is_watertight
    for ext in ("stl", "glb", "ply", "obj"):
        out = export(parts, tmp_path / f"a.{ext}")
        assert out[0].stat().st_size > 1000
    with pytest.raises(InputError):
        export(parts, tmp_path / "a.step")
    with pytest.raises(InputError):
        bend(parts["tube"], D)
