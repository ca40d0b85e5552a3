"""The actuator's geometry: a fiber-reinforced elastomer tube (Kelageri et al., Appendix).

An elastomer tube (length L, outer radius r_o, inner radius r_i) closed at the tip by a cap, with one
inextensible aramid fiber laid along one side on the outer wall (the strain-limiting layer) and N hoop
turns of the same fiber wound over the length. Pressurised water bends it toward the layer.

Derived quantities (all SI):

- pitch ``p = L / N`` (m; infinite for N = 0) and winding angle ``alpha = atan(2 pi r_o N / L)`` (rad,
  measured from the tube axis; 90 deg is a pure hoop turn), Polygerinos et al. 2015, IEEE T-RO 31(3).
- first moment of the bore about the layer ``Q = pi r_i^2 r_o`` (m^3): the bore's centroid is r_o from a
  layer on the outer wall, so the pressure on the cap, ``P pi r_i^2``, acts with arm r_o (M = P Q).
- second moment of the wall about the layer
  ``I_layer = pi/4 (r_o^4 - r_i^4) + pi (r_o^2 - r_i^2) r_o^2`` (m^4, parallel-axis theorem).

The fiber: Technora T-240 (Teijin). The paper gives no yarn count. **Assumption**: a 1670 dtex yarn (a
standard Technora count) of density 1390 kg/m^3 (Teijin's published fibre density) packed at 0.75 gives
``d_f = sqrt(4 * 1.67e-4 / (1390 * 0.75 * pi)) = 0.452 mm``; :data:`FIBER_DIAMETER_M` is 0.45 mm. With it,
170 mm holds at most L/d_f = 377 close-packed turns in one layer, so N = 400 needs a second layer
(flagged by :attr:`Design.winding_fits`).

Segments in series (Connolly, Walsh & Bertoldi 2017, PNAS 114(1) 51-56: segments of different fibre
reinforcement along one tube): the tube may be 1-4 :class:`Segment` s from base to tip, each with its own
turns and either **bending** (the axial fibre runs along it: it curves toward the layer) or **extending**
(no axial fibre: it lengthens). Section, material and cap are the tube's. A uniform tube is one bending
segment; ``Design.segments`` always lists the segments (:meth:`Design.from_segments` builds a segmented
design). The responses are :func:`actuator_design.evaluate.evaluate`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, field
from functools import lru_cache

from elastomers.hardness import default_model
from elastomers.library import get_material
from hea_core import paper
from hea_core.errors import InputError, ParameterError

#: assumed Technora T-240 yarn diameter (m); derivation in the module docstring
FIBER_DIAMETER_M = 4.5e-4
#: Technora tensile modulus (Pa), Teijin technical data (70 GPa); used only through Halpin-Tsai, where any
#: fibre/elastomer ratio above ~1e3 gives the same result to 0.3 %
FIBER_MODULUS_PA = 70e9
#: Technora fibre density (kg/m^3), Teijin technical data
FIBER_DENSITY_KG_PER_M3 = 1390.0
#: packing fraction assumed for the yarn cross-section
FIBER_PACKING = 0.75
#: water at 20 C (kg/m^3), the drive's medium
WATER_DENSITY_KG_PER_M3 = 998.2
#: PDMS density fallback (kg/m^3) when elastomers.library is not available: Dow Sylgard 184 data sheet 1.03 g/cm^3
PDMS_DENSITY_FALLBACK = 1030.0

CAPS = {"VHB4910": 1.5e-3, "NR": 15e-3}
#: segment kinds: with the axial fibre (bends toward it) or without (extends)
SEGMENT_KINDS = ("bending", "extending")
#: at most this many segments in series
MAX_SEGMENTS = 4


def _length(name, v) -> float:
    # numbers.Real: numpy scalars (float32, int64) are lengths too; bools and strings are not
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v <= 0:
        raise ParameterError(name, v, "a finite length > 0 m")
    return float(v)


def _turns(name, n) -> int:
    if isinstance(n, bool) or not isinstance(n, numbers.Real) or not float(n).is_integer() or n < 0:
        raise ParameterError(name, n, "an integer >= 0")
    return int(n)


@dataclass(frozen=True)
class Segment:
    """One segment of a tube in series (SI).

    Parameters
    ----------
    length_m : float
        Its length along the tube (m), > 0.
    fiber_turns : int
        Hoop turns over the segment, >= 0.
    kind : str
        ``"bending"`` (the axial fibre runs along this segment) or ``"extending"`` (no axial fibre).
    """

    length_m: float
    fiber_turns: int
    kind: str = "bending"

    def __post_init__(self):
        object.__setattr__(self, "length_m", _length("segment length_m", self.length_m))
        object.__setattr__(self, "fiber_turns", _turns("segment fiber_turns", self.fiber_turns))
        if self.kind not in SEGMENT_KINDS:
            raise ParameterError("segment kind", self.kind, " or ".join(SEGMENT_KINDS))

    @property
    def bending(self) -> bool:
        return self.kind == "bending"

    @property
    def pitch_m(self) -> float:
        return math.inf if self.fiber_turns == 0 else self.length_m / self.fiber_turns


def _segment(s, i) -> Segment:
    if isinstance(s, Segment):
        return s
    if isinstance(s, dict):
        try:
            return Segment(s["length_m"], s["fiber_turns"], s.get("kind", "bending"))
        except KeyError as exc:
            raise ParameterError(
                f"segments[{i}]", s, f"an object with length_m and fiber_turns (missing {exc})"
            ) from None
    raise ParameterError(f"segments[{i}]", s, "a Segment or an object with length_m, fiber_turns, kind")


#: most layers of close-packed turns a winding may have: N d_f <= MAX_WINDING_LAYERS L. The paper's
#: winding is one layer (240 turns of 0.45 mm on 170 mm); ten is far beyond any wound tube, and refuses
#: the typo (1e9 turns) before a mesh or a sweep sizes itself by it
MAX_WINDING_LAYERS = 10


def max_turns(length_m: float, fiber_diameter_m: float = FIBER_DIAMETER_M) -> int:
    """Most hoop turns ``MAX_WINDING_LAYERS L / d_f`` a tube of length ``length_m`` (m) can carry."""
    return int(MAX_WINDING_LAYERS * length_m / fiber_diameter_m)


@dataclass(frozen=True)
class Design:
    """One actuator design (SI units).

    Parameters
    ----------
    length_m : float
        Active (bending) length L (m), > 0. Paper: 0.17.
    r_out_m, r_in_m : float
        Outer and inner radius (m), 0 < r_in < r_out. Paper: 0.008 and 0.005.
    fiber_turns : int
        Number N of hoop turns over the length, >= 0. Paper's chosen design: 240.
    material : str
        Material name in ``elastomers.library`` (PUR, TPE, NR, PDMS, ...).
    fiber_diameter_m : float
        Yarn diameter d_f (m), > 0; default the stated assumption :data:`FIBER_DIAMETER_M`.
    cap_material : str
        ``"VHB4910"`` (1.5 mm acrylic foam tape, the commercial tubes) or ``"NR"`` (15 mm NR cap).
    cap_length_m : float or None
        Cap length (m); None takes the paper's value for ``cap_material``.
    winding_stiffening : bool
        Whether the dense winding stiffens the outer wall skin (Halpin-Tsai, :mod:`actuator_design.turns`).
        Off by default: the FEM (discrete stiff rings on the wall) shows no such stiffening.
    material_model : elastomers.hyperelastic.Hyperelastic or None
        A fitted model; None uses ``elastomers.hardness.default_model(material)`` (neo-Hookean from Shore A,
        method stated in :meth:`model_source`).
    segments : tuple of Segment
        The segments from base to tip; empty (the default) is one bending segment of ``length_m`` and
        ``fiber_turns``. Given, their lengths must sum to ``length_m`` and their turns to ``fiber_turns``
        (:meth:`from_segments` sets both). Always filled after construction.
    """

    length_m: float = paper.LENGTH_M
    r_out_m: float = paper.R_OUT_M
    r_in_m: float = paper.R_IN_M
    fiber_turns: int = paper.CHOSEN_TURNS
    material: str = "PDMS"
    fiber_diameter_m: float = FIBER_DIAMETER_M
    cap_material: str = "VHB4910"
    cap_length_m: float | None = None
    winding_stiffening: bool = False
    material_model: object = field(default=None, compare=False, repr=False)
    segments: tuple = ()

    def __post_init__(self):
        for name in ("length_m", "r_out_m", "r_in_m", "fiber_diameter_m"):
            object.__setattr__(self, name, _length(name, getattr(self, name)))
        if self.r_in_m >= self.r_out_m:
            raise ParameterError("r_in_m", self.r_in_m, f"< r_out_m = {self.r_out_m} m")
        if self.fiber_diameter_m >= self.r_out_m - self.r_in_m:
            raise ParameterError(
                "fiber_diameter_m", self.fiber_diameter_m, f"< wall thickness {self.r_out_m - self.r_in_m} m"
            )
        n = _turns("fiber_turns", self.fiber_turns)
        if n > max_turns(self.length_m, self.fiber_diameter_m):
            raise ParameterError(
                "fiber_turns",
                n,
                f"<= {max_turns(self.length_m, self.fiber_diameter_m)} ({MAX_WINDING_LAYERS} layers of "
                f"{self.fiber_diameter_m * 1e3:g} mm yarn over {self.length_m * 1e3:g} mm)",
            )
        object.__setattr__(self, "fiber_turns", n)
        self._check_segments()
        if self.cap_material not in CAPS:
            raise ParameterError("cap_material", self.cap_material, f"one of {', '.join(CAPS)}")
        if self.cap_length_m is None:
            object.__setattr__(self, "cap_length_m", CAPS[self.cap_material])
        elif (
            isinstance(self.cap_length_m, bool)
            or not isinstance(self.cap_length_m, numbers.Real)
            or not math.isfinite(self.cap_length_m)
            or self.cap_length_m < 0
        ):
            raise ParameterError("cap_length_m", self.cap_length_m, ">= 0 m")
        if not isinstance(self.material, str) or not self.material.strip():
            raise ParameterError("material", self.material, "a material name")

    def _check_segments(self):
        segs = self.segments
        if isinstance(segs, (str, bytes, dict)) or not hasattr(segs, "__len__"):
            raise ParameterError("segments", segs, "a list of segments")
        if len(segs) == 0:
            segs = (Segment(self.length_m, self.fiber_turns, "bending"),)
        segs = tuple(_segment(s, i) for i, s in enumerate(segs))
        for i, seg in enumerate(segs):
            if seg.fiber_turns > max_turns(seg.length_m, self.fiber_diameter_m):
                raise ParameterError(
                    f"segments[{i}].fiber_turns",
                    seg.fiber_turns,
                    f"<= {max_turns(seg.length_m, self.fiber_diameter_m)} ({MAX_WINDING_LAYERS} layers over "
                    f"{seg.length_m * 1e3:g} mm)",
                )
        if len(segs) > MAX_SEGMENTS:
            raise ParameterError("segments", len(segs), f"1 to {MAX_SEGMENTS} segments")
        total = sum(s.length_m for s in segs)
        if abs(total - self.length_m) > 1e-9 * self.length_m:
            raise ParameterError(
                "length_m", self.length_m, f"the segments' total {total:g} m (Design.from_segments sets it)"
            )
        turns = sum(s.fiber_turns for s in segs)
        if turns != self.fiber_turns:
            raise ParameterError(
                "fiber_turns", self.fiber_turns, f"the segments' total {turns} (Design.from_segments sets it)"
            )
        object.__setattr__(self, "segments", segs)

    @classmethod
    def from_segments(cls, segments, **fields) -> Design:
        """A design of ``segments`` (Segment or dicts with ``length_m``, ``fiber_turns``, ``kind``), base
        to tip; ``length_m`` and ``fiber_turns`` are their sums, the other ``fields`` as in :class:`Design`."""
        if isinstance(segments, (str, bytes, dict)) or not hasattr(segments, "__len__") or len(segments) == 0:
            raise ParameterError("segments", segments, f"a list of 1 to {MAX_SEGMENTS} segments")
        segs = tuple(_segment(s, i) for i, s in enumerate(segments))
        for k in ("length_m", "fiber_turns", "segments"):
            if k in fields:
                raise ParameterError(k, fields[k], "not given with from_segments (the segments set it)")
        return cls(
            length_m=sum(s.length_m for s in segs),
            fiber_turns=sum(s.fiber_turns for s in segs),
            segments=segs,
            **fields,
        )

    @property
    def uniform(self) -> bool:
        """True for the plain tube: one bending segment over the whole length."""
        return len(self.segments) == 1 and self.segments[0].bending

    @property
    def bending_length_m(self) -> float:
        """Length carrying the axial fibre (m): the bending segments'."""
        return sum(s.length_m for s in self.segments if s.bending)

    # --- geometry ---------------------------------------------------------------------------------
    @property
    def wall_thickness_m(self) -> float:
        return self.r_out_m - self.r_in_m

    @property
    def pitch_m(self) -> float:
        """Turn pitch L/N (m); ``inf`` for N = 0."""
        return math.inf if self.fiber_turns == 0 else self.length_m / self.fiber_turns

    @property
    def winding_angle_rad(self) -> float:
        """``atan(2 pi r_o N / L)`` (rad from the tube axis; segmented: over the whole tube)."""
        return math.atan(2.0 * math.pi * self.r_out_m * self.fiber_turns / self.length_m)

    @property
    def winding_fits(self) -> bool:
        """True when every segment's turns fit side by side in one layer (N d_f <= L)."""
        return all(s.fiber_turns * self.fiber_diameter_m <= s.length_m for s in self.segments)

    @property
    def bore_area_m2(self) -> float:
        return math.pi * self.r_in_m**2

    @property
    def wall_area_m2(self) -> float:
        return math.pi * (self.r_out_m**2 - self.r_in_m**2)

    @property
    def Q_m3(self) -> float:
        """First moment of the bore about the layer, ``pi r_i^2 r_o`` (m^3)."""
        return self.bore_area_m2 * self.r_out_m

    @property
    def I_layer_m4(self) -> float:
        """Second moment of the wall about the layer (m^4)."""
        ro, ri = self.r_out_m, self.r_in_m
        return math.pi / 4.0 * (ro**4 - ri**4) + self.wall_area_m2 * ro**2

    @property
    def bore_volume_m3(self) -> float:
        """Unpressurised bore volume ``V0 = pi r_i^2 L`` (m^3)."""
        return self.bore_area_m2 * self.length_m

    # --- material ---------------------------------------------------------------------------------
    def model(self):
        """The hyperelastic model used: ``material_model`` or the Shore-A neo-Hookean default."""
        if self.material_model is not None:
            return self.material_model
        return _default_model(self.material)

    def model_source(self) -> str:
        m = self.model()
        return getattr(m, "source", f"{type(m).__name__} given by the caller")

    @property
    def density_kg_per_m3(self) -> float:
        """Elastomer density from ``elastomers.library`` (fallback: PDMS 1030 kg/m^3, Sylgard 184)."""
        return _density(self.material)

    # --- masses (kg) ------------------------------------------------------------------------------
    @property
    def fiber_linear_density_kg_per_m(self) -> float:
        return FIBER_DENSITY_KG_PER_M3 * FIBER_PACKING * math.pi * self.fiber_diameter_m**2 / 4.0

    @property
    def elastomer_mass_kg(self) -> float:
        """Wall plus a solid cap of the tube's outer section (cap density taken as the wall's)."""
        return self.density_kg_per_m3 * (
            self.wall_area_m2 * self.length_m + math.pi * self.r_out_m**2 * self.cap_length_m
        )

    @property
    def fiber_mass_kg(self) -> float:
        turn = 2.0 * math.pi * (self.r_out_m + self.fiber_diameter_m / 2.0)
        return self.fiber_linear_density_kg_per_m * (self.fiber_turns * turn + self.bending_length_m)

    @property
    def water_mass_kg(self) -> float:
        return WATER_DENSITY_KG_PER_M3 * self.bore_volume_m3

    @property
    def mass_kg(self) -> float:
        """Dry mass: elastomer, cap and fiber (kg). Water is :attr:`water_mass_kg`."""
        return self.elastomer_mass_kg + self.fiber_mass_kg

    @property
    def linear_weight_density_kg_per_m(self) -> float:
        """Mass per length of the water-filled tube (wall + water + fiber, no cap) (kg/m)."""
        return (
            self.density_kg_per_m3 * self.wall_area_m2
            + WATER_DENSITY_KG_PER_M3 * self.bore_area_m2
            + self.fiber_mass_kg / self.length_m
        )

    @property
    def cap_mass_kg(self) -> float:
        return self.density_kg_per_m3 * math.pi * self.r_out_m**2 * self.cap_length_m

    # --- serialisation ----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The design fields (SI) plus derived winding data, for design.json and CLI output."""
        d = asdict(self)
        d.pop("material_model")
        d["segments"] = [asdict(s) for s in self.segments]
        d["cap"] = f"{self.cap_material} {self.cap_length_m * 1e3:g} mm"
        d["winding_angle_deg"] = math.degrees(self.winding_angle_rad)
        d["pitch_m"] = None if self.fiber_turns == 0 else self.pitch_m
        d["wall_thickness_m"] = self.wall_thickness_m
        d["winding_fits_one_layer"] = self.winding_fits
        d["strain_limiting_layer"] = "one Technora T-240 yarn along the outer wall (inextensible)"
        return d

    def replace(self, **changes) -> Design:
        """A copy with ``changes``; on a uniform tube a new ``length_m`` or ``fiber_turns`` carries its one
        segment along (a segmented design takes new ``segments`` instead)."""
        import dataclasses

        if "segments" not in changes and ("length_m" in changes or "fiber_turns" in changes):
            if not self.uniform:
                raise ParameterError(
                    "length_m" if "length_m" in changes else "fiber_turns",
                    changes.get("length_m", changes.get("fiber_turns")),
                    "new segments for a segmented design (its segments set length and turns)",
                )
            changes["segments"] = ()
        return dataclasses.replace(self, **changes)


@lru_cache(maxsize=64)
def _default_model(material: str):
    """Shore-A neo-Hookean of a library material, memoised (the library is read-only data)."""
    import warnings

    with warnings.catch_warnings():
        # the out-of-range note is carried in model.source and reported by Design.model_source()
        warnings.simplefilter("ignore")
        return default_model(material)


@lru_cache(maxsize=64)
def _density(material: str) -> float:
    try:
        return float(get_material(material).density_kg_per_m3)
    except InputError:
        import warnings

        from hea_core.errors import HEAWarning

        warnings.warn(
            f"material {material!r} is not in elastomers.library: density {PDMS_DENSITY_FALLBACK:g} "
            "kg/m^3 (PDMS, Sylgard 184 data sheet) assumed for its weight",
            HEAWarning,
            stacklevel=3,
        )
        return PDMS_DENSITY_FALLBACK


def design_from_dict(d: dict, material_model=None) -> Design:
    """Build a :class:`Design` from :meth:`Design.to_dict` output (derived keys are ignored)."""
    keys = (
        "length_m",
        "r_out_m",
        "r_in_m",
        "fiber_turns",
        "material",
        "fiber_diameter_m",
        "cap_material",
        "cap_length_m",
        "winding_stiffening",
    )
    kw = {k: d[k] for k in keys if k in d}
    segs = d.get("segments")
    if segs:
        if not isinstance(segs, list):
            raise ParameterError("segments", segs, "a list of segments")
        return Design(**kw, segments=tuple(_segment(s, i) for i, s in enumerate(segs)), material_model=material_model)
    return Design(**kw, material_model=material_model)
