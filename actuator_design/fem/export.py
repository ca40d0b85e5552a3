"""Deformed FEM meshes for ParaView through meshio: one VTU of the last state, an XDMF time series of all
(XML data inline, one self-contained file).

Cells are the hexahedra of :mod:`.mesh` (half model, z >= 0; mirror it in ParaView with the Reflect filter
about z). Point data: ``displacement_m`` (m). Cell data: ``max_principal_stretch`` (-), the largest
principal stretch at the cell centre. The XDMF "time" is the pressure in kPa.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hea_core.errors import InputError


def _cell_stretch(fm, u):
    """Largest principal stretch per cell of the whole mesh (mean over its quadrature points)."""
    old = fm.field[0].values.copy()
    fm.field[0].values[:] = u
    out = np.empty(fm.tmesh.n_cells)
    masks = [~fm.tmesh.cap_cells, fm.tmesh.cap_cells]
    for body, m in zip(fm.solids, masks):
        body.field.link(fm.field)
        F = body.field.extract()[0]  # (3, 3, q, cells)
        C = np.einsum("kiqc,kjqc->qcij", F, F)
        out[m] = np.sqrt(np.linalg.eigvalsh(C)[..., -1]).mean(axis=0)
    fm.field[0].values[:] = old
    return out


def write_vtu(path, fm, u, pressure_Pa=None) -> Path:
    """The deformed mesh at displacement ``u`` (points x 3, m) as VTU (reference coordinates + data)."""
    import meshio

    path = Path(path)
    if path.suffix.lower() != ".vtu":
        raise InputError("expected a .vtu file name", file=path)
    from hea_core.atomic import atomic_path

    X = np.asarray(fm.tmesh.mesh.points)
    cells = [(fm.tmesh.mesh.cell_type, np.asarray(fm.tmesh.mesh.cells))]  # hexahedron or hexahedron20
    m = meshio.Mesh(
        X,
        cells,
        point_data={"displacement_m": np.asarray(u)},
        cell_data={"max_principal_stretch": [_cell_stretch(fm, u)]},
        field_data={} if pressure_Pa is None else {"pressure_Pa": np.array([float(pressure_Pa)])},
    )
    with atomic_path(path) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    return path


def write_xdmf(path, fm, states) -> Path:
    """XDMF time series of ``states`` = [(pressure_Pa, u), ...] (time = pressure in kPa)."""
    import meshio

    path = Path(path)
    if path.suffix.lower() != ".xdmf":
        raise InputError("expected a .xdmf file name", file=path)
    X = np.asarray(fm.tmesh.mesh.points)
    cells = [(fm.tmesh.mesh.cell_type, np.asarray(fm.tmesh.mesh.cells))]  # hexahedron or hexahedron20
    from hea_core.atomic import atomic_path

    # XML (inline) data: one self-contained file, no HDF5 library needed (the meshes here are small)
    with atomic_path(path) as tmp:
        with meshio.xdmf.TimeSeriesWriter(tmp, data_format="XML") as w:
            w.write_points_cells(X, cells)
            for p, u in states:
                w.write_data(
                    float(p) / 1e3,
                    point_data={"displacement_m": np.asarray(u)},
                    cell_data={"max_principal_stretch": [_cell_stretch(fm, u)]},
                )
    return path
