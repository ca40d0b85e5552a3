"""Strength margin: the largest wall stretch against a stated fraction of the elongation at break.

The wall's largest principal stretch lambda_max over the working range comes from the model
(:func:`actuator_design.evaluate.evaluate`: the far-side axial stretch ``1 + 2 kappa lambda_2 r_o``, the
bore's hoop stretch, the ballooning between turns, an extending segment's stretch) and, for the chosen
design, from the FEM (``wall_stretch_far_side_max``). The criterion is on the engineering strain::

    lambda_max - 1 <= f eps_b          (f: the stated fraction, e.g. 0.5; eps_b: strain at break)

expressed as the margin ``(lambda_max - 1) / (f eps_b) - 1`` (<= 0: within). This is a stretch criterion
of a uniaxial test applied to a multiaxial state (a first screening, not a fatigue or tear analysis).
Where the material's elongation at break is not known the margin is ``None`` and the answer says
"unknown"; nothing is assumed for it.
"""

from __future__ import annotations


def strength_margin(max_stretch: float, option, fraction: float | None) -> float | None:
    """``(lambda_max - 1) / (fraction eps_b) - 1``; None when no fraction is asked or eps_b is unknown."""
    if fraction is None or option is None or option.elongation_at_break is None:
        return None
    return (float(max_stretch) - 1.0) / (float(fraction) * float(option.elongation_at_break)) - 1.0


def strength_report(max_stretch: float, option, fraction: float | None) -> dict:
    """The margin with its inputs, "unknown" spelt out where the elongation at break is not known."""
    eab = None if option is None else option.elongation_at_break
    margin = strength_margin(max_stretch, option, fraction if fraction is not None else 1.0)
    return {
        "max_wall_stretch": float(max_stretch),
        "max_wall_strain_pct": 100.0 * (float(max_stretch) - 1.0),
        "elongation_at_break_pct": None if eab is None else 100.0 * eab,
        "elongation_source": "unknown" if option is None else option.elongation_source,
        "fraction": fraction,
        "strain_over_elongation_at_break": None if eab is None else (float(max_stretch) - 1.0) / eab,
        "verdict": "unknown (no elongation at break for this material)"
        if eab is None
        else ("within" if margin <= 0 else "beyond")
        + f" {fraction if fraction is not None else 1.0:g} x the elongation at break",
    }
