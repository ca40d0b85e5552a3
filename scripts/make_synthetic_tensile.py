"""Generate data/elastomers/synthetic_ogden3.csv: SYNTHETIC three-mode tensile data for tests and perf.

Nominal stresses of the Ogden (1972) three-term fit to Treloar's rubber (Ogden 1972, Proc. R. Soc. A 326,
Table 1: mu = 0.63, 0.0012, -0.01 MPa; alpha = 1.3, 5.0, -2.0, Ogden's convention), at 25 uniaxial
(stretch 1.05-7.0), 15 equibiaxial (1.05-4.5) and 15 planar (1.05-4.5) stretches, times (1 + e) with e
normal, standard deviation 2 %, numpy default_rng(SEED). 55 points. Not a measurement.

Run: python scripts/make_synthetic_tensile.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from elastomers.hyperelastic import Ogden

SEED = 20261213
MU_PA = (0.63e6, 0.0012e6, -0.01e6)
ALPHA = (1.3, 5.0, -2.0)
NOISE = 0.02


def make():
    rng = np.random.default_rng(SEED)
    model = Ogden(mu=MU_PA, alpha=ALPHA)
    rows = []
    for mode, hi, n in (("uniaxial", 7.0, 25), ("equibiaxial", 4.5, 15), ("planar", 4.5, 15)):
        lam = np.geomspace(1.05, hi, n)
        P = model.nominal_stress(lam, mode) * (1.0 + NOISE * rng.standard_normal(n))
        rows += [(mode, float(l), float(p) / 1e3) for l, p in zip(lam, P)]
    return rows


HEADER = (
    f"# synthetic: true (not a measurement)\n# generator: scripts/make_synthetic_tensile.py\n# seed: {SEED}\n"
    "# notes: Ogden 1972 three-term Treloar parameters, 2 % multiplicative Gaussian noise\n"
)


def text() -> str:
    """The file's full text: provenance comment lines, header, one row per point."""
    rows = "".join(f"{mode},{lam:.6f},{p:.6f}\n" for mode, lam, p in make())
    return HEADER + "mode,stretch,nominal_stress_kPa\n" + rows


def main():
    from hea_core.atomic import write_text

    out = Path(__file__).resolve().parent.parent / "data" / "elastomers" / "synthetic_ogden3.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, text())
    print(out)


if __name__ == "__main__":
    main()
