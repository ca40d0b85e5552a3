"""The materials an inverse problem may choose from, each with its modulus uncertainty and strength.

A :class:`MaterialOption` is a name, the nominal hyperelastic model the design is computed with, an
interval of the small-strain shear modulus mu0 (Pa) that says how well that modulus is known, and the
elongation at break where one is known. Three sources:

- a **library material** (:func:`library_option`): the Shore-A neo-Hookean of ``elastomers.hardness``
  (Gent 1958, the toolkit's default) as nominal; its uncertainty is the **spread of the three Shore-A
  relations** (Gent 1958, Kunz & Studer 2006, BS 903 / ISO 48): the interval from the smallest to the
  largest mu0 they give, sampled log-uniformly (no relation is preferred inside the spread);
- a **bench fit** (:func:`fit_options`): the rows of ``hea bench fit --json`` (``bench.fit.fit_all``): a
  neo-Hookean of the fitted mu with its **95 % confidence interval**, sampled log-normally with
  ``sigma = (ln hi - ln lo) / (2 x 1.96)`` (the fit's interval is symmetric in ln mu); of several rows of one
  material the one with the smallest relative standard error is taken (said in ``source``); named
  ``"<material> (bench fit)"`` so it stands beside the library's Shore-A entry of the same material;
- a **model JSON** (:func:`model_json_option`): ``{"model", "params"}`` (the ``--model-json`` form), with
  an optional ``"mu_ci_Pa": [lo, hi]`` (95 %) or ``"mu_range_Pa": [lo, hi]`` (log-uniform); without one
  the modulus is taken as exact and the answer says so.

A sample is a factor f on every modulus of the model (:func:`scaled`): for a neo-Hookean that is
mu -> f mu; for a fitted Ogden/Yeoh the curve's shape is kept and its scale varied (Ogden's exponents and
Gent's / Arruda-Boyce's limiting stretches stay).

Elongation at break: from the materials table where it has a column ``elongation_at_break_pct`` for the
material, or given by the user (targets file ``[strength.elongation_at_break_pct]``, a model JSON's
``elongation_at_break_pct``); otherwise ``None``, which every report shows as "unknown".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from elastomers.hardness import METHODS, default_model, shore_a_to_modulus
from elastomers.hyperelastic import NeoHookean, model_from_dict
from elastomers.library import get_material, load_materials
from hea_core.errors import DataFormatError, InputError
from hea_core.jsonfile import read_json_object

#: the 95 % two-sided normal quantile
Z95 = 1.959963984540054
#: parameters that are not moduli (kept when a model is scaled)
SHAPE_PARAMS = ("alpha", "Jm", "lambda_m")


def scaled(model, factor: float):
    """The same law with every modulus times ``factor`` (shape parameters kept, :data:`SHAPE_PARAMS`)."""
    d = model.to_dict()
    params = {
        k: (v if any(k.startswith(s) for s in SHAPE_PARAMS) else v * float(factor)) for k, v in d["params"].items()
    }
    out = model_from_dict({**d, "params": params})
    out.source = getattr(model, "source", "")
    return out


@dataclass
class MaterialOption:
    """One material the search may pick.

    Attributes
    ----------
    name : str
        The material's name (library name, or the name given with a fit / model file).
    model : Hyperelastic
        Nominal model (its ``source`` says where it came from).
    mu_low_Pa, mu_high_Pa : float or None
        The interval of mu0 (Pa); None: the modulus is taken as exact.
    spread : str
        ``"log-uniform"`` (a range, e.g. the Shore-A relations) or ``"log-normal 95 %"`` (a confidence
        interval) or ``"none"``.
    uncertainty_source : str
    elongation_at_break : float or None
        Strain at break (-), e.g. 3.64 for 364 %; None: unknown.
    elongation_source : str
    library_name : str
        The library material the density comes from (the weight in the elastica).
    """

    name: str
    model: object
    mu_low_Pa: float | None
    mu_high_Pa: float | None
    spread: str
    uncertainty_source: str
    elongation_at_break: float | None = None
    elongation_source: str = "unknown: not in the materials table"
    library_name: str = ""

    @property
    def mu0_Pa(self) -> float:
        return float(self.model.mu0)

    def factors(self, n: int, rng) -> np.ndarray:
        """``n`` modulus factors f (mu0 -> f mu0) drawn from the stated spread; ones without one."""
        if self.mu_low_Pa is None or self.mu_high_Pa is None or n <= 0:
            return np.ones(max(n, 0))
        lo, hi = math.log(self.mu_low_Pa / self.mu0_Pa), math.log(self.mu_high_Pa / self.mu0_Pa)
        if self.spread == "log-uniform":
            return np.exp(rng.uniform(lo, hi, n))
        mid, sigma = 0.5 * (lo + hi), (hi - lo) / (2.0 * Z95)
        return np.exp(rng.normal(mid, sigma, n))

    def sampled_model(self, factor: float):
        """The nominal model with every modulus times ``factor``."""
        return self.model if factor == 1.0 else scaled(self.model, float(factor))

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "model": self.model.to_dict(),
            "model_source": getattr(self.model, "source", ""),
            "mu0_Pa": self.mu0_Pa,
            "mu_low_Pa": self.mu_low_Pa,
            "mu_high_Pa": self.mu_high_Pa,
            "spread": self.spread,
            "uncertainty_source": self.uncertainty_source,
            "elongation_at_break_pct": None if self.elongation_at_break is None else 100.0 * self.elongation_at_break,
            "elongation_source": self.elongation_source,
        }


def table_elongation(name: str) -> tuple[float | None, str]:
    """Elongation at break (strain) of a library material from the table's ``elongation_at_break_pct``
    column, and its source; ``(None, "unknown: ...")`` when the table has none."""
    df = load_materials()
    if "elongation_at_break_pct" not in df.columns or name not in set(df["name"]):
        return None, "unknown: the materials table has no elongation at break for it"
    row = df[df["name"] == name].iloc[0]
    v = row["elongation_at_break_pct"]
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return None, "unknown: the materials table has no elongation at break for it"
    src = row.get("elongation_source", None) if hasattr(row, "get") else None
    return float(v) / 100.0, f"materials table{f' ({src})' if isinstance(src, str) and src else ''}"


def library_option(name: str) -> MaterialOption:
    """A library material: Gent's Shore-A neo-Hookean, uncertain over the three Shore-A relations."""
    mat = get_material(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # out-of-range notes go into the source text
        model = default_model(mat.name)
        ests = [shore_a_to_modulus(mat.shore_a, m, warn=False) for m in METHODS]
    mus = [e.mu_Pa for e in ests]
    out = [e.method for e in ests if not e.in_range]
    note = f" ({', '.join(out)} outside its range: an extrapolation)" if out else ""
    eab, src = table_elongation(mat.name)
    return MaterialOption(
        mat.name,
        model,
        min(mus),
        max(mus),
        "log-uniform",
        f"spread of the Shore-A relations at Shore A {mat.shore_a:g}: "
        + ", ".join(f"{e.method} {e.mu_Pa / 1e6:.3g} MPa" for e in ests)
        + note,
        eab,
        src,
        mat.name,
    )


def fit_options(path) -> list[MaterialOption]:
    """Materials from a ``hea bench fit --json`` document (``{"fits": [rows]}``), one per material."""
    doc = read_json_object(path, "bench fit file")
    rows = doc.get("fits")
    if not isinstance(rows, list):
        raise DataFormatError('expected {"fits": [...]} as `hea bench fit --json` prints', file=path)
    best: dict[str, dict] = {}
    for i, r in enumerate(rows):
        if not isinstance(r, dict) or not isinstance(r.get("material"), str):
            raise DataFormatError(f"fit {i + 1}: expected an object with a material name", file=path)
        if not all(isinstance(r.get(k), (int, float)) for k in ("mu_Pa", "mu_ci_low_Pa", "mu_ci_high_Pa")):
            continue  # a group whose fit failed (no mu or no interval) cannot be used
        rel = r.get("rel_std_error")
        key = r["material"]
        if key not in best or (rel is not None and rel < (best[key].get("rel_std_error") or math.inf)):
            best[key] = r
    if not best:
        raise DataFormatError("no fit with mu_Pa and its 95 % interval in the file", file=path)
    out = []
    for name, r in best.items():
        model = NeoHookean(float(r["mu_Pa"]))
        model.source = (
            f"bench fit of {name} ({r.get('kind', '?')}, {r.get('fiber_turns', '?')} turns, "
            f"{r.get('n_tests', '?')} tests) from {path}"
        )
        eab, src = _library_elongation(name)
        out.append(
            MaterialOption(
                f"{name} (bench fit)",
                model,
                float(r["mu_ci_low_Pa"]),
                float(r["mu_ci_high_Pa"]),
                "log-normal 95 %",
                f"the bench fit's 95 % confidence interval {r['mu_ci_low_Pa'] / 1e6:.3g}-"
                f"{r['mu_ci_high_Pa'] / 1e6:.3g} MPa ({path})",
                eab,
                src,
                name,
            )
        )
    return out


def _library_elongation(name):
    try:
        get_material(name)
    except InputError:
        return None, "unknown: not a library material"
    return table_elongation(name)


def model_json_option(path, name: str | None = None) -> MaterialOption:
    """A fitted model file ``{"model", "params"}`` (optionally inside ``material_model``), with optional
    ``name``, ``mu_ci_Pa``/``mu_range_Pa`` and ``elongation_at_break_pct``."""
    doc = read_json_object(path, "model JSON file")
    try:
        model = model_from_dict(doc.get("material_model", doc))
    except InputError as exc:
        raise DataFormatError(exc.message, file=path) from None
    model.source = doc.get("source") or f"fitted model from {path}"
    label = name or doc.get("name") or doc.get("material") or "PDMS"
    lo = hi = None
    spread, usrc = "none", "none given in the model file: the modulus is taken as exact"
    for key, kind in (("mu_ci_Pa", "log-normal 95 %"), ("mu_range_Pa", "log-uniform")):
        if key in doc:
            v = doc[key]
            if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) and x > 0 for x in v)):
                raise DataFormatError(f"{key} must be [low, high] in Pa, both > 0", file=path, column=key)
            if not (v[0] <= model.mu0 <= v[1]):
                raise DataFormatError(
                    f"{key} {v} does not contain the model's mu0 = {model.mu0:g} Pa", file=path, column=key
                )
            lo, hi, spread, usrc = float(v[0]), float(v[1]), kind, f"{key} of {path}"
    if "elongation_at_break_pct" in doc:
        v = doc["elongation_at_break_pct"]
        if not isinstance(v, (int, float)) or v <= 0:
            raise DataFormatError("elongation_at_break_pct must be a number > 0", file=path)
        eab, esrc = float(v) / 100.0, f"{path}"
    else:
        eab, esrc = _library_elongation(label)
    return MaterialOption(label, model, lo, hi, spread, usrc, eab, esrc, label)


def with_elongations(options, given: dict) -> list[MaterialOption]:
    """``options`` with the user's elongations at break (strain by name) put in where given."""
    from dataclasses import replace

    out = []
    for o in options:
        if o.name in given:
            o = replace(o, elongation_at_break=float(given[o.name]), elongation_source="given in the targets")
        out.append(o)
    return out
