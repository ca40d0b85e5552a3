"""What a requested size would take, in words, and whether this machine has it.

Every size a user gives (turns of a mesh, points of a sweep, ticks of a log, rays of a rendered image) has
a stated upper bound, and a refusal says what the request would have taken. The figure comes from a small
estimate beside the work it describes (``actuator_design.meshes.mesh_bytes``,
``actuator_design.sweep.sweep_bytes``, ...), computed from a per-item cost derived from the arrays that work
allocates and tested against a small case's measured allocation; messages never carry copied numbers.

A request inside its bound can still exceed the machine (a sweep of turns x pressures x radii x lengths,
each list within its own bound): :func:`check_fits` refuses that with the same figure, before the work.
The machine's memory is the physical memory, or the control group's limit when one is set and lower.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from hea_core.errors import InputError

_UNITS = ("KiB", "MiB", "GiB", "TiB", "PiB", "EiB")


def format_bytes(n_bytes: float) -> str:
    """``n_bytes`` in binary units with three digits, at least MiB: ``"179 GiB"``, ``"0.5 MiB"``."""
    n = float(n_bytes)
    if not math.isfinite(n):
        return "more than any machine has"
    unit, value = "MiB", n / 2**20
    for i, u in enumerate(_UNITS[2:], start=3):
        if n >= 2 ** (10 * i):
            unit, value = u, n / 2 ** (10 * i)
    return f"{value:.3g} {unit}"


def format_seconds(seconds: float) -> str:
    """A duration in the largest fitting unit: ``"40 s"``, ``"3.2 h"``, ``"12 years"``."""
    s = float(seconds)
    for limit, unit, scale in ((120, "s", 1), (7200, "min", 60), (172800, "h", 3600), (2 * 3.156e7, "days", 86400)):
        if s < limit:
            return f"{s / scale:.3g} {unit}"
    return f"{s / 3.156e7:.3g} years"


def machine_bytes() -> int:
    """Memory this process may use: physical memory, or the control group's limit when lower (bytes)."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    for limit in (Path("/sys/fs/cgroup/memory.max"), Path("/sys/fs/cgroup/memory/memory.limit_in_bytes")):
        try:
            text = limit.read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return int(total)


def beyond_machine(need_bytes: float) -> str | None:
    """``"about 31 GiB, more than this machine's 23.4 GiB"`` when ``need_bytes`` exceeds
    :func:`machine_bytes`, else None (for messages of a library's own error type)."""
    have = machine_bytes()
    if need_bytes <= have:
        return None
    return f"about {format_bytes(need_bytes)}, more than this machine's {format_bytes(have)}"


def check_fits(need_bytes: float, what: str, option: str) -> None:
    """Refuse work that would need more memory than this machine has.

    Parameters
    ----------
    need_bytes : float
        The estimate of the work's peak memory (bytes).
    what : str
        The work as the user asked for it, e.g. ``"a sweep of 2.4e+08 points"``.
    option : str
        The option (or options) as typed, e.g. ``"--turns x --pressure-kPa"``.

    Raises
    ------
    InputError
        ``"{option}: {what} would need about 31 GiB, more than this machine's 23.4 GiB"``.
    """
    beyond = beyond_machine(need_bytes)
    if beyond:
        raise InputError(f"{option}: {what} would need {beyond}")
