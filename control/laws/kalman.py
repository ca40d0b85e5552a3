"""Scalar Kalman filter of a random-walk state (the bias of the model's tip estimate,
:mod:`control.controllers.fusion`).

Model (Kalman 1960; e.g. Simon 2006, *Optimal State Estimation*, ch. 5)::

    b_k = b_{k-1} + w,   w ~ N(0, q h)          (random walk, q in m^2/s, h the time since the last update)
    z_k = y_m + b_k + v, v ~ N(0, r)            (measurement, r in m^2)

Update (predict, then correct)::

    P- = P + q h,   K = P- / (P- + r),   b <- b + K (z - y_m - b),   P <- (1 - K) P-

With a fixed interval the prior variance converges to the positive root of ``P^2 - Q P - Q r = 0``
(``Q = q h``), so the steady-state gain is (:func:`steady_state_gain`)::

    P-_ss = (Q + sqrt(Q^2 + 4 Q r)) / 2,        K_ss = P-_ss / (P-_ss + r)
"""

from __future__ import annotations

import math


def kalman_update(b, P, z, y_model, q, r, h):
    """One predict-correct step; returns ``(b, P, K)`` (see the module docstring).

    Examples
    --------
    P = 1e-8 m^2, q h = 1e-8 m^2 and r = 1e-8 m^2: P- = 2e-8, K = 2/3, so a measurement 1 mm above the
    model moves the bias by 2/3 mm and leaves P = 2e-8 / 3:

    >>> b, P, K = kalman_update(0.0, 1e-8, 0.051, 0.05, 1e-7, 1e-8, 0.1)
    >>> print(f"{b:.6g} {P:.6g} {K:.6g}")
    0.000666667 6.66667e-09 0.666667
    """
    P_prior = P + q * max(0.0, h)
    K = P_prior / (P_prior + r)
    b = b + K * (z - (y_model + b))
    return b, (1.0 - K) * P_prior, K


def steady_state_gain(q, r, h):
    """Closed-form steady-state Kalman gain of the scalar random walk sampled every ``h`` (module docstring).

    Examples
    --------
    With Q = q h = r the prior is r (1 + sqrt 5) / 2 and the gain the golden ratio's inverse, 0.618:

    >>> round(steady_state_gain(1e-7, 1e-8, 0.1), 6)
    0.618034
    """
    Q = q * h
    P_prior = 0.5 * (Q + math.sqrt(Q * Q + 4.0 * Q * r))
    return P_prior / (P_prior + r)
