"""Shore A hardness -> Young's modulus E and small-strain shear modulus mu = E/3.

Three empirical conversions, each with the range over which its source supports it. A value outside
the range is still returned, but flagged (``in_range=False``, a ``warning`` text, and a
:class:`hea_core.errors.RangeWarning`), never silently. Hardness outside 0 <= S < 100 has no meaning on the
Shore A scale and raises :class:`hea_core.errors.ParameterError`.

``gent``
    Gent (1958)::

        E[MPa] = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S))

    A. N. Gent, "On the relation between indentation hardness and Young's modulus", Trans. Inst. Rubber
    Ind. 34 (1958) 46-57, in the form reproduced by Mix & Giacomin, "Standardized polymer durometry",
    J. Testing and Evaluation 39(4) (2011) and the Wikipedia article "Shore durometer". The constants are
    consistent with the type A durometer of ASTM D2240: ``0.00981 (56 + 7.62336 S)`` N is the spring force
    0.549 N at S = 0 rising to 8.03 N at S = 100 (the standard specifies 0.55 N + 0.075 N per point), and
    ``(254 - 2.54 S)/100`` mm is the indentation, 2.54 mm at S = 0, none at S = 100. It diverges at
    S = 100 and is reported to depart from measurements below S = 40 (Wikipedia, "Shore durometer"),
    hence the range 40 <= S <= 95 (the upper bound is this project's choice, short of the singularity).

``loglinear``
    Kunz & Studer (2006)::

        log10 E[MPa] = 0.0235 S - 0.6403,   valid 20 < S < 80

    J. Kunz, M. Studer, "Druck-Elastizitaetsmodul ueber Shore-A-Haerte ermitteln", Kunststoffe 96(6)
    (2006) 92-94. Several engineering web pages quote the same constants with the natural logarithm;
    that variant gives a modulus 10**(x) / e**(x) lower (1.7x at S = 45) and is not the published form.

``bs903``
    BS 903-A26 / ISO 48 relation between the international rubber hardness degree and E::

        S = 100 erf(3.186e-4 sqrt(E[Pa]))   ->   E[Pa] = (erfinv(S/100) / 3.186e-4)**2

    as reproduced in the Wikipedia article "Shore durometer" (citing BS 903 Part A26). ISO 48 itself
    tabulates IRHD against E through a probit curve; this closed form approximates it. It converts IRHD,
    not Shore A: using it for Shore A assumes the two scales coincide, which holds only roughly, and
    only in the range of ISO 48's normal test (method N, 35 to 85 IRHD), taken as its validity range.

The small-strain shear modulus of an incompressible solid is mu = E / 3 (Poisson's ratio 1/2).

The primary papers were not reachable from the machine this was written on; the constants were checked
against the secondary sources named above and against the durometer geometry of ASTM D2240 (Gent).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass

from hea_core.errors import InputError, ParameterError, RangeWarning

#: method -> (lowest, highest) Shore A of the source's validity range (inclusive)
VALID_RANGES: dict[str, tuple[float, float]] = {
    "gent": (40.0, 95.0),
    "loglinear": (20.0, 80.0),
    "bs903": (35.0, 85.0),
}
METHODS = tuple(VALID_RANGES)

SOURCES = {
    "gent": "Gent 1958, Trans. Inst. Rubber Ind. 34:46-57 (as in Mix & Giacomin 2011, J. Test. Eval. 39(4))",
    "loglinear": "Kunz & Studer 2006, Kunststoffe 96(6):92-94",
    "bs903": "BS 903-A26 / ISO 48 IRHD relation S = 100 erf(3.186e-4 sqrt(E/Pa))",
}

_BS903_K = 3.186e-4  # 1/sqrt(Pa)


@dataclass(frozen=True)
class ModulusEstimate:
    """One conversion of a Shore A hardness.

    Attributes
    ----------
    method : str
        ``"gent"``, ``"loglinear"`` or ``"bs903"``.
    shore_a : float
        The hardness converted.
    E_Pa, mu_Pa : float
        Young's modulus and small-strain shear modulus mu = E/3 (Pa).
    in_range : bool
        Whether ``shore_a`` lies in the method's validity range.
    warning : str or None
        Why the value is doubtful, when it is out of range.
    """

    method: str
    shore_a: float
    E_Pa: float
    mu_Pa: float
    in_range: bool
    warning: str | None

    def to_dict(self) -> dict:
        d = asdict(self)
        d.pop("shore_a")
        return d


def _check_shore(shore_a) -> float:
    try:
        s = float(shore_a)
    except (TypeError, ValueError):
        raise ParameterError("shore_a", shore_a, "a number 0 <= S < 100") from None
    if not math.isfinite(s) or s < 0 or s >= 100:
        raise ParameterError("shore_a", shore_a, "a Shore A hardness 0 <= S < 100")
    return s


def gent_E_Pa(s: float) -> float:
    """Gent (1958): E[MPa] = 0.0981 (56 + 7.62336 S) / (0.137505 (254 - 2.54 S)); returns Pa.

    Examples
    --------
    At Shore A 50: 0.0981 (56 + 381.168) / (0.137505 x 127) = 42.886 / 17.463 = 2.4558 MPa:

    >>> round(gent_E_Pa(50) / 1e6, 4)
    2.4558
    """
    return 1e6 * 0.0981 * (56.0 + 7.62336 * s) / (0.137505 * (254.0 - 2.54 * s))


def loglinear_E_Pa(s: float) -> float:
    """Kunz & Studer (2006): log10 E[MPa] = 0.0235 S - 0.6403; returns Pa.

    Examples
    --------
    At Shore A 50: log10 E = 1.175 - 0.6403 = 0.5347, E = 3.4253 MPa:

    >>> round(loglinear_E_Pa(50) / 1e6, 4)
    3.4253
    """
    return 1e6 * 10.0 ** (0.0235 * s - 0.6403)


def bs903_E_Pa(s: float) -> float:
    """BS 903 / ISO 48: S = 100 erf(3.186e-4 sqrt(E[Pa])) solved for E (Pa).

    Examples
    --------
    Where 3.186e-4 sqrt(E) = 0.5, i.e. S = 100 erf(0.5) = 52.05: E = (0.5 / 3.186e-4)^2 = 2.4629 MPa:

    >>> import math
    >>> round(bs903_E_Pa(100 * math.erf(0.5)) / 1e6, 4)
    2.4629
    """
    from scipy.special import erfinv

    return float((erfinv(s / 100.0) / _BS903_K) ** 2)


_FUNCS = {"gent": gent_E_Pa, "loglinear": loglinear_E_Pa, "bs903": bs903_E_Pa}


def shore_a_to_modulus(shore_a, method: str = "gent", *, warn: bool = True) -> ModulusEstimate:
    """Young's modulus and mu = E/3 from Shore A hardness by one method (see the module docstring).

    Parameters
    ----------
    shore_a : float
        Shore A hardness, 0 <= S < 100.
    method : {"gent", "loglinear", "bs903"}
    warn : bool
        Also issue a :class:`~hea_core.errors.RangeWarning` when out of range (the estimate carries the
        text either way).

    Returns
    -------
    ModulusEstimate

    Examples
    --------
    Gent at Shore A 50 (inside 40-95): E = 2.4558 MPa, mu = E/3 = 0.8186 MPa:

    >>> e = shore_a_to_modulus(50)
    >>> e.method, round(e.E_Pa / 1e6, 4), round(e.mu_Pa / 1e6, 4), e.in_range
    ('gent', 2.4558, 0.8186, True)
    """
    if method not in _FUNCS:
        raise InputError(f"unknown method {method!r}; expected one of {', '.join(METHODS)} or all", column="method")
    s = _check_shore(shore_a)
    E = _FUNCS[method](s)
    lo, hi = VALID_RANGES[method]
    in_range = lo <= s <= hi
    msg = None
    if not in_range:
        msg = f"Shore A {s:g} is outside the {method} range {lo:g}-{hi:g}; E = {E / 1e6:.3g} MPa is an extrapolation"
        if warn:
            warnings.warn(msg, RangeWarning, stacklevel=2)
    return ModulusEstimate(
        method=method, shore_a=s, E_Pa=float(E), mu_Pa=float(E) / 3.0, in_range=in_range, warning=msg
    )


def shore_a_to_modulus_all(shore_a, methods=METHODS, *, warn: bool = True) -> list[ModulusEstimate]:
    """:func:`shore_a_to_modulus` for each method in ``methods`` (default: all three).

    Examples
    --------
    At Shore A 50 the three relations give 2.4558 (Gent), 3.4253 (Kunz & Studer) and 2.2409 MPa (BS 903):

    >>> [(e.method, round(e.E_Pa / 1e6, 4)) for e in shore_a_to_modulus_all(50)]
    [('gent', 2.4558), ('loglinear', 3.4253), ('bs903', 2.2409)]
    """
    return [shore_a_to_modulus(shore_a, m, warn=warn) for m in methods]


def modulus_to_shore_a(E_Pa: float, method: str = "gent") -> float:
    """Inverse of :func:`shore_a_to_modulus` (closed forms): the Shore A that gives ``E_Pa``.

    Examples
    --------
    The inverse of :func:`gent_E_Pa`:

    >>> round(modulus_to_shore_a(gent_E_Pa(50)), 6)
    50.0
    """
    try:
        ok = float(E_Pa) > 0 and math.isfinite(float(E_Pa))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ParameterError("E_Pa", E_Pa, "a finite modulus > 0 Pa")
    E_Pa = float(E_Pa)
    if method == "gent":
        # E = a (56 + b S) / (c (254 - 2.54 S)) is a Moebius map of S; solve the linear equation
        e = E_Pa / 1e6
        return (e * 0.137505 * 254.0 - 0.0981 * 56.0) / (0.0981 * 7.62336 + e * 0.137505 * 2.54)
    if method == "loglinear":
        return (math.log10(E_Pa / 1e6) + 0.6403) / 0.0235
    if method == "bs903":
        return 100.0 * math.erf(_BS903_K * math.sqrt(E_Pa))
    raise InputError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}", column="method")


def default_model(material_name_or_shore_a, method: str = "gent"):
    """The default material model: a neo-Hookean solid with mu = E/3 from the Shore A hardness.

    Parameters
    ----------
    material_name_or_shore_a : str or float
        A library material name (``"PDMS"``) or a Shore A hardness.
    method : str
        Conversion used (default Gent 1958). Out-of-range hardness (PDMS, 37, is below Gent's 40) gives
        a :class:`~hea_core.errors.RangeWarning`.

    Returns
    -------
    elastomers.hyperelastic.NeoHookean
        With ``.source`` saying the hardness, method and modulus it came from.

    Examples
    --------
    Shore A 50 by Gent: mu = E/3 = 2.4558 / 3 = 0.8186 MPa:

    >>> m = default_model(50)
    >>> type(m).__name__, round(m.mu0 / 1e6, 4)
    ('NeoHookean', 0.8186)
    """
    from elastomers.hyperelastic import NeoHookean

    if isinstance(material_name_or_shore_a, str):
        from elastomers.library import get_material

        mat = get_material(material_name_or_shore_a)
        if mat.shore_a is None:
            raise InputError(
                f"material {mat.name!r} has no Shore A hardness (its hardness is "
                f"{mat.hardness:g} on the Shore {mat.hardness_scale} scale); fit its tensile "
                "data instead",
                column="material",
            )
        label, s = mat.name, mat.shore_a
    else:
        label, s = None, material_name_or_shore_a
    est = shore_a_to_modulus(s, method, warn=True)
    model = NeoHookean(est.mu_Pa)
    what = f"{label} " if label else ""
    model.source = (
        f"{what}Shore A {est.shore_a:g} -> E = {est.E_Pa / 1e6:.4g} MPa by {method} "
        f"({SOURCES[method]}); mu = E/3" + ("" if est.in_range else f"; {est.warning}")
    )
    return model
