"""Nonlinear finite-element reference of the fiber-reinforced tube, on felupe (one concept a file).

- :mod:`~actuator_design.fem.mesh` hexahedral half model of the ``Design`` (tube, cap), ring rows at the
  turns or lumped (dense-winding limit), point sets
- :mod:`~actuator_design.fem.material` the ``elastomers`` model as felupe's isochoric energy; bulk modulus
- :mod:`~actuator_design.fem.fibers` Technora rings and strain-limiting layer as trusses
- :mod:`~actuator_design.fem.model` the felupe items: three-field wall, stiff cap, follower pressure,
  supports, the tip stop
- :mod:`~actuator_design.fem.stepping` the pressure ramp on felupe's Step, Job and cut-back
- :mod:`~actuator_design.fem.measures` tip angle and position, centreline, cavity volume, stretches, bulge,
  stop reaction, stored energy
- :mod:`~actuator_design.fem.simulate` ``simulate(design, pressures_Pa, mesh=...) -> FemResult`` (JSON)
- :mod:`~actuator_design.fem.export` VTU / XDMF through meshio
- :mod:`~actuator_design.fem.exact` exact plane-strain inflation of a neo-Hookean tube (verification)
- :mod:`~actuator_design.fem.convergence` Richardson extrapolation over three meshes
- :mod:`~actuator_design.fem.sweep` turns x material x pressure sweeps, cached by input hash, on Dask

Verification (tests): exact large-strain inflation within 0.6 %, no volumetric locking (the
displacement-only element is 2x too stiff at the same bulk modulus), small-pressure limit against the
hand-worked closed form, p/mu invariance, mirror symmetry against the full model, fluid work = stored
energy, cavity = outer envelope - wall, zero load.

felupe and tensortrax are GPL-3.0 and an optional extra (``pip install 'hea-toolkit[fem]'``, README,
Licence): the rest of the toolkit runs without them (the FEM-derived tables it uses are bundled data), and
only this package imports them, through :func:`require_felupe`.
"""

from __future__ import annotations

import importlib.util

from hea_core.errors import InputError

#: the extra that installs felupe and tensortrax
EXTRA = "hea-toolkit[fem]"


def available() -> bool:
    """Whether felupe is installed (the ``fem`` extra)."""
    return importlib.util.find_spec("felupe") is not None


def require_felupe():
    """The felupe module; without it an :class:`~hea_core.errors.InputError` naming the extra to install
    (the CLI's one-line error, exit 2)."""
    try:
        import felupe
    except ImportError:
        raise InputError(
            f"the FEM needs felupe (GPL-3.0), an optional extra not installed here: pip install '{EXTRA}'",
            column="fem",
        ) from None
    return felupe
