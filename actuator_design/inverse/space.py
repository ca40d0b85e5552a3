"""The design space: which tubes the search may propose, and the fabrication limits they must keep.

Variables (pymoo mixed variables, :mod:`.problem`): the material (a choice among the
:class:`~.materials.MaterialOption` s), the wall thickness and the inner radius on a 0.5 mm grid (the step of
the cores and cavities a mould set comes in; the grid also lets the wall-moment tables of
:func:`actuator_design.bending.moment_table`, about 0.1 s each, be reused: at most 54 sections in the
default bounds), the total length (real),
and the segments: their number (1..``max_segments``), and per segment its kind (bending with the axial
fibre or extending without), its hoop turns and a length weight (segment i takes ``w_i / sum w`` of the
length). A uniform tube is one bending segment.

Fabrication limits (:meth:`Space.fabrication_violation`, a constraint, not a bound, so the search can see
how far off a design is):

- wall thickness >= :data:`MIN_WALL_M` (1.5 mm, the thinnest wall the moulds cast reliably: the issue's
  limit; the bounds may not go below it);
- turn pitch >= the yarn's diameter in every segment: ``N_i d_f <= L_i`` (one winding layer);
- length, inner radius and wall within the given bounds (the variables' bounds);
- every segment at least :data:`MIN_SEGMENT_M` long (10 mm: a shorter segment cannot be wound or clamped).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from actuator_design.geometry import FIBER_DIAMETER_M, SEGMENT_KINDS, Design, Segment
from hea_core.errors import InputError

#: thinnest wall (m) a design may have (fabrication limit)
MIN_WALL_M = 1.5e-3
#: shortest segment (m)
MIN_SEGMENT_M = 10e-3
#: grid of wall and inner radius (m)
GRID_M = 5e-4


def _pair(v, name, unit, scale, minimum=0.0):
    try:
        lo, hi = (float(x) for x in v)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be [low, high] in {unit}, got {v!r}", column=name) from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo < minimum or hi < lo:
        raise InputError(
            f"{name} must be [low, high] in {unit} with {minimum:g} <= low <= high, got {v!r}", column=name
        )
    return lo * scale, hi * scale


@dataclass(frozen=True)
class Space:
    """Bounds of the search (SI) and the materials to consider."""

    materials: tuple
    turns: tuple = (20, 400)
    wall_m: tuple = (MIN_WALL_M, 4e-3)
    r_in_m: tuple = (3e-3, 7e-3)
    length_m: tuple = (0.08, 0.25)
    segments: tuple = (1, 1)
    fiber_diameter_m: float = FIBER_DIAMETER_M
    cap_material: str = "VHB4910"

    def __post_init__(self):
        if not self.materials:
            raise InputError("no material to consider", column="materials")
        names = [m.name for m in self.materials]
        if len(set(names)) != len(names):
            raise InputError(f"a material is listed twice: {', '.join(names)}", column="materials")
        if self.wall_m[0] < MIN_WALL_M - 1e-12:
            raise InputError(
                f"wall bounds start at {self.wall_m[0] * 1e3:g} mm, below the fabrication limit "
                f"{MIN_WALL_M * 1e3:g} mm",
                column="wall",
            )
        lo, hi = self.segments
        if not (1 <= lo <= hi <= 4):
            raise InputError(f"segments {lo}-{hi}: expected 1 <= low <= high <= 4", column="segments")
        if self.turns[0] < 0 or self.turns[1] < self.turns[0]:
            raise InputError(f"turns {self.turns}: expected 0 <= low <= high", column="turns")
        if self.length_m[0] < MIN_SEGMENT_M * self.segments[1]:
            raise InputError(
                f"shortest length {self.length_m[0] * 1e3:g} mm cannot hold {self.segments[1]} segments of at "
                f"least {MIN_SEGMENT_M * 1e3:g} mm",
                column="length",
            )

    @classmethod
    def from_dict(cls, materials, d: dict) -> Space:
        """From a targets file's ``[space]`` (units in the keys: ``wall_mm``, ``r_in_mm``, ``length_mm``
        as [low, high], ``turns`` [low, high], ``segments`` [low, high] or a number)."""
        known = {"turns", "wall_mm", "r_in_mm", "length_mm", "segments"}
        extra = sorted(set(d) - known)
        if extra:
            raise InputError(f"[space]: unknown key(s) {', '.join(extra)}; expected {', '.join(sorted(known))}")
        kw = {}
        if "turns" in d:
            lo, hi = _pair(d["turns"], "turns", "turns", 1.0)
            kw["turns"] = (int(lo), int(hi))
        for key, field in (("wall_mm", "wall_m"), ("r_in_mm", "r_in_m"), ("length_mm", "length_m")):
            if key in d:
                kw[field] = _pair(d[key], key, "mm", 1e-3)
        if "segments" in d:
            s = d["segments"]
            s = [s, s] if isinstance(s, int) else s
            lo, hi = _pair(s, "segments", "segments", 1.0, 1.0)
            kw["segments"] = (int(lo), int(hi))
        return cls(tuple(materials), **kw)

    # --- variables ------------------------------------------------------------------------------
    def grid(self, bounds) -> tuple[int, int]:
        """Integer grid bounds (units of :data:`GRID_M`) of a length interval."""
        return int(math.ceil(bounds[0] / GRID_M - 1e-9)), int(math.floor(bounds[1] / GRID_M + 1e-9))

    def design(self, x: dict) -> tuple[Design, object]:
        """``(Design, MaterialOption)`` of one point of the search (``x``: the variables by name)."""
        opt = self.material(x["material"])
        wall = int(x["wall"]) * GRID_M
        r_in = int(x["r_in"]) * GRID_M
        L = float(x["length"])
        n = int(x.get("n_seg", self.segments[0]))
        if n == 1 and self.segments[1] == 1:
            segs = [Segment(L, int(x["turns_0"]), "bending")]
        else:
            w = [float(x[f"w_{i}"]) for i in range(n)]
            tot = sum(w)
            segs = [Segment(L * wi / tot, int(x[f"turns_{i}"]), str(x[f"kind_{i}"])) for i, wi in enumerate(w)]
        d = Design.from_segments(
            segs,
            r_out_m=r_in + wall,
            r_in_m=r_in,
            material=opt.library_name or opt.name,
            fiber_diameter_m=self.fiber_diameter_m,
            cap_material=self.cap_material,
            material_model=opt.model,
        )
        return d, opt

    def material(self, name):
        for m in self.materials:
            if m.name == name:
                return m
        raise InputError(f"material {name!r} is not among those considered", column="material")

    def fabrication_violation(self, design) -> float:
        """How far ``design`` breaks the fabrication limits (<= 0: within them), as a relative excess."""
        v = [
            MIN_WALL_M / design.wall_thickness_m - 1.0,
            max(s.fiber_turns * self.fiber_diameter_m / s.length_m for s in design.segments) - 1.0,
            MIN_SEGMENT_M / min(s.length_m for s in design.segments) - 1.0,
        ]
        return max(v)

    def to_dict(self) -> dict:
        return {
            "materials": [m.name for m in self.materials],
            "turns": list(self.turns),
            "wall_mm": [v * 1e3 for v in self.wall_m],
            "r_in_mm": [v * 1e3 for v in self.r_in_m],
            "length_mm": [v * 1e3 for v in self.length_m],
            "segments": list(self.segments),
            "segment_kinds": list(SEGMENT_KINDS),
            "fiber_diameter_mm": self.fiber_diameter_m * 1e3,
            "fabrication": f"wall >= {MIN_WALL_M * 1e3:g} mm, pitch >= yarn diameter "
            f"({self.fiber_diameter_m * 1e3:g} mm) in every segment, segments >= {MIN_SEGMENT_M * 1e3:g} mm; "
            f"wall and inner radius on a {GRID_M * 1e3:g} mm grid",
        }


def variables_of(design, material_name: str) -> dict:
    """The search variables of ``design`` (the inverse of :meth:`Space.design`, up to the grid)."""
    x = {
        "material": material_name,
        "wall": int(round(design.wall_thickness_m / GRID_M)),
        "r_in": int(round(design.r_in_m / GRID_M)),
        "length": design.length_m,
        "n_seg": len(design.segments),
    }
    for i, s in enumerate(design.segments):
        x[f"turns_{i}"] = s.fiber_turns
        x[f"kind_{i}"] = s.kind
        x[f"w_{i}"] = s.length_m / design.length_m
    return x
