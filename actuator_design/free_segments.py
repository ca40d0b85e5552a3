"""Each segment's free response at pressures: the per-segment half of :func:`actuator_design.evaluate.evaluate`.

The bore pressure is the same in every segment and the moment (bending) or force (extension) a section
carries is the pressure on the closed cavity beyond it, so each segment of a tube in series takes its own
free response (the equations are in :mod:`actuator_design.evaluate`'s docstring): a bending segment the
moment balance of :func:`actuator_design.bending.solve` at its pitch on the whole tube (turns
``N_i L / L_i``), less the fibre's end zones (:func:`actuator_design.junction.lost_length`); an extending one
the axial balance of :func:`actuator_design.extension.extend`, the clamp holding the first segment's base and
the cap the last one's tip. Both :func:`~actuator_design.evaluate.evaluate` and the elastica of segments
(:mod:`actuator_design.elastica`) read it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.bending import solve
from actuator_design.extension import extend
from actuator_design.junction import lost_length


@dataclass
class FreeSegments:
    """Per segment (leading axis) at each pressure: angle (rad), current length (m), axial stretch of the
    layer line (1 bending), added volume (m^3), status code, largest wall stretch, curvature before the end
    zones (1/m; 0 extending); the net pressure moment at the first bending segment's base (N m, None
    without one) and that segment's index; whether the FEM calibration applied."""

    angle_rad: np.ndarray
    length_m: np.ndarray
    stretch: np.ndarray
    volume_m3: np.ndarray
    status: np.ndarray
    max_stretch: np.ndarray
    curvature_1_per_m: np.ndarray
    moment_Nm: np.ndarray | None
    first_bending: int | None
    calibrated: bool


def free_segments(design, p, model, fem_correction=True) -> FreeSegments:
    """The free response of each of ``design``'s segments at pressures ``p`` (Pa, array; module docstring)."""
    L = design.length_m
    uniform = design.replace(segments=(), length_m=L, fiber_turns=design.fiber_turns)
    angles, stretch, lengths, vols, stats, stretch_max, kappas = [], [], [], [], [], [], []
    moment, first = None, None
    calibrated = False
    ro = design.r_out_m
    for i, seg in enumerate(design.segments):
        if seg.bending:
            n_eq = seg.fiber_turns * L / seg.length_m
            sol = solve(uniform, p, fiber_turns=n_eq, model=model, fem_correction=fem_correction)
            calibrated = calibrated or sol.calibrated
            k, l2 = sol.kappa_1_per_m, sol.lam2
            lost = lost_length(design, i, p / model.mu0, sol.calibrated)
            kappas.append(k)
            angles.append(k * (seg.length_m - lost))
            lengths.append(np.full(p.shape, seg.length_m))
            stretch.append(np.ones(p.shape))
            vols.append(sol.volume_m3 * seg.length_m / L)
            stats.append(sol.status)
            stretch_max.append(np.maximum(1.0 + 2.0 * k * l2 * ro, 1.0 + sol.hoop_strain_mid))
            if moment is None:
                moment = np.maximum(sol.pressure_moment_Nm - sol.wall_moment_straight_Nm, 0.0)
                first = i
        else:
            # the clamp holds the first segment's base, the cap the last one's tip
            bonded = int(i == 0) + int(i == len(design.segments) - 1)
            ext = extend(design, seg.length_m, seg.fiber_turns, p, model, bonded_ends=bonded)
            kappas.append(np.zeros(p.shape))
            angles.append(np.zeros(p.shape))
            stretch.append(ext.mean_stretch)
            lengths.append(ext.mean_stretch * seg.length_m)
            vols.append(ext.volume_m3)
            stats.append(ext.status)
            stretch_max.append(np.maximum(ext.stretch, 1.0 + ext.hoop_strain_mid))
    return FreeSegments(
        np.array(angles),
        np.array(lengths),
        np.array(stretch),
        np.array(vols),
        np.array(stats),
        np.array(stretch_max),
        np.array(kappas),
        moment,
        first,
        calibrated,
    )
