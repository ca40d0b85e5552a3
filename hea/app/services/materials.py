"""The Materials page's actions: ``hea report materials`` and ``hea materials fit``."""

from __future__ import annotations

import threading
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from bench.report import comparison
from bench.store import Store
from elastomers.fitting import fit
from hea.app.services.common import noop, records
from hea_core.errors import InputError, ParameterError

MODEL_NAMES = ("neo-hookean", "mooney-rivlin", "yeoh", "ogden", "gent", "arruda-boyce")

_CMP_LOCK = threading.Lock()
_CMP_CACHE: dict = {}


def material_comparison(db, progress=noop):
    """:func:`bench.report.comparison` of the store (the numbers of ``hea report materials``).

    Kept in memory per store content (its sources' sha256), so a second visit is instant.
    """
    with Store(db, create=False) as st:
        key = (str(Path(db).resolve()), tuple(st.sources()["sha256"]))
        with _CMP_LOCK:
            hit = _CMP_CACHE.get(key)
        if hit is not None:
            return hit
        progress(None, "fitting the actuator model to every group of tests and analysing each test")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = comparison(st)
    with _CMP_LOCK:
        _CMP_CACHE.clear()
        _CMP_CACHE[key] = res
    return res


def tensile_tests(db) -> list[dict]:
    """The tensile tests in the store: test_id, material, n_points, source."""
    with Store(db, create=False) as st:
        t = st.tests(kind="tensile")
    return records(t[["test_id", "material", "n_points", "source"]])


def tensile_data(db, test_id: str) -> pd.DataFrame:
    """A stored tensile test as the tidy frame ``elastomers.fitting.fit`` takes (uniaxial, SI)."""
    with Store(db, create=False) as st:
        rec = st.test(test_id)
        if rec["kind"] != "tensile":
            raise InputError(f"test {test_id!r} is a {rec['kind']} test, not a tensile test", column="test_id")
        pts = st.material_points(test_id)
    df = pd.DataFrame({"mode": "uniaxial", "strain": pts["strain"], "nominal_stress_Pa": pts["stress_Pa"]})
    df.attrs.update({"material": rec["material"], "source_file": rec["source"]})
    return df


def fit_tensile(db, test_id: str, model="ogden", terms=3, residual="relative", progress=noop) -> dict:
    """Fit a hyperelastic model to a stored tensile test (``hea materials fit FILE --json``).

    Returns ``{"fit": <the CLI's JSON>, "model_json": <what --save writes>, "stability": ..., "data": frame,
    "curve": frame, "residuals": frame}``; curves and residuals are the fitted model evaluated by the
    library at the data's stretches.
    """
    if model not in MODEL_NAMES:
        raise InputError(f"unknown model {model!r}; expected one of {', '.join(MODEL_NAMES)}", column="model")
    try:
        terms = int(terms)
    except (TypeError, ValueError):
        raise ParameterError("terms", terms, "an integer 1..6") from None
    data = tensile_data(db, test_id)
    progress(None, f"fitting {model}")
    res = fit(data, model=model, terms=terms, residual=residual)
    lam = 1.0 + data["strain"].to_numpy(float)
    P = data["nominal_stress_Pa"].to_numpy(float)
    grid = np.linspace(min(1.0, lam.min()), lam.max(), 300)
    Pm = res.model.nominal_stress(lam, "uniaxial")
    floor = 0.01 * np.max(np.abs(P))
    return {
        "fit": res.to_dict(),
        "model_json": res.model.to_dict(),
        "stability": res.stability.to_dict(),
        "data": pd.DataFrame({"stretch": lam, "nominal_stress_Pa": P}),
        "curve": pd.DataFrame({"stretch": grid, "nominal_stress_Pa": res.model.nominal_stress(grid, "uniaxial")}),
        "residuals": pd.DataFrame(
            {
                "stretch": lam,
                "residual_Pa": Pm - P,
                # the fit's own relative residual (elastomers.fitting: floor 1 % of the largest stress)
                "relative_residual": (Pm - P) / np.maximum(np.abs(P), floor),
            }
        ),
    }
