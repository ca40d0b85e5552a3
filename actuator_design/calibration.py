"""The FEM correction of the reduced model: factors on curvature and volume, calibrated on FEM runs.

The closed-form moment balance of :mod:`actuator_design.bending` (with the wall-compression moment and the
thick-wall factor) leaves out what only the FEM of :mod:`actuator_design.fem` resolves: ballooning between
few turns at large strain, the wall's non-uniform stretch through its thickness at large strain, the cap's
bulge. Their net effect is tabulated as

    c_kappa(N, p/mu0) = kappa_FEM / kappa_closed,      c_V(N, p/mu0) = dV_FEM / dV_kin(kappa_FEM)

(dV_kin: the closed form's kinematic volume, :func:`actuator_design.kinematics.added_bore_volume`, at the
FEM's curvature; the reduced model evaluates it at its corrected curvature and multiplies by c_V)

from FEM ramps of the paper's tube (neo-Hookean wall, so the FEM depends on p/mu0 only: tested) at several
turn counts, written by ``scripts/make_fem_calibration.py`` to ``data/design/fem_calibration.csv`` with
its provenance (mesh, felupe version, inputs) in the header. Interpolation is linear in ln N and in
p/mu0, clamped at the table's edges (the first FEM pressure's factor is used down to p = 0, where the
closed form is exact to first order anyway).

The factors apply to the geometry they were computed for: the paper's section (r_o / r_i = 1.6) and
slenderness (L / r_o = 21.25), within :data:`GEOMETRY_TOL`; :func:`applies` says whether a design is
inside. For other materials models than neo-Hookean the factor is read at p/mu0 (an approximation; the
agreement table of ``hea design validate`` shows how far it holds).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: relative tolerance on r_o/r_i and L/r_o for the calibration to apply
GEOMETRY_TOL = 0.01
FILE = ("design", "fem_calibration.csv")


@lru_cache(maxsize=1)
def table():
    """``(turns (n_N,), p_over_mu (n_q,), c_kappa (n_N, n_q), c_volume (n_N, n_q), meta dict)`` or None."""
    from hea_core.paths import data_path

    try:
        path = data_path(*FILE)
    except Exception:  # pragma: no cover - the file ships with the package
        return None
    if not path.exists():
        return None
    meta = {}
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            k, _, v = line[1:].partition(":")
            if v:
                meta[k.strip()] = v.strip()
            continue
        if not line.strip() or line.startswith("fiber_turns"):
            continue
        rows.append([float(x) for x in line.split(",")[:4]])
    a = np.asarray(rows)
    turns = np.unique(a[:, 0])
    q = np.unique(a[:, 1])
    ck = np.full((turns.size, q.size), np.nan)
    cv = np.full((turns.size, q.size), np.nan)
    for n, x, k, v in a:
        i, j = np.searchsorted(turns, n), np.searchsorted(q, x)
        ck[i, j], cv[i, j] = k, v
    # a turn count whose FEM stopped early keeps its last factor to the table's end (flagged by the sweep)
    for arr in (ck, cv):
        for i in range(arr.shape[0]):
            row = arr[i]
            good = np.isfinite(row)
            if good.any():
                last = np.flatnonzero(good)[-1]
                row[last + 1 :] = row[last]
                first = np.flatnonzero(good)[0]
                row[:first] = row[first]
    meta["r_out_over_r_in"] = float(meta.get("r_out_over_r_in", 1.6))
    meta["length_over_r_out"] = float(meta.get("length_over_r_out", 21.25))
    return turns, q, ck, cv, meta


def applies(design) -> bool:
    """True when the design's section and slenderness are the calibrated ones (within GEOMETRY_TOL)."""
    t = table()
    if t is None:
        return False
    meta = t[4]
    a = design.r_out_m / design.r_in_m
    b = design.length_m / design.r_out_m
    return (
        abs(a / meta["r_out_over_r_in"] - 1.0) <= GEOMETRY_TOL
        and abs(b / meta["length_over_r_out"] - 1.0) <= GEOMETRY_TOL
    )


def factors(fiber_turns, p_over_mu):
    """``(c_kappa, c_volume)`` at turns N and p/mu0 (broadcast), bilinear in (ln N, p/mu0), clamped.
    N = 0 (no turns) takes the smallest calibrated N's factors."""
    t = table()
    n, x = np.broadcast_arrays(np.asarray(fiber_turns, float), np.asarray(p_over_mu, float))
    if t is None:
        return np.ones(n.shape), np.ones(n.shape)
    turns, q, ck, cv = t[:4]
    ln = np.log(np.clip(n, turns[0], turns[-1]))
    lt = np.log(turns)
    xc = np.clip(x, q[0], q[-1])
    i = np.clip(np.searchsorted(lt, ln, side="right") - 1, 0, max(lt.size - 2, 0))
    j = np.clip(np.searchsorted(q, xc, side="right") - 1, 0, max(q.size - 2, 0))
    if lt.size == 1:
        wi = np.zeros_like(ln)
        i1 = i
    else:
        wi = (ln - lt[i]) / (lt[i + 1] - lt[i])
        i1 = i + 1
    if q.size == 1:
        wj = np.zeros_like(xc)
        j1 = j
    else:
        wj = (xc - q[j]) / (q[j + 1] - q[j])
        j1 = j + 1

    def bil(c):
        return (1 - wi) * ((1 - wj) * c[i, j] + wj * c[i, j1]) + wi * ((1 - wj) * c[i1, j] + wj * c[i1, j1])

    return bil(ck), bil(cv)


def provenance() -> dict:
    """The calibration file's header (mesh, felupe version, inputs), or {} without a table."""
    t = table()
    return {} if t is None else {k: v for k, v in t[4].items()}


#: the coarse calibration mesh against the mesh-converged FEM (``scripts/make_fem_mesh_convergence.py``)
MESH_FILE = ("design", "fem_mesh_convergence.csv")


@lru_cache(maxsize=1)
def mesh_convergence():
    """``(p_over_mu0 (n,), angle_error (n,), volume_error (n,), meta dict)`` of the calibration's mesh, or None.

    The errors are the coarse mesh's angle and added volume over their Richardson limit from the coarse,
    default and fine meshes, minus 1 (PDMS, 240 turns, free bending; ``data/design/fem_mesh_convergence.csv``).
    The factors of :func:`factors` were taken on the coarse mesh, so the reduced model inherits these errors:
    its volume is low (stiff) by about ``volume_error`` and its compliance ``p / dV`` high by as much. They are
    carried and stated (:func:`volume_mesh_error`, the reports), not corrected: one design's convergence is
    measured, not every turn count's.
    """
    from hea_core.paths import data_path

    path = data_path(*MESH_FILE)
    if not path.exists():  # pragma: no cover - the file ships with the package
        return None
    import pandas as pd

    meta = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        k, _, v = line[1:].partition(":")
        if v:
            meta[k.strip()] = v.strip()
    df = pd.read_csv(path, comment="#").sort_values("p_over_mu0")
    return (
        df["p_over_mu0"].to_numpy(),
        df["coarse_angle_rad_error"].to_numpy(),
        df["coarse_volume_m3_error"].to_numpy(),
        meta,
    )


def volume_mesh_error(p_over_mu):
    """Relative error of the FEM-corrected volume at p/mu0 inherited from the calibration mesh (negative: the
    model's volume is low), linear in p/mu0 and clamped to the measured range; nan without the table.

    Examples
    --------
    >>> -0.06 < float(volume_mesh_error(0.4)) < -0.03
    True
    """
    t = mesh_convergence()
    x = np.asarray(p_over_mu, float)
    if t is None:
        return np.full(x.shape, np.nan)
    return np.interp(x, t[0], t[2])
