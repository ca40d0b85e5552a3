"""PI position law with conditional-integration anti-windup (the outer loop of the cascade).

The paper suggests "an inner-outer loop configuration with a PI position control" over the model-based
pressure loop (abstract). Law, evaluated every controller period ``h``::

    u* = u_ff + kp e + ki (I + e h)                 (trial output with this period's error integrated)
    I <- I + e h                only if u_min < u* < u_max   (else the integrator holds: anti-windup)
    u  = clip(u_ff + kp e + ki I, u_min, u_max)

``u`` is the pressure reference (Pa) for the inner loop, ``e = y_target - y`` (m), ``u_ff`` the static
feedforward (the pressure the design's tip map needs for the target). Conditional integration ("clamping")
is the standard anti-windup of Astrom & Hagglund 2006, *Advanced PID Control*, section 3.5: while the output
saturates, the integrator does not grow, so the loop leaves saturation as soon as the error changes sign.
"""

from __future__ import annotations


def pi_step(integral, error, h, kp, ki, u_ff, u_min, u_max):
    """One PI update; returns ``(u, integral)`` (see the module docstring for the law and its units)."""
    trial = u_ff + kp * error + ki * (integral + error * h)
    if u_min < trial < u_max:
        integral = integral + error * h
    u = u_ff + kp * error + ki * integral
    return min(max(u, u_min), u_max), integral
