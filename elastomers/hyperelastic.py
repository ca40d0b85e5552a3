"""Incompressible isotropic hyperelastic models in principal stretches.

Every model is a small class with one equation a method. The shared machinery lives in
:class:`Hyperelastic`: a model supplies ``stretch_derivatives(l1, l2, l3)``, the three products
``lambda_i * dW/dlambda_i`` (invariant models get them from ``dW/dI1`` and ``dW/dI2``), and the base class
turns them into stresses for any plane-stress state.

Incompressible plane stress (sigma_3 = 0, l3 = 1 / (l1 l2)); the hydrostatic pressure is eliminated so
(Ogden 1984, *Non-linear Elastic Deformations*, eq. 7.2.10)::

    sigma_1 = l1 W_1 - l3 W_3 ,  sigma_2 = l2 W_2 - l3 W_3        (Cauchy, Pa)
    P_i     = sigma_i / l_i                                       (nominal = first Piola-Kirchhoff)

Load cases used by tests and fits:

    uniaxial     l1 = l, l2 = l3 = l**-0.5
    equibiaxial  l1 = l2 = l, l3 = l**-2
    planar       l1 = l, l2 = 1, l3 = 1/l         (pure shear; the fiber-held tube wall)

All parameters in SI (Pa). The API (stable; other modules call it):

``model.nominal_stress(stretch, mode)``; ``model.nominal_stress_biaxial(l1, l2)`` -> (P1, P2);
``model.cauchy_stress_biaxial(l1, l2)`` -> (s1, s2); ``model.energy(l1, l2)``; ``model.mu0``;
``model.params`` (dict name -> value); ``type(model).param_names``; ``type(model).from_vector(x)``.
"""

from __future__ import annotations

import numpy as np

from elastomers.stability import drucker_stability
from hea_core.errors import InputError, ParameterError

MODES = ("uniaxial", "equibiaxial", "planar")


def _stretches(l1, l2):
    """In-plane stretches as float arrays; non-finite or non-positive ones are an InputError (no NaN out)."""
    try:
        a = np.asarray(l1, dtype=float)
        b = np.asarray(l2, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"stretches must be numbers, got {l1!r}, {l2!r}", column="stretch") from None
    for name, v in (("l1", a), ("l2", b)):
        if not np.all(np.isfinite(v) & (v > 0)):
            raise InputError(f"stretch {name} must be finite and > 0", column="stretch")
    return a, b


def _float_or_nan(value) -> float:
    """``float(value)``, or NaN for what is not a number, so the caller's domain check names it."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def _floats(name: str, values, expected: str) -> np.ndarray:
    try:
        return np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(name, values, expected) from None


def mode_stretches(stretch, mode: str):
    """Principal stretches (l1, l2, l3) of a load case at stretch ``l`` (array-like, > 0)."""
    lam = np.asarray(stretch, dtype=float)
    if np.any(~np.isfinite(lam)) or np.any(lam <= 0):
        raise InputError("stretch must be finite and > 0", column="stretch")
    if mode == "uniaxial":
        t = lam**-0.5
        return lam, t, t
    if mode == "equibiaxial":
        return lam, lam, lam**-2.0
    if mode == "planar":
        return lam, np.ones_like(lam), 1.0 / lam
    raise InputError(f"unknown mode {mode!r}; expected one of {', '.join(MODES)}", column="mode")


class Hyperelastic:
    """Base of incompressible isotropic strain-energy models (see the module docstring)."""

    #: names of the parameters, in the order of :meth:`to_vector`
    param_names: tuple[str, ...] = ()
    #: the project's model name (CLI / JSON)
    name: str = "hyperelastic"
    # ``model.source`` (str), where the parameters came from, is set on instances by whoever made them
    # (a fit, a hardness conversion); it is deliberately not a class attribute, so that
    # ``getattr(model, "source", fallback)`` still falls back for models built by hand.

    # --- what a model supplies -------------------------------------------------------------------
    def stretch_derivatives(self, l1, l2, l3):
        """``(l1 W_1, l2 W_2, l3 W_3)`` with ``W_i = dW/dl_i`` (Pa)."""
        raise NotImplementedError

    def energy_stretches(self, l1, l2, l3):
        """Strain energy density W (J/m^3) at principal stretches."""
        raise NotImplementedError

    @property
    def mu0(self) -> float:
        """Initial (small-strain) shear modulus (Pa)."""
        raise NotImplementedError

    @property
    def params(self) -> dict[str, float]:
        return dict(zip(self.param_names, (float(v) for v in self.to_vector())))

    def to_vector(self) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def from_vector(cls, x):
        raise NotImplementedError

    # --- derived, shared -------------------------------------------------------------------------
    def cauchy_stress_biaxial(self, l1, l2):
        """Cauchy stresses (s1, s2) in incompressible plane stress at in-plane stretches l1, l2 (Pa)."""
        l1, l2 = _stretches(l1, l2)
        l3 = 1.0 / (l1 * l2)
        d1, d2, d3 = self.stretch_derivatives(l1, l2, l3)
        return d1 - d3, d2 - d3

    def nominal_stress_biaxial(self, l1, l2):
        """Nominal (first Piola-Kirchhoff) stresses (P1, P2) in plane stress (Pa, per reference area)."""
        s1, s2 = self.cauchy_stress_biaxial(l1, l2)
        return s1 / np.asarray(l1, dtype=float), s2 / np.asarray(l2, dtype=float)

    def nominal_stress(self, stretch, mode: str = "uniaxial"):
        """Nominal stress along direction 1 in a load case (Pa), vectorised over ``stretch``."""
        l1, l2, _ = mode_stretches(stretch, mode)
        return self.nominal_stress_biaxial(l1, l2)[0]

    def energy(self, l1, l2):
        """Strain energy density (J/m^3) in incompressible plane stress."""
        l1, l2 = _stretches(l1, l2)
        return self.energy_stretches(l1, l2, 1.0 / (l1 * l2))

    def in_domain(self, l1, l2, l3):
        """Boolean mask of states where the model is defined (all, except for limiting-chain models)."""
        return np.ones(np.broadcast(np.asarray(l1), np.asarray(l2)).shape, dtype=bool)

    def drucker_stability(self, stretch_range=(0.1, 10.0), n: int = 400, I1_max=None):
        """Drucker stability over a stretch range; see :func:`elastomers.stability.drucker_stability`."""
        return drucker_stability(self, stretch_range=stretch_range, n=n, I1_max=I1_max)

    def to_dict(self) -> dict:
        """``{"model": name, "params": {name: SI value}}`` (+ ``"convention"`` for Ogden, ``"source"`` if set)."""
        d = {"model": self.name, "params": {k: float(v) for k, v in self.params.items()}}
        if self.name == "ogden":
            d["convention"] = "ogden1972"
        if getattr(self, "source", None):
            d["source"] = self.source
        return d

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v:.6g}" for k, v in self.params.items())
        return f"{type(self).__name__}({inner})"


class InvariantModel(Hyperelastic):
    """A model W(I1, I2); supplies ``dW_dI1`` and ``dW_dI2``.

    ``l_i W_i = 2 (l_i^2 W_I1 + (I1 l_i^2 - l_i^4) W_I2)`` (chain rule on I1 = sum l^2, I2 = sum l^-2 for
    J = 1, written with I2 = sum_{i<j} l_i^2 l_j^2).
    """

    def dW_dI1(self, I1, I2):
        raise NotImplementedError

    def dW_dI2(self, I1, I2):
        return np.zeros_like(I1)

    def energy_invariants(self, I1, I2):
        raise NotImplementedError

    @staticmethod
    def invariants(l1, l2, l3):
        a, b, c = l1 * l1, l2 * l2, l3 * l3
        return a + b + c, a * b + b * c + c * a

    def stretch_derivatives(self, l1, l2, l3):
        I1, I2 = self.invariants(l1, l2, l3)
        w1 = self.dW_dI1(I1, I2)
        w2 = self.dW_dI2(I1, I2)
        out = []
        for lam in (l1, l2, l3):
            a = lam * lam
            out.append(2.0 * (a * w1 + (I1 * a - a * a) * w2))
        return tuple(out)

    def energy_stretches(self, l1, l2, l3):
        return self.energy_invariants(*self.invariants(l1, l2, l3))


class NeoHookean(InvariantModel):
    """Neo-Hookean: ``W = mu/2 (I1 - 3)`` (Treloar 1943). Uniaxial ``P = mu (l - l^-2)``.

    Parameters
    ----------
    mu : float
        Shear modulus (Pa), > 0.
    """

    param_names = ("mu",)
    name = "neo-hookean"

    def __init__(self, mu: float):
        if not np.isfinite(_float_or_nan(mu)) or _float_or_nan(mu) <= 0:
            raise ParameterError("mu", mu, "a finite shear modulus > 0 Pa")
        self.mu = float(mu)

    def dW_dI1(self, I1, I2):
        return np.full_like(np.asarray(I1, dtype=float), 0.5 * self.mu)

    def energy_invariants(self, I1, I2):
        return 0.5 * self.mu * (I1 - 3.0)

    @property
    def mu0(self) -> float:
        return self.mu

    def to_vector(self):
        return np.array([self.mu])

    @classmethod
    def from_vector(cls, x):
        return cls(mu=float(x[0]))


def _finite(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite number") from None
    if not np.isfinite(v):
        raise ParameterError(name, value, "a finite number")
    return v


class MooneyRivlin(InvariantModel):
    """Mooney-Rivlin: ``W = C10 (I1 - 3) + C01 (I2 - 3)`` (Mooney 1940; Rivlin 1948).

    Uniaxial nominal stress ``P = 2 (l - l^-2) (C10 + C01 / l)``; ``mu0 = 2 (C10 + C01)``.
    Negative constants are accepted (fits produce them); :meth:`drucker_stability` tells whether the
    result is physical.

    Parameters
    ----------
    C10, C01 : float
        Material constants (Pa).
    """

    param_names = ("C10", "C01")
    name = "mooney-rivlin"

    def __init__(self, C10: float, C01: float):
        self.C10 = _finite("C10", C10)
        self.C01 = _finite("C01", C01)

    def dW_dI1(self, I1, I2):
        return np.full_like(np.asarray(I1, dtype=float), self.C10)

    def dW_dI2(self, I1, I2):
        return np.full_like(np.asarray(I1, dtype=float), self.C01)

    def energy_invariants(self, I1, I2):
        return self.C10 * (I1 - 3.0) + self.C01 * (I2 - 3.0)

    @property
    def mu0(self) -> float:
        return 2.0 * (self.C10 + self.C01)

    def to_vector(self):
        return np.array([self.C10, self.C01])

    @classmethod
    def from_vector(cls, x):
        return cls(C10=float(x[0]), C01=float(x[1]))


class Yeoh(InvariantModel):
    """Yeoh with N terms: ``W = sum_{i=1..N} C_i0 (I1 - 3)^i`` (Yeoh 1993, Rubber Chem. Technol. 66:754).

    ``dW/dI1 = sum i C_i0 (I1 - 3)^(i-1)``; ``mu0 = 2 C10``. Parameter names ``C10, C20, ..., CN0``
    (``model.param_names`` on the instance; the class attribute is the usual three-term case).

    Parameters
    ----------
    C : sequence of float
        ``[C10, C20, ...]`` (Pa), at least one term.
    """

    param_names = ("C10", "C20", "C30")
    name = "yeoh"

    def __init__(self, C):
        c = _floats("C", C, "a list of one or more Yeoh constants (Pa)")
        if c.ndim != 1 or c.size < 1:
            raise ParameterError("C", C, "a list of one or more Yeoh constants (Pa)")
        for i, v in enumerate(c):
            _finite(f"C{i + 1}0", v)
        self.C = c
        self.param_names = tuple(f"C{i + 1}0" for i in range(c.size))

    @classmethod
    def names_for(cls, terms: int) -> tuple[str, ...]:
        return tuple(f"C{i + 1}0" for i in range(terms))

    def dW_dI1(self, I1, I2):
        x = np.asarray(I1, dtype=float) - 3.0
        out = np.zeros_like(x)
        for i in range(self.C.size - 1, -1, -1):  # Horner in (I1 - 3)
            out = out * x + (i + 1) * self.C[i]
        return out

    def energy_invariants(self, I1, I2):
        x = np.asarray(I1, dtype=float) - 3.0
        return sum(c * x ** (i + 1) for i, c in enumerate(self.C))

    @property
    def mu0(self) -> float:
        return 2.0 * float(self.C[0])

    def to_vector(self):
        return self.C.copy()

    @classmethod
    def from_vector(cls, x):
        return cls(C=np.asarray(x, dtype=float))


class Ogden(Hyperelastic):
    """Ogden with N terms, in Ogden's own convention (Ogden 1972, Proc. R. Soc. A 326:565, eq. 4.1)::

        W = sum_i (mu_i / alpha_i) (l1^alpha_i + l2^alpha_i + l3^alpha_i - 3),   mu0 = 1/2 sum_i mu_i alpha_i

    so ``l_j W_j = sum_i mu_i l_j^alpha_i`` and the uniaxial nominal stress is
    ``P = sum_i mu_i (l^(alpha_i - 1) - l^(-alpha_i/2 - 1))``. One term with alpha = 2 is neo-Hookean with
    mu = mu_1. Abaqus writes ``W = sum 2 mu_i^A / alpha_i^2 (...)`` with ``mu0 = sum mu_i^A``, i.e.
    ``mu_i^A = mu_i alpha_i / 2`` (:meth:`to_abaqus`, :meth:`from_abaqus`).

    Parameters
    ----------
    mu : sequence of float
        ``mu_i`` (Pa).
    alpha : sequence of float
        ``alpha_i`` (dimensionless, non-zero), same length as ``mu``.
    """

    param_names = ("mu1", "alpha1", "mu2", "alpha2", "mu3", "alpha3")
    name = "ogden"

    def __init__(self, mu, alpha):
        m = _floats("mu", mu, "a list of Ogden moduli mu_i (Pa)")
        a = _floats("alpha", alpha, "a list of Ogden exponents alpha_i")
        if m.ndim != 1 or m.size < 1 or a.shape != m.shape:
            raise ParameterError("alpha", alpha, f"as many exponents as moduli ({m.size})")
        for i in range(m.size):
            _finite(f"mu{i + 1}", m[i])
            if not np.isfinite(a[i]) or a[i] == 0.0:
                raise ParameterError(f"alpha{i + 1}", a[i], "a finite non-zero exponent")
        self.mu = m
        self.alpha = a
        self.param_names = self.names_for(m.size)

    @classmethod
    def names_for(cls, terms: int) -> tuple[str, ...]:
        return tuple(n for i in range(terms) for n in (f"mu{i + 1}", f"alpha{i + 1}"))

    def stretch_derivatives(self, l1, l2, l3):
        out = []
        for lam in (l1, l2, l3):
            lam = np.asarray(lam, dtype=float)
            out.append(sum(m * lam**a for m, a in zip(self.mu, self.alpha)))
        return tuple(out)

    def energy_stretches(self, l1, l2, l3):
        return sum((m / a) * (l1**a + l2**a + l3**a - 3.0) for m, a in zip(self.mu, self.alpha))

    @property
    def mu0(self) -> float:
        return 0.5 * float(np.sum(self.mu * self.alpha))

    def to_vector(self):
        return np.column_stack([self.mu, self.alpha]).ravel()

    @classmethod
    def from_vector(cls, x):
        x = np.asarray(x, dtype=float)
        if x.size % 2:
            raise ParameterError("x", list(x), "pairs (mu_i, alpha_i)")
        return cls(mu=x[0::2], alpha=x[1::2])

    def to_abaqus(self) -> tuple[np.ndarray, np.ndarray]:
        """``(mu_A, alpha)`` in the Abaqus convention, ``mu_A_i = mu_i alpha_i / 2`` (Pa)."""
        return self.mu * self.alpha / 2.0, self.alpha.copy()

    @classmethod
    def from_abaqus(cls, mu, alpha) -> Ogden:
        """An Ogden model from Abaqus-convention ``mu_A_i`` (Pa) and ``alpha_i``: ``mu_i = 2 mu_A_i / alpha_i``."""
        a = np.atleast_1d(np.asarray(alpha, dtype=float))
        if np.any(a == 0):
            raise ParameterError("alpha", list(a), "non-zero exponents")
        return cls(mu=2.0 * np.atleast_1d(np.asarray(mu, dtype=float)) / a, alpha=a)


class Gent(InvariantModel):
    """Gent: ``W = -(mu Jm / 2) ln(1 - (I1 - 3)/Jm)`` (Gent 1996, Rubber Chem. Technol. 69:59).

    ``dW/dI1 = (mu/2) / (1 - (I1 - 3)/Jm)``; ``mu0 = mu``; tends to neo-Hookean as Jm -> inf. Defined only
    for ``I1 - 3 < Jm``; evaluating beyond the limit raises :class:`hea_core.errors.ModelError`.

    Parameters
    ----------
    mu : float
        Shear modulus (Pa), > 0.
    Jm : float
        Limiting value of ``I1 - 3`` (dimensionless), > 0.
    """

    param_names = ("mu", "Jm")
    name = "gent"

    def __init__(self, mu: float, Jm: float):
        if not np.isfinite(_float_or_nan(mu)) or _float_or_nan(mu) <= 0:
            raise ParameterError("mu", mu, "a finite shear modulus > 0 Pa")
        if not np.isfinite(_float_or_nan(Jm)) or _float_or_nan(Jm) <= 0:
            raise ParameterError("Jm", Jm, "a finite limit of I1 - 3 > 0")
        self.mu = float(mu)
        self.Jm = float(Jm)

    def in_domain(self, l1, l2, l3):
        I1, _ = self.invariants(np.asarray(l1, float), np.asarray(l2, float), np.asarray(l3, float))
        return I1 - 3.0 < self.Jm

    def _x(self, I1):
        x = 1.0 - (np.asarray(I1, dtype=float) - 3.0) / self.Jm
        if np.any(x <= 0):
            from hea_core.errors import ModelError

            raise ModelError(
                f"Gent model evaluated beyond its extensibility limit I1 - 3 < Jm = {self.Jm:g} "
                f"(max I1 - 3 = {float(np.max(I1)) - 3.0:.4g})"
            )
        return x

    def dW_dI1(self, I1, I2):
        return 0.5 * self.mu / self._x(I1)

    def energy_invariants(self, I1, I2):
        return -0.5 * self.mu * self.Jm * np.log(self._x(I1))

    @property
    def mu0(self) -> float:
        return self.mu

    def to_vector(self):
        return np.array([self.mu, self.Jm])

    @classmethod
    def from_vector(cls, x):
        return cls(mu=float(x[0]), Jm=float(x[1]))


#: coefficients C_i of the five-term Arruda-Boyce series (Arruda & Boyce 1993; Abaqus Theory 4.6.1)
_AB_C = (0.5, 1.0 / 20.0, 11.0 / 1050.0, 19.0 / 7000.0, 519.0 / 673750.0)


class ArrudaBoyce(InvariantModel):
    """Arruda-Boyce eight-chain model, five-term series (Arruda & Boyce 1993, J. Mech. Phys. Solids 41:389)::

        W = mu sum_{i=1..5} C_i / lambda_m^(2i-2) (I1^i - 3^i),
        C = 1/2, 1/20, 11/1050, 19/7000, 519/673750

    (the form of the Abaqus Theory Manual, 4.6.1). ``mu0 = mu (1 + 3/(5 lm^2) + 99/(175 lm^4) +
    513/(875 lm^6) + 42039/(67375 lm^8))``; tends to neo-Hookean as lambda_m -> inf.

    Parameters
    ----------
    mu : float
        Modulus parameter (Pa), > 0.
    lambda_m : float
        Locking chain stretch (dimensionless), > 1.
    """

    param_names = ("mu", "lambda_m")
    name = "arruda-boyce"

    def __init__(self, mu: float, lambda_m: float):
        if not np.isfinite(_float_or_nan(mu)) or _float_or_nan(mu) <= 0:
            raise ParameterError("mu", mu, "a finite modulus > 0 Pa")
        if not np.isfinite(_float_or_nan(lambda_m)) or _float_or_nan(lambda_m) <= 1:
            raise ParameterError("lambda_m", lambda_m, "a finite locking stretch > 1")
        self.mu = float(mu)
        self.lambda_m = float(lambda_m)

    def dW_dI1(self, I1, I2):
        I1 = np.asarray(I1, dtype=float)
        b = 1.0 / self.lambda_m**2
        return self.mu * sum((i + 1) * c * b**i * I1**i for i, c in enumerate(_AB_C))

    def energy_invariants(self, I1, I2):
        b = 1.0 / self.lambda_m**2
        return self.mu * sum(c * b**i * (I1 ** (i + 1) - 3.0 ** (i + 1)) for i, c in enumerate(_AB_C))

    @property
    def mu0(self) -> float:
        b = 1.0 / self.lambda_m**2
        return 2.0 * self.mu * sum((i + 1) * c * b**i * 3.0**i for i, c in enumerate(_AB_C))

    def to_vector(self):
        return np.array([self.mu, self.lambda_m])

    @classmethod
    def from_vector(cls, x):
        return cls(mu=float(x[0]), lambda_m=float(x[1]))


#: model name (CLI / JSON) -> class
MODELS: dict[str, type[Hyperelastic]] = {
    "neo-hookean": NeoHookean,
    "mooney-rivlin": MooneyRivlin,
    "yeoh": Yeoh,
    "ogden": Ogden,
    "gent": Gent,
    "arruda-boyce": ArrudaBoyce,
}


def model_class(name: str) -> type[Hyperelastic]:
    """The class of a model name (``"ogden"``; ``"neohookean"`` and ``"mooney_rivlin"`` also accepted)."""
    key = str(name).strip().lower().replace("_", "-")
    key = {"neohookean": "neo-hookean", "mooneyrivlin": "mooney-rivlin", "arrudaboyce": "arruda-boyce"}.get(key, key)
    try:
        return MODELS[key]
    except KeyError:
        raise InputError(f"unknown model {name!r}; expected one of {', '.join(MODELS)}", column="model") from None


def model_from_dict(d: dict) -> Hyperelastic:
    """Inverse of ``model.to_dict()``; Ogden also accepts ``"convention": "abaqus"``.

    Raises
    ------
    hea_core.errors.InputError
        Unknown model, missing or extra parameters (named).
    """
    if not isinstance(d, dict) or "model" not in d or not isinstance(d.get("params"), dict):
        raise InputError('a material model must be {"model": name, "params": {...}}', column="material_model")
    cls = model_class(d["model"])
    p = {str(k): v for k, v in d["params"].items()}
    try:
        p = {k: float(v) for k, v in p.items()}
    except (TypeError, ValueError):
        raise InputError(f"parameters of {cls.name} must be numbers, got {d['params']!r}", column="params") from None
    if cls in (Yeoh, Ogden):
        n = len(p) if cls is Yeoh else len(p) // 2
        names = cls.names_for(n)
    else:
        names = cls.param_names
    missing = [k for k in names if k not in p]
    extra = [k for k in p if k not in names]
    if missing or extra or (cls is Ogden and len(p) % 2):
        raise InputError(
            f"{cls.name} expects parameters {', '.join(names)}; missing {missing or 'none'}, "
            f"unexpected {extra or 'none'}",
            column="params",
        )
    x = [p[k] for k in names]
    if cls is Ogden and str(d.get("convention", "ogden1972")).lower() == "abaqus":
        model = Ogden.from_abaqus(mu=x[0::2], alpha=x[1::2])
    else:
        model = cls.from_vector(x)
    if d.get("source"):
        model.source = str(d["source"])
    return model
