"""Benchmark: joint three-mode Ogden-3 fit with multi-start on 55 points (target <= 0.2 s on one core).

Data: data/elastomers/synthetic_ogden3.csv (synthetic, seed 20261213; see its README). Ours is
``elastomers.fitting.fit(..., model="ogden", terms=3)`` with its defaults (120 screened exponent sets,
4 Levenberg-Marquardt starts by variable projection, a joint polish). Side by side, when felupe (and
tensortrax, which its hyperelastic models need) is installed: ``felupe.Hyperelastic(felupe.ogden)``
``.optimize(ux, ps, bx, incompressible=True, relative=True)`` (scipy least_squares on its automatic-
differentiation stresses), one start near the generator's parameters, capped at 60 evaluations
(each evaluation of the 55 stresses costs it ~30x ours; a four-start uncapped run took 112 s).

Single core: BLAS threads are pinned to 1 before numpy is imported. Run:

    .venv/bin/python perf/bench_elastomers.py
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_v] = "1"

import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

from elastomers.fitting import fit  # noqa: E402
from elastomers.hyperelastic import Ogden  # noqa: E402
from elastomers.readers import read_tensile  # noqa: E402
from hea_core.paths import data_path  # noqa: E402


def timed(fn, repeat):
    ts = []
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), out


def rel_cost(model, df):
    P = df["nominal_stress_Pa"].to_numpy(float)
    Pm = np.concatenate(
        [
            model.nominal_stress(df.loc[df["mode"] == m, "stretch"].to_numpy(float), m)
            for m in ("uniaxial", "equibiaxial", "planar")
        ]
    )
    Pd = np.concatenate(
        [df.loc[df["mode"] == m, "nominal_stress_Pa"].to_numpy(float) for m in ("uniaxial", "equibiaxial", "planar")]
    )
    return float(np.sum(((Pm - Pd) / Pd) ** 2)), P.size


def main() -> int:
    df = read_tensile(data_path("elastomers", "synthetic_ogden3.csv"))
    fit(df, "ogden", terms=3)  # warm-up: imports, caches
    med, best, res = timed(lambda: fit(df, "ogden", terms=3), 15)
    cost, n = rel_cost(res.model, df)
    print(f"points: {n} (uniaxial 25, equibiaxial 15, planar 15)")
    print(
        f"hea elastomers.fitting.fit ogden-3: median {med * 1e3:.1f} ms, best {best * 1e3:.1f} ms "
        f"(target 200 ms) -> {'met' if med <= 0.2 else 'MISSED'}"
    )
    print(f"  sum of squared relative residuals {cost:.5f}; mu0 = {res.model.mu0 / 1e6:.4f} MPa (generator 0.4225 MPa)")
    try:
        import felupe
        import tensortrax  # noqa: F401
    except ImportError as exc:
        print(f"felupe side by side: not available ({exc})")
        return 0
    ux = [df.loc[df["mode"] == "uniaxial", c].to_numpy(float) for c in ("stretch", "nominal_stress_Pa")]
    bx = [df.loc[df["mode"] == "equibiaxial", c].to_numpy(float) for c in ("stretch", "nominal_stress_Pa")]
    ps = [df.loc[df["mode"] == "planar", c].to_numpy(float) for c in ("stretch", "nominal_stress_Pa")]
    # felupe's optimiser is slow here (automatic differentiation per evaluation, finite-difference
    # Jacobian in scipy): one start, capped evaluations, timed once, so `make perf` stays short
    x_mu, x_alpha = [0.63e6 * 1.3 / 2 * 0.8, 1e3, 1e4], [1.0, 4.0, -1.0]  # Abaqus convention, near truth

    def felupe_fit(max_nfev):
        umat = felupe.Hyperelastic(felupe.ogden, mu=x_mu, alpha=x_alpha)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return umat.optimize(
                ux=ux, bx=bx, ps=ps, incompressible=True, relative=True, x_scale="jac", max_nfev=max_nfev
            )

    umat = felupe.Hyperelastic(felupe.ogden, mu=x_mu, alpha=x_alpha)
    view = felupe.ViewMaterialIncompressible(umat, ux=ux[0], ps=ps[0], bx=bx[0])
    t_eval, _, _ = timed(lambda: (view.uniaxial(), view.planar(), view.biaxial()), 5)
    o = Ogden.from_abaqus(x_mu, x_alpha)
    t_ours, _, _ = timed(
        lambda: [o.nominal_stress(v[0], m) for v, m in ((ux, "uniaxial"), (bx, "equibiaxial"), (ps, "planar"))], 200
    )
    print(f"one evaluation of the 55 stresses: felupe {t_eval * 1e3:.2f} ms, hea {t_ours * 1e6:.0f} us")
    t0 = time.perf_counter()
    m, r = felupe_fit(60)
    dt = time.perf_counter() - t0
    p = m.kwargs
    of = Ogden.from_abaqus(p["mu"], p["alpha"])
    cost_f, _ = rel_cost(of, df)
    print(
        f"felupe {felupe.__version__} Hyperelastic(ogden).optimize (1 start near the truth, max_nfev 60): "
        f"{dt:.1f} s, nfev {r.nfev}, status {r.status}, sum of squared relative residuals {cost_f:.5f}, "
        f"mu0 = {of.mu0 / 1e6:.4f} MPa"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
