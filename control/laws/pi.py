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
    """One PI update; returns ``(u, integral)`` (see the module docstring for the law and its units).

    Examples
    --------
    kp = 500 kPa/m, ki = 2500 kPa/(m s), 1 mm of error over h = 0.1 s on a 100 kPa feedforward: the
    integral grows to 1e-4 m s and u = 100e3 + 500e3 1e-3 + 2500e3 1e-4 = 100.75 kPa. A 1 m error saturates
    at 300 kPa and the integrator holds:

    >>> pi_step(0.0, 1e-3, 0.1, 500e3, 2500e3, 100e3, 0.0, 300e3)
    (100750.0, 0.0001)
    >>> pi_step(0.0, 1.0, 0.1, 500e3, 2500e3, 100e3, 0.0, 300e3)
    (300000.0, 0.0)
    """
    trial = u_ff + kp * error + ki * (integral + error * h)
    if u_min < trial < u_max:
        integral = integral + error * h
    u = u_ff + kp * error + ki * integral
    return min(max(u, u_min), u_max), integral
