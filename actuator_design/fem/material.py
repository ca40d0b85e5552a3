"""The wall's material in felupe: the ``elastomers`` model of the design as an isochoric strain energy, made
nearly incompressible by felupe's three-field (u, p, J) body.

Isochoric energies (felupe's own implementations; ``C_bar = J^(-2/3) C``, ``I1_bar = tr C_bar``,
``I2_bar = (I1_bar^2 - tr C_bar^2) / 2``, ``lambda_bar_i`` the isochoric principal stretches):

- neo-Hookean ``W = mu/2 (I1_bar - 3)``: ``felupe.NeoHooke(mu)`` (closed-form tangent, the fast path);
- Mooney-Rivlin ``W = C10 (I1_bar - 3) + C01 (I2_bar - 3)``,
- Yeoh ``W = sum_i C_i0 (I1_bar - 3)^i``,
- Ogden ``W = sum_i (mu_i/alpha_i) (sum_k lambda_bar_k^alpha_i - 3)`` (Ogden 1972, as ``elastomers``):
  felupe's tensortrax models (automatic differentiation). felupe writes Ogden as
  ``sum 2 mu'_i/alpha_i^2 (...)``, so ``mu'_i = mu_i alpha_i / 2`` here.

Volumetric part and mixed formulation: ``felupe.SolidBodyNearlyIncompressible`` adds
``U(J_bar) = K/2 (J_bar - 1)^2`` on element-constant dual fields p and J_bar (Hu-Washizu three-field
variation, mean dilatation, condensed at element level; Simo, Taylor & Pister 1985, CMAME 51:177). The
bulk modulus is ``K = BULK_RATIO * mu0`` (5000: Poisson's ratio 0.4999, a rubber's K/mu is 1e3-1e4);
the displacement-only element locks at this ratio and the mixed one does not (tested on the exact tube).
"""

from __future__ import annotations

import numpy as np

from hea_core.errors import ParameterError

#: K / mu0 of the nearly incompressible wall (nu = (3 K/mu - 2) / (6 K/mu + 2) = 0.4999)
BULK_RATIO = 5000.0


def isochoric_umat(model):
    """felupe material (isochoric part) of an ``elastomers.hyperelastic`` model (module docstring)."""
    import felupe as fem

    name = getattr(model, "name", type(model).__name__).lower()
    if name in ("neo-hookean", "neohookean"):
        return fem.NeoHooke(mu=float(model.mu))
    from felupe.constitution.tensortrax import Hyperelastic
    from felupe.constitution.tensortrax.models import hyperelastic as hm

    if name in ("mooney-rivlin", "mooneyrivlin"):
        return Hyperelastic(hm.mooney_rivlin, C10=float(model.C10), C01=float(model.C01))
    if name == "yeoh":
        c = [float(v) for v in np.ravel(model.C)] + [0.0, 0.0]
        if len(np.ravel(model.C)) > 3:
            raise ParameterError("material_model", model, "a Yeoh model of at most 3 terms for the FEM")
        return Hyperelastic(hm.yeoh, C10=c[0], C20=c[1], C30=c[2])
    if name == "ogden":
        mu = np.ravel(model.mu).astype(float)
        alpha = np.ravel(model.alpha).astype(float)
        return Hyperelastic(hm.ogden, mu=(mu * alpha / 2.0).tolist(), alpha=alpha.tolist())
    raise ParameterError(
        "material_model", name, "neo-hookean, mooney-rivlin, yeoh or ogden (the models the FEM supports)"
    )


def bulk_modulus(model) -> float:
    """K = :data:`BULK_RATIO` mu0 (Pa)."""
    return BULK_RATIO * float(model.mu0)
