"""Tip payload when no design table covers the mass: the elastica of :mod:`actuator_design.elastica`.

The tube bends about its inextensible strain-limiting layer (not its centroid: the layer's second moment
of area is about 3.9 times the centroid's for the paper's 8/5 mm tube, and the hoop turns hold the wall in
plane strain), and it carries its own weight (wall, water and cap, about 37 g over 170 mm for the paper's
PDMS tube) besides the payload. :func:`actuator_design.elastica.shapes` solves exactly that (planar
elastica of the pressurised tube with dead loads, shooting on the base moment); this module only puts
its answers on the drive's pressure grid.

* With a design (:func:`direct_table`): the design's tube at the design's pressures, with the payload.
* Without one (:func:`delta_table`, the paper's actuator): the unloaded tip map is the assumed linear
  angle map (:func:`control.models.actuator.paper_actuator`), not a model, so the payload's *effect* is taken
  from the elastica and added to it. For each grid pressure the elastica pressure ``q`` whose unloaded
  (self-weight only) tip angle equals the assumed angle is found, and::

      pose_loaded(p) = pose_assumed(p) + [pose(q, m) - pose(q, 0)]          (angle, x, y; self-weight in both)

  so the map is the assumed one at ``m = 0`` and the elastica's deflection under ``m`` is added. Assumed
  angles beyond the tube model's range use the deflection at the range's end.

Small-load check (tests): 10 g on the unpressurised tube drops the tip by ``F L^3 / (3 B)`` with ``B`` the
wall's bending stiffness about the layer, ``mu0 (3 + rho^2) I_layer / ((1 - delta) c_kappa)`` for a
neo-Hookean wall held by the turns without winding stiffening (the section law of
:mod:`actuator_design.bending`): 5.34 mm for PDMS; the tube's own weight makes it 5.22 mm.
"""

from __future__ import annotations

import functools

import numpy as np

from actuator_design.elastica import shapes
from actuator_design.geometry import Design
from hea_core.errors import ModelError

#: pressure grid of the tube model used to map assumed angles to elastica pressures (Pa)
MODEL_GRID_PA = np.linspace(0.0, 600e3, 31)


def _poses(tube: Design, pressures_Pa, mass_kg: float, gravity):
    out, ok = shapes(tube, pressures_Pa, mass_kg, gravity=gravity, self_weight=True)
    ang = np.array([s.angle_rad if s is not None else np.nan for s in out])
    x = np.array([s.tip_x_m if s is not None else np.nan for s in out])
    y = np.array([s.tip_y_m if s is not None else np.nan for s in out])
    return ang, x, y, ok


def direct_table(tube: Design, pressures_Pa, mass_kg: float, gravity=(0.0, -1.0)):
    """(pressure_Pa, angle_rad, tip_x_m, tip_y_m) of ``tube`` carrying ``mass_kg`` at its tip, on the given
    pressures where an equilibrium exists (others dropped)."""
    p = np.asarray(pressures_Pa, dtype=float)
    ang, x, y, ok = _poses(tube, p, float(mass_kg), tuple(gravity))
    if ok.sum() < 2:
        raise ModelError(f"the elastica has no planar equilibrium with {mass_kg * 1e3:g} g at the tip")
    return p[ok], ang[ok], x[ok], y[ok]


def _deflection(tube: Design, mass_kg: float, gravity: tuple):
    # Design compares its geometry, not its material model: key the memo on both
    model = tube.model()
    key = (type(model).__name__, tuple(float(v) for v in np.ravel(model.to_vector())))
    return _deflection_memo(tube, key, mass_kg, gravity)


@functools.lru_cache(maxsize=32)
def _deflection_memo(tube: Design, _model_key, mass_kg: float, gravity: tuple):
    ang0, x0, y0, ok0 = _poses(tube, MODEL_GRID_PA, 0.0, gravity)
    ang1, x1, y1, ok1 = _poses(tube, MODEL_GRID_PA, mass_kg, gravity)
    ok = ok0 & ok1
    # the unloaded angle must rise with pressure for the inverse map
    ok &= np.concatenate([[True], np.diff(np.where(ok, ang0, -np.inf)) > 0])
    if ok.sum() < 2:
        raise ModelError(f"the elastica of the paper's tube has no equilibrium with {mass_kg * 1e3:g} g at the tip")
    return ang0[ok], ang1[ok] - ang0[ok], x1[ok] - x0[ok], y1[ok] - y0[ok]


def delta_table(tube: Design, angle_rad, tip_x_m, tip_y_m, mass_kg: float, gravity=(0.0, -1.0)):
    """The assumed unloaded poses plus the elastica's deflection under ``mass_kg`` (module docstring);
    returns (angle_rad, tip_x_m, tip_y_m) on the same grid."""
    free_angle, d_ang, d_x, d_y = _deflection(tube, float(mass_kg), tuple(float(g) for g in gravity))
    a = np.asarray(angle_rad, dtype=float)
    # np.interp holds the end values: assumed angles beyond the model's range use the end deflection
    return (
        a + np.interp(a, free_angle, d_ang),
        np.asarray(tip_x_m, dtype=float) + np.interp(a, free_angle, d_x),
        np.asarray(tip_y_m, dtype=float) + np.interp(a, free_angle, d_y),
    )
