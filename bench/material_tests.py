"""Material (tensile) tests in the store: the real SRMD files, read with ``elastomers.readers``.

The Soft Robotics Materials Database files (Marechal et al., Soft Robotics 8(3) 2021,
doi:10.1089/soro.2019.0115) are ASTM D412 pull-to-failure measurements, not actuator tests: they are
stored as tests of kind ``tensile`` with points (engineering strain, nominal stress in Pa) in the
``material_points`` table. The reading (format, metadata, the cut after rupture) is elastomers' own,
so there is one SRMD reader in the project.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from bench.readers import sha256_of
from elastomers.readers import is_srmd as _is
from elastomers.readers import read_srmd_file


@dataclass
class MaterialTest:
    """One tensile test: ``points`` has ``row`` (1-based data row), ``time_s``, ``strain``, ``stress_Pa``."""

    test_id: str
    meta: dict
    points: pd.DataFrame


def is_srmd(path) -> bool:

    return _is(path)


def load_srmd(path) -> tuple[str, list, list[MaterialTest]]:
    """Read one SRMD file as a material test: (sha256, [], [MaterialTest])."""

    path = Path(path)
    df = read_srmd_file(path)
    a = df.attrs
    meta = {k: v for k, v in a.items() if isinstance(v, (str, int, float)) or v is None}
    meta["material"] = a.get("material") or path.stem
    meta["instrument"] = a.get("machine")
    meta["source"] = (
        "Soft Robotics Materials Database (Marechal et al. 2021, doi:10.1089/soro.2019.0115), real measurement"
    )
    n = len(df)
    pts = pd.DataFrame(
        {
            "row": np.arange(1, n + 1),
            "time_s": df["time_s"] if "time_s" in df else np.nan,
            "strain": df["engineering_strain"].to_numpy(),
            "stress_Pa": df["nominal_stress_Pa"].to_numpy(),
        }
    )
    return sha256_of(path), [], [MaterialTest(f"SRMD:{path.stem}", meta, pts)]
