"""Progress bars for long jobs: tqdm on stderr, one look for the pipeline, sweeps and video.

Bars never touch stdout (where ``--json`` prints its one document). They are shown when stderr is a
terminal; the environment variable ``HEA_PROGRESS=1`` forces them on (e.g. into a log file) and
``HEA_PROGRESS=0`` off. A caller that must stay quiet (``--json``) passes ``enabled=False``, which wins
over the environment.
"""

from __future__ import annotations

import os
import sys


def bars_wanted() -> bool:
    """Whether bars are shown by default: ``HEA_PROGRESS`` if set, else whether stderr is a terminal."""
    env = os.environ.get("HEA_PROGRESS")
    if env is not None and env.strip() != "":
        return env.strip().lower() not in ("0", "no", "false", "off")
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def bar(total: int | None = None, desc: str = "", unit: str = "it", enabled: bool | None = None):
    """A tqdm progress bar on stderr (a no-op bar when disabled); use as a context manager.

    Parameters
    ----------
    total : int, optional
        Number of steps; ``None`` shows a count and a rate only.
    desc : str
        Label in front of the bar (e.g. ``"loop: vision in the loop"``).
    unit : str
        What one step is (``"frame"``, ``"design"``, ``"scenario"``).
    enabled : bool, optional
        ``False`` keeps it quiet whatever the environment says (``--json``); ``None`` follows
        :func:`bars_wanted`; ``True`` shows it.
    """
    from tqdm import tqdm

    on = bars_wanted() if enabled is None else bool(enabled)
    tty = on and _isatty() and _columns() >= 20  # a terminal that reports no width gets the fixed layout
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=not on,
        leave=False,
        dynamic_ncols=tty,
        ncols=None if tty else 100,
        nrows=None if tty else 50,  # tqdm hides every bar on a terminal that reports 0 rows
        # a log file gets a line every few seconds, not a redraw every tenth of a second
        mininterval=0.2 if tty else 3.0,
    )


def _isatty() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def _columns() -> int:
    try:
        return os.get_terminal_size(sys.stderr.fileno()).columns
    except (AttributeError, ValueError, OSError):
        return 0
