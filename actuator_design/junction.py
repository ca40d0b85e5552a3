"""Where a bending segment meets an extending one: the end zone of the axial fibre, a FEM correction.

In a uniform tube the strain-limiting fibre is held at both ends, by the clamp at the base and by the cap at
the tip; the FEM factor of :mod:`actuator_design.calibration` already carries those two ends. A bending
segment beside an extending segment has a **free fibre end** there: the fibre takes up its tension over an
end zone (Saint-Venant: a length of the order of the section, since the yarn is ~260 times stiffer in
tension than the wall section, ``E_f A_f / (mu0 r_o^2)``), and the section at the junction must also match
the neighbour's axial stretch. The segment then bends as if shorter::

    t_i = kappa_i (L_i - r_o [n_prox delta_prox(p/mu0) + n_dist delta_dist(p/mu0)])

with n_prox, n_dist = 1 where the segment's proximal (base side) or distal (tip side) neighbour is an
extending segment (0 at the clamp, the cap, or another bending segment, where the fibre runs on). The losses
delta (in units of r_o, at most the segment's length) are tabulated from FEM runs of two calibration tubes
(the paper's section and length, PDMS, one bending and one extending half, in either order:
``scripts/make_fem_segments.py`` writes ``data/design/fem_segments.csv`` with its provenance) as
``delta = (1 - t_FEM / (kappa L_i)) L_i / r_o``, interpolated linearly in p/mu0 and clamped at the table's
ends. Like the FEM factor it applies only where the calibration does (:func:`actuator_design.calibration.
applies`, the whole tube); the held-out segmented FEM points of ``hea design validate`` check it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

FILE = ("design", "fem_segments.csv")


@lru_cache(maxsize=1)
def table():
    """``(p_over_mu0 (n,), delta_proximal (n,), delta_distal (n,), meta)`` or None without the file."""
    from hea_core.paths import data_path

    path = data_path(*FILE)
    if not path.exists():  # pragma: no cover - the file ships with the package
        return None
    meta, rows = {}, []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            k, _, v = line[1:].partition(":")
            if v:
                meta[k.strip()] = v.strip()
        elif line.strip() and not line.startswith("p_over_mu0"):
            rows.append([float(x) for x in line.split(",")[:3]])
    a = np.asarray(rows)
    return a[:, 0], a[:, 1], a[:, 2], meta


def end_loss(p_over_mu0, proximal: bool, distal: bool):
    """The bending length lost to free fibre ends, in units of r_o (-), at p/mu0 (module docstring)."""
    x = np.asarray(p_over_mu0, float)
    t = table()
    if t is None or not (proximal or distal):
        return np.zeros(x.shape)
    q, dp, dd = t[:3]
    return (np.interp(x, q, dp) if proximal else 0.0) + (np.interp(x, q, dd) if distal else 0.0)


def free_ends(segments, i) -> tuple[bool, bool]:
    """(proximal, distal): whether bending segment ``i``'s fibre ends next to an extending segment."""
    prox = i > 0 and not segments[i - 1].bending
    dist = i + 1 < len(segments) and not segments[i + 1].bending
    return prox, dist


def lost_length(design, i, p_over_mu0, calibrated: bool):
    """Bending length (m) segment ``i`` of ``design`` loses to its free fibre ends at p/mu0: ``r_o`` times
    :func:`end_loss`, at most the segment's length; 0 where the FEM calibration does not apply."""
    x = np.asarray(p_over_mu0, float)
    if not calibrated:
        return np.zeros(x.shape)
    return np.minimum(end_loss(x, *free_ends(design.segments, i)) * design.r_out_m, design.segments[i].length_m)
