"""On/off valve armature: delay, movement time and sticking time for opening and for closing.

The paper models the armature "based on three parameters: 1) delay, 2) movement time, and 3) sticking
time as detailed in [Schepers 2011]". That reference was not available to us; this is our reading,
stated so it can be checked and replaced:

* **delay** ``t_d``: after a command edge (0 -> 1 opens, 1 -> 0 closes) the armature keeps doing what it
  did for ``t_d`` (the coil current builds up or decays); ``t_d,open`` and ``t_d,close`` differ.
* **movement time** ``t_m``: the armature then moves at constant speed, so the opening ``op`` ramps
  linearly over the full stroke in ``t_m,open`` (opening) or ``t_m,close`` (closing). A reversal in
  mid-stroke starts from the current opening after the new delay.
* **sticking time** ``t_s``: after it reaches an end stop the armature stays there at least ``t_s``
  (hydraulic adhesion and residual magnetism hold it), so a new movement starts at
  ``max(t_edge + t_d, t_arrive + t_s)``.

With all times zero the valve is ideal (``op = u``). For a single pulse of command length ``T`` that is
long enough to open fully and stay open past its sticking time (``T + t_d,close >= t_d,open + t_m,open +
t_s``) the time integral of the opening is::

    int op dt = T + t_d,close - t_d,open - t_m,open / 2 + t_m,close / 2            (seconds)

which :func:`pulse_open_integral` returns and the tests check against the simulator. The default timings
(:class:`control.plant.params.ValveTiming`) are assumptions for a small 0.7 mm solenoid seat valve, chosen so
that a 5 ms pulse (the paper's shortest accepted command) opens fully: opening delay 1.5 ms, opening
movement 2.0 ms, closing delay 1.0 ms, closing movement 1.5 ms, sticking 0.5 ms; a 5 ms pulse then passes
the volume of an ideal 4.25 ms pulse.

Partial opening. The armature reaches full stroke ``t_d,open + t_m,open`` (3.5 ms by default) after an
opening edge and is closed again ``t_d,close + t_m,close`` (2.5 ms) after a closing edge, so a command
pulse of at least 5 ms (the paper's shortest) always opens it fully. Only a carrier faster than the
armature (on and off times below about 3.5 ms) keeps it turning in mid-stroke, i.e. partly open; the
model supports that (a reversal starts from the current opening), the paper's 5 ms limit excludes it.

State of one valve: the block :data:`STATE` (6 floats; offsets ``V``); its timings: :data:`TIMING`.
"""

from __future__ import annotations

import math

from numba import njit

from control.layout import Field, Layout

#: one valve's state block (the values are those of a closed valve at rest, :func:`valve_init`)
STATE = Layout(
    "valve state",
    [
        Field("opening", "1", 0.0, "armature opening, 0 closed .. 1 fully open"),
        Field("target", "1", 0.0, "the end stop the armature moves to"),
        Field("pending", "1", -1.0, "the target of the next movement after its delay, -1 for none"),
        Field("pending_start", "s", 0.0, "time the pending movement may start (edge + delay)"),
        Field("arrival", "s", -1e30, "time the armature reached its last end stop"),
        Field("last_command", "1", 0.0, "the command of the previous step"),
    ],
)
V = STATE.at
V_SIZE = STATE.size
#: one valve's armature timings (assumed for a small 0.7 mm solenoid seat valve; module docstring)
TIMING = Layout(
    "valve timing",
    [
        Field("delay_open", "s", 1.5e-3, "opening delay t_d,open after a 0 -> 1 edge"),
        Field("move_open", "s", 2.0e-3, "full-stroke opening movement t_m,open"),
        Field("delay_close", "s", 1.0e-3, "closing delay t_d,close after a 1 -> 0 edge"),
        Field("move_close", "s", 1.5e-3, "full-stroke closing movement t_m,close"),
        Field("stick", "s", 0.5e-3, "sticking time t_s at an end stop"),
    ],
)


def pulse_open_integral(T_s, delay_open_s, move_open_s, delay_close_s, move_close_s, stick_s=0.0):
    """Time integral of the opening (s) for one command pulse of length ``T_s`` from rest (closed).

    When the valve reaches full opening before it starts closing (``T + t_d,close >= t_d,open +
    t_m,open``) the closing starts at ``max(T + t_d,close, t_d,open + t_m,open + t_s)`` (the sticking
    time holds it at the stop) and the integral is the module docstring's formula with that start.
    Otherwise the armature turns in mid-stroke and the integral is
    ``((T + t_d,close - t_d,open)^2 / t_m,open) / 2 * (1 + t_m,close / t_m,open)``. A pulse that ends
    within the opening delay (``T <= t_d,open``) never moves the armature: the closing edge replaces the
    pending opening, as in :func:`valve_step`.

    Examples
    --------
    The paper's shortest command, 5 ms, with the default timings: 5 + 1.0 - 1.5 - 2.0 / 2 + 1.5 / 2 = 4.25 ms:

    >>> round(pulse_open_integral(5e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3, 0.5e-3) * 1e3, 12)
    4.25
    """
    if T_s <= delay_open_s:
        return 0.0
    t_close_start = T_s + delay_close_s
    t_full = delay_open_s + move_open_s
    if t_close_start >= t_full:
        t_close_start = max(t_close_start, t_full + stick_s)
        return t_close_start - delay_open_s - move_open_s / 2.0 + move_close_s / 2.0
    # turns before fully open: peak opening h reached at t_close_start
    h = (t_close_start - delay_open_s) / move_open_s if move_open_s > 0 else 1.0
    return 0.5 * h * (t_close_start - delay_open_s) + 0.5 * h * h * move_close_s


@njit(cache=True)
def valve_init(vs, o, op):
    """Put a valve at rest: fully closed (op = 0) or fully open (op = 1), no pending movement.

    Examples
    --------
    Closed at rest is the block's declared defaults (:data:`STATE`):

    >>> import numpy as np
    >>> vs = np.zeros(V_SIZE)
    >>> valve_init(vs, 0, 0.0)
    >>> vs.tolist() == STATE.pack().tolist()
    True
    """
    vs[o + V.opening] = op
    vs[o + V.target] = op
    vs[o + V.pending] = -1.0
    vs[o + V.pending_start] = 0.0
    vs[o + V.arrival] = -1e30
    vs[o + V.last_command] = op


@njit(cache=True, inline="always")
def valve_at_rest(vs, o, u):
    """True when the valve sits at the end stop of its held command ``u`` with nothing pending.

    Examples
    --------
    >>> import numpy as np
    >>> vs = np.zeros(V_SIZE)
    >>> valve_init(vs, 0, 0.0)
    >>> valve_at_rest(vs, 0, 0.0), valve_at_rest(vs, 0, 1.0)
    (True, False)
    """
    return (
        vs[o + V.last_command] == u
        and vs[o + V.pending] < 0.0
        and vs[o + V.opening] == vs[o + V.target]
        and vs[o + V.opening] == u
    )


@njit(cache=True)
def valve_step(vs, o, u, t, dt, d_open, m_open, d_close, m_close, stick):
    """Advance one valve over ``[t, t + dt]`` with command ``u`` (0 or 1) held during the step.

    ``vs[o:o + V_SIZE]`` is the valve's state (laid out by :data:`STATE`); the timings (s) are scalars:
    reading them from an array here stops LLVM from optimising the caller's loop (measured 30 ns per step
    more). Compiled callers pass ``o`` as ``np.int64(...)``: a literal offset would compile a version for
    each (0.6 s apiece).
    Returns the exact mean opening over the step (the opening is piecewise linear in time), so the
    volume passed is ``mean_op * Q(op=1) * dt`` to the accuracy of the pressures.

    Examples
    --------
    Opening from rest over one 5 ms step with the default timings: closed for the 1.5 ms delay, the 2 ms
    ramp (mean 1/2), then open for 1.5 ms, so the mean opening is (0 + 1 + 1.5) / 5 = 0.5, and the valve
    has arrived at the open stop at 3.5 ms:

    >>> import numpy as np
    >>> vs = np.zeros(V_SIZE)
    >>> valve_init(vs, 0, 0.0)
    >>> valve_step(vs, 0, 1.0, 0.0, 5e-3, 1.5e-3, 2e-3, 1e-3, 1.5e-3, 0.5e-3)
    0.5
    >>> float(vs[V.opening]), round(float(vs[V.arrival]), 12)
    (1.0, 0.0035)
    """
    if u != vs[o + V.last_command]:
        vs[o + V.last_command] = u
        vs[o + V.pending] = u
        vs[o + V.pending_start] = t + (d_open if u > 0.5 else d_close)
    if vs[o + V.pending] < 0.0 and vs[o + V.opening] == vs[o + V.target]:
        return vs[o + V.opening]  # at rest, nothing pending: the common case
    return _valve_move(vs, o, t, dt, m_open, m_close, stick)


@njit(cache=True)
def _valve_move(vs, o, t, dt, m_open, m_close, stick):
    # times relative to the step start, so that the segments add up to dt exactly
    tc = 0.0
    acc = 0.0
    for _ in range(8):
        if tc >= dt:
            break
        op = vs[o + V.opening]
        tgt = vs[o + V.target]
        ts_next = math.inf
        if vs[o + V.pending] >= 0.0:
            ts = vs[o + V.pending_start] - t
            if op == 0.0 or op == 1.0:
                ts = max(ts, vs[o + V.arrival] + stick - t)
            if ts <= tc + 1e-15:
                vs[o + V.target] = vs[o + V.pending]
                vs[o + V.pending] = -1.0
                tgt = vs[o + V.target]
            else:
                ts_next = ts
        if op != tgt:
            opening = tgt > op
            tm = m_open if opening else m_close
            if tm <= 0.0:
                vs[o + V.opening] = tgt
                vs[o + V.arrival] = t + tc
                continue
            t_reach = tc + abs(tgt - op) * tm
            t_seg = dt if dt < ts_next else ts_next
            if t_reach <= t_seg:
                op_new = tgt
                vs[o + V.arrival] = t + t_reach
                t_seg = t_reach
            else:
                step = (t_seg - tc) / tm
                op_new = min(1.0, op + step) if opening else max(0.0, op - step)
                if abs(op_new - tgt) < 1e-9:  # rounding residue: the armature is at the stop
                    op_new = tgt
                    vs[o + V.arrival] = t + t_seg
            acc += 0.5 * (op + op_new) * (t_seg - tc)
            vs[o + V.opening] = op_new
            tc = t_seg
        else:
            t_seg = dt if dt < ts_next else ts_next
            acc += op * (t_seg - tc)
            tc = t_seg
    if tc < dt:  # only reachable with pathological timings; hold the last opening
        acc += vs[o + V.opening] * (dt - tc)
    return min(1.0, max(0.0, acc / dt))
