"""Regenerate data/design/: the bundled design.json files, the sweep summary, the unit question, the
turns-effect tables and figure and the validation against the FEM. Deterministic model output (no random
numbers, no seed needed). Run ``scripts/make_fem_calibration.py`` first when the FEM or the closed form
changed (it writes fem_reference.csv and fem_calibration.csv, which the reduced model reads).

    .venv/bin/python scripts/make_design_data.py

Steps (each the project's own CLI, so the files are exactly what a user gets):
    hea design sweep --turns 0:400:20 --materials PUR,TPE,NR,PDMS --pressure-kPa 0:600:10 --out <tmp>/sweep.parquet
    hea design choose <tmp>/sweep.parquet --rule paper     --out data/design/design.json
    hea design choose <tmp>/sweep.parquet --rule max-angle --out data/design/design_max_angle.json
    hea design report --out <tmp>/report   (units_question.csv, turns_effect.csv, turns_effect.png,
                                            fem_turns_effect.csv, validation.csv, validation.png copied here)
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "data" / "design"


def hea(*args, cwd=ROOT):
    print("hea", " ".join(args), file=sys.stderr)
    subprocess.run([sys.executable, "-m", "hea", *args], check=True, cwd=cwd)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        sw = Path(tmp) / "sweep.parquet"
        hea(
            "design",
            "sweep",
            "--turns",
            "0:400:20",
            "--materials",
            "PUR,TPE,NR,PDMS",
            "--pressure-kPa",
            "0:600:10",
            "--executor",
            "serial",
            "--out",
            str(sw),
        )
        # run from the temporary folder so design.json records the sweep as "sweep.parquet", not a temp path
        hea("design", "choose", "sweep.parquet", "--rule", "paper", "--out", str(OUT / "design.json"), cwd=tmp)
        hea(
            "design",
            "choose",
            "sweep.parquet",
            "--rule",
            "max-angle",
            "--out",
            str(OUT / "design_max_angle.json"),
            cwd=tmp,
        )
        import pandas as pd

        from actuator_design import sweep

        s = sweep.summarise(pd.read_parquet(sw))
        s.to_csv(OUT / "sweep_summary.csv", index=False, float_format="%.6g")
        rep = Path(tmp) / "report"
        hea("design", "report", "--out", str(rep))
        for name in (
            "units_question.csv",
            "turns_effect.png",
            "fem_turns_effect.csv",
            "validation.csv",
            "validation.png",
        ):
            shutil.copy(rep / name, OUT / name)
        te = pd.read_csv(rep / "turns_effect.csv")
        te[te["fiber_turns"] % 10 == 0].to_csv(OUT / "turns_effect.csv", index=False, float_format="%.6g")


if __name__ == "__main__":
    main()
