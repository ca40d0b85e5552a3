"""The bench's step protocol: pressure up in equal steps, then down, repeated (the paper's Appendix).

"The pressure from 0.5 to 5 was applied into the actuator in 0.5 steps" (Momeni Kelageri et al.);
:func:`step_sequence` lays that pattern out sample by sample for the reference generator and tests.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hea_core.errors import ParameterError


def step_sequence(
    start_Pa: float,
    stop_Pa: float,
    step_Pa: float,
    repeats: int = 3,
    samples_per_step: int = 1,
    unload: bool = True,
    dt_s: float = 0.1,
) -> pd.DataFrame:
    """Samples of a stepped load/unload protocol.

    Parameters
    ----------
    start_Pa, stop_Pa, step_Pa : float
        The declared pattern (Pa): nominal steps ``start, start + step, ..., stop``.
    repeats : int
        Load/unload cycles.
    samples_per_step : int
        Samples logged on each plateau.
    unload : bool
        Whether each cycle also steps back down (the top step is not repeated on the way down).
    dt_s : float
        Sample interval (s) for the ``time_s`` column.

    Returns
    -------
    DataFrame with ``time_s``, ``nominal_Pa``, ``step`` (0-based), ``direction`` (load/unload), ``repeat``
    (1-based), one row per sample.
    """
    if not (step_Pa > 0 and stop_Pa > start_Pa >= 0):
        raise ParameterError("steps", (start_Pa, stop_Pa, step_Pa), "0 <= start < stop, step > 0")
    if repeats < 1 or samples_per_step < 1:
        raise ParameterError("repeats/samples_per_step", (repeats, samples_per_step), ">= 1")
    n = int(round((stop_Pa - start_Pa) / step_Pa))
    up = list(range(n + 1))
    down = list(range(n - 1, -1, -1)) if unload else []
    rows = []
    for r in range(1, repeats + 1):
        for d, ks in (("load", up), ("unload", down)):
            for k in ks:
                rows += [(start_Pa + k * step_Pa, k, d, r)] * samples_per_step
    df = pd.DataFrame(rows, columns=["nominal_Pa", "step", "direction", "repeat"])
    df.insert(0, "time_s", np.arange(len(df)) * dt_s)
    return df
