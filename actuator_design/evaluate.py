"""A design's responses at pressures: bending angle, tip pose, blocked force, fill volume, largest stretch.

One call for any design, uniform or segmented (:class:`actuator_design.geometry.Segment`). The bore pressure
is the same in every segment, and the moment (bending) or force (extension) a cross-section must carry is
the pressure on the closed cavity beyond it, which depends only on the section there, not on the segments
distal to it. So each segment takes its own free response:

- **bending** (with the axial fibre): uniform curvature ``kappa_i`` from the moment balance of
  :func:`actuator_design.bending.solve`, with the segment's pitch. The FEM factor of
  :mod:`actuator_design.calibration` applies where the *whole tube* has the calibrated section and
  slenderness, read at the segment's pitch (turns ``N_i L / L_i``: the turn count of the calibrated tube at
  that pitch); this is an assumption the FEM of segmented tubes checks (``hea design validate``). Angle
  ``t_i = kappa_i L_i``, less the end zone dL of a fibre end that meets an extending segment
  (:mod:`actuator_design.junction`, applied with the FEM factor); added volume the solve's over the whole
  ``L_i``: the zone takes about as much volume as it would bent (measured against the segmented FEM set:
  volume within 3.2 % this way; taking the lost length's bending volume out gave 10 %, filling it as an
  extending segment 4.2 %).
- **extending** (no axial fibre): axial stretch ``lambda_i`` of :func:`actuator_design.extension.extend`,
  less the end zone where the clamp (first segment) or the cap (last segment) holds its end.

Tip pose: piecewise constant curvature plus extension (:func:`actuator_design.kinematics.pose_from_segments`)
of the layer line (the tip frame of CONTRIBUTING.md): bending segments are arcs of their length L_i (the
layer is inextensible), extending segments straight pieces of length ``lambda_i L_i``.

Blocked force (the tube held straight by a stop at the tip, pushing along -y): for a uniform tube the moment
balance of :mod:`actuator_design.force`, ``F = (M_p + M_q - M_w(0)) / L``, the design file's
``blocked_force_N``; for segments in series the elastica's point stop holding the tip at y = 0
(:func:`actuator_design.elastica.stop_force`; why, in :mod:`actuator_design.force`). A tube without a
bending segment pushes no tip sideways: 0.

Largest wall stretch (for the strength margin against the elongation at break): the largest principal
stretch in the wall, over the segments, of the model's fields: the axial stretch of the fibre farthest from
the layer ``1 + 2 kappa lambda_2 r_o`` (extending: lambda), or the mid-span ballooning ``1 + eps_mid``
between sparse turns (:mod:`actuator_design.turns`), whichever is larger. The held tube's hoop stretch at the
bore (:mod:`actuator_design.wall`: ``lambda_theta(r_i)^2 = (lambda_2^2 r_o^2 - (r_o^2 - r_i^2)/lambda_a) /
r_i^2``) is never the larger: at small strain it is ``1 + (r_o^2 - r_i^2)/(2 r_i^2) eps_a``, 0.78 eps_a for
the paper's section, against the far fibre's ``2 kappa r_o`` > eps_a, and it stays below r_o / r_i = 1.6.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actuator_design.bending import BALLOONING, NO_BENDING, OVERSTRETCH, STATUS_NAMES
from actuator_design.elastica import stop_force
from actuator_design.free_segments import free_segments
from actuator_design.kinematics import pose_from_segments


@dataclass
class Response:
    """Responses at each pressure (arrays of the pressure's shape; ``segment_*`` have a leading segment axis).

    ``volume_m3`` is the volume added over the unpressurised bore, the fill volume dV the drive pumps in (its
    p(V); the sweep's "fill volume"); ``water_volume_m3`` the water in the bore at that pressure, ``V0 + dV``.
    ``status`` is the worst segment's code of
    :data:`actuator_design.bending.STATUS_NAMES`; :attr:`ok` is False where some segment is outside the model.
    """

    pressure_Pa: np.ndarray
    angle_rad: np.ndarray  # total bending angle: the tip tangent's angle, = tip_theta_rad
    tip_x_m: np.ndarray
    tip_y_m: np.ndarray
    tip_theta_rad: np.ndarray
    blocked_force_N: np.ndarray
    volume_m3: np.ndarray
    water_volume_m3: np.ndarray
    max_stretch: np.ndarray
    status: np.ndarray
    segment_angle_rad: np.ndarray  # (n_seg, ...)
    segment_stretch: np.ndarray  # (n_seg, ...) axial stretch of the layer line: 1 bending, lambda extending
    segment_length_m: np.ndarray  # (n_seg, ...) current length of the layer line
    calibrated: bool
    #: (n_seg, ...) curvature of each bending segment before the fibre's end zones (0 for extending ones)
    segment_curvature_1_per_m: np.ndarray = None

    @property
    def ok(self) -> np.ndarray:
        return (self.status != OVERSTRETCH) & (self.status != BALLOONING)

    def to_dict(self) -> dict:
        """Lists with units in the keys (``angle_deg`` added), status names."""
        out = {
            k: np.asarray(getattr(self, k)).tolist()
            for k in (
                "pressure_Pa",
                "angle_rad",
                "tip_x_m",
                "tip_y_m",
                "tip_theta_rad",
                "blocked_force_N",
                "volume_m3",
                "water_volume_m3",
                "max_stretch",
                "segment_angle_rad",
                "segment_stretch",
            )
        }
        out["angle_deg"] = np.degrees(self.angle_rad).tolist()
        out["status"] = np.vectorize(STATUS_NAMES.get, otypes=[object])(self.status).tolist()
        out["fem_calibrated"] = bool(self.calibrated)
        return out


def evaluate(design, pressure_Pa, model=None, fem_correction=True, force=True) -> Response:
    """Responses of ``design`` at ``pressure_Pa`` (Pa, >= 0, any shape); see the module docstring.

    A status per point instead of raising (an optimiser reads :attr:`Response.ok`); ``model`` overrides the
    design's material model, ``fem_correction=False`` gives the closed forms alone. ``force=False`` leaves
    the blocked force of a tube with a bending segment out (``blocked_force_N`` None): a segmented tube's
    is an elastica solve, which a caller without a force target need not pay for.
    """
    model = design.model() if model is None else model
    p = np.asarray(pressure_Pa, float)
    fs = free_segments(design, p, model, fem_correction)
    angles, lengths = fs.angle_rad, fs.length_m
    x, y, th = pose_from_segments(lengths, angles)
    dV = np.sum(fs.volume_m3, axis=0)
    if fs.moment_Nm is None:  # no bending segment: no tip pushed sideways
        force_N = np.zeros(p.shape)
    elif not force:
        force_N = None
    elif design.uniform:
        force_N = fs.moment_Nm / design.length_m
    else:
        force_N = stop_force(design, p.ravel(), 0.0, 0.0, model, fem_correction)[0].reshape(p.shape)
    status = np.max(fs.status, axis=0)
    # a bending tube whose every bending segment stays straight is "no bending"; extension alone is not
    status = np.where((status == NO_BENDING) & np.any(angles > 0, axis=0), 0, status)
    return Response(
        p,
        np.asarray(th, float),
        np.asarray(x, float),
        np.asarray(y, float),
        np.asarray(th, float),
        None if force_N is None else np.asarray(force_N, float),
        dV,
        design.bore_volume_m3 + dV,
        np.max(fs.max_stretch, axis=0),
        status.astype(int),
        angles,
        fs.stretch,
        lengths,
        fs.calibrated,
        fs.curvature_1_per_m,
    )
