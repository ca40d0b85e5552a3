"""Drive logs as CSV with their provenance in ``#`` header lines (the project's CSV header convention).

A simulated log says that it is synthetic, what made it and with what: the scenario, the design (file,
sha256 and the actuator p(V) table the plant used), the drive's parameters, the controller's, the sensor
model and the seed. :mod:`control.identify.from_log` reads it back, so identification uses the same actuator model
the log was made with or says loudly that it does not. Layout::

    # synthetic: true
    # generator: hea control simulate (control.scenarios.run.run_scenario)
    # schema: hea-control-log/1
    # provenance: {"scenario": ..., "actuator": {...}, "drive_params": {...}, ...}
    time_s,pressure_kPa,...

A log without these lines (a measurement) reads with ``provenance = None``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from hea_core.atomic import atomic_path
from hea_core.errors import DataFormatError
from hea_core.output import to_jsonable

SCHEMA = "hea-control-log/1"


def write_log(path, df: pd.DataFrame, provenance: dict | None) -> Path:
    """Write ``df`` as CSV with the provenance header (atomically: nothing half written)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            if provenance is not None:
                fh.write("# synthetic: true\n")
                fh.write(f"# generator: {provenance.get('generator', 'control.scenarios.run.run_scenario')}\n")
                fh.write(f"# schema: {SCHEMA}\n")
                fh.write(
                    "# notes: SYNTHETIC simulated drive log (not a measurement); provenance below names the design, "
                    "parameters and seeds that made it\n"
                )
                fh.write("# provenance: " + json.dumps(to_jsonable(provenance), separators=(",", ":")) + "\n")
            df.to_csv(fh, index=False)
    return path


def read_log(path) -> tuple[pd.DataFrame, dict | None]:
    """Read a drive log CSV; returns ``(DataFrame, provenance or None)``."""
    path = Path(path)
    provenance = None
    n_header = 0
    try:
        with open(path, encoding="utf-8") as fh:
            for line in fh:
                if not line.startswith("#"):
                    break
                n_header += 1
                key, _, value = line[1:].partition(":")
                if key.strip() == "provenance":
                    try:
                        provenance = json.loads(value)
                    except json.JSONDecodeError as exc:
                        raise DataFormatError(
                            f"provenance header is not JSON: {exc}", file=path, row=n_header
                        ) from None
        df = pd.read_csv(path, skiprows=n_header)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise DataFormatError(f"cannot read as CSV: {exc}", file=path) from None
    except OSError as exc:
        raise DataFormatError(f"cannot read: {exc.strerror}", file=path) from None
    return df, provenance
