"""The materials report: files written, self-contained, conclusions follow the data (never hard-coded)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bench.protocol import step_sequence
from bench.report import write_materials_report
from bench.store import Store
from bench.writers import with_units, write_csv
from hea_core.errors import InputError

STEPS = {"start": 0.5, "stop": 2.0, "step": 0.5, "unit": "bar"}


def _force_file(path, material, gain_N_per_bar, saturate_bar=None, seed=0):
    """A hand-made force test (not a model): F = gain * p, optionally flat above ``saturate_bar``."""
    rng = np.random.default_rng(seed)
    df = step_sequence(0.5e5, 2.0e5, 0.5e5, repeats=2, samples_per_step=2)
    p_bar = df["nominal_Pa"].to_numpy() / 1e5
    eff = np.minimum(p_bar, saturate_bar) if saturate_bar else p_bar
    df["pressure_Pa"] = df["nominal_Pa"]
    df["force_N"] = gain_N_per_bar * eff + rng.normal(0, 0.002, len(df))
    meta = {"material": material, "fiber_turns": 240, "steps": STEPS, "contact_angle_deg": 10}
    return write_csv(
        path, with_units(df[["time_s", "pressure_Pa", "force_N", "direction", "repeat"]], {"pressure": "bar"}), meta
    )


def _text(html):
    html = re.sub(r"<img[^>]*>|<svg.*?</svg>", "", html, flags=re.S)
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html))


@pytest.mark.parametrize("winner,loser", [("NR", "TPE"), ("TPE", "NR")])
def test_conclusions_follow_the_data(tmp_path, winner, loser):
    db = tmp_path / "s.db"
    with Store(db) as st:
        rep = st.ingest(
            [
                _force_file(tmp_path / "a.csv", winner, 0.6, saturate_bar=1.0),
                _force_file(tmp_path / "b.csv", loser, 0.2, seed=1),
            ]
        )
        assert not rep.rejected, rep.to_dict()
    html = write_materials_report(db, tmp_path / "out")
    text = _text(html.read_text())
    # winner: 0.6 N/bar, flat above 1 bar -> 0.6 N at the top; loser: 0.2 N/bar * 2 bar = 0.4 N
    assert f"Highest force at the top pressure (200 kPa, 240 turns): {winner}" in text
    assert f"lowest: {loser}" in text
    assert (
        f"Force saturates (loading curve flat within tolerance up to the top step) in: {winner} 240 turns "
        "from 100 kPa" in text
    )
    assert "SYNTHETIC DATA" not in text  # hand-made files not labelled synthetic are not called synthetic


def test_report_files_and_self_contained(tmp_path):
    db = tmp_path / "s.db"
    with Store(db) as st:
        st.ingest([_force_file(tmp_path / "a.csv", "PDMS", 0.5), _force_file(tmp_path / "b.csv", "NR", 0.4, seed=2)])
    out = tmp_path / "out"
    html = write_materials_report(db, out)
    assert html == out / "materials.html"
    for name in ("fig2_force_pressure", "residuals"):
        assert (out / f"{name}.png").stat().st_size > 1000 and (out / f"{name}.svg").read_text().startswith("<?xml")
    import json

    import pandas as pd

    conc = json.loads((out / "conclusions.json").read_text())["conclusions"]
    assert conc and conc[0].startswith("Highest force at the top pressure (200 kPa, 240 turns): PDMS")
    shore = pd.read_csv(out / "shore_table.csv")
    assert list(shore["material"]) == ["NR", "PDMS"] and list(shore["shore_a"]) == [45, 37]
    assert len(pd.read_csv(out / "fits.csv")) == 2 and len(pd.read_csv(out / "analysis.csv")) == 2
    page = html.read_text()
    assert "data:image/png;base64," in page
    assert not re.search(r"""(src|href)=["']https?:""", page)
    assert "Table II" in page and "No bending tests at 240 turns" in page


def test_report_needs_a_store_with_tests(tmp_path):
    with pytest.raises(InputError, match="not found"):
        write_materials_report(tmp_path / "none.db", tmp_path / "o")
    with Store(tmp_path / "empty.db") as st:
        st.tests()  # a new store's file appears on first use
    with pytest.raises(InputError, match="no force or bending tests"):
        write_materials_report(tmp_path / "empty.db", tmp_path / "o")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.db"]  # no store made, no output folder


def _tables(db):
    import sqlite3

    con = sqlite3.connect(db)
    try:
        return sorted(r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'"))
    finally:
        con.close()


def test_report_never_makes_a_store_and_leaves_nothing_behind(tmp_path, monkeypatch):
    import sqlite3

    from hea_core.errors import HEAError

    # an empty file (touched, or left by a failed tool) used to become an empty store with the schema
    zero = tmp_path / "zero.db"
    zero.touch()
    with pytest.raises(InputError, match=r"zero\.db: not a bench store"):
        write_materials_report(zero, tmp_path / "o1")
    assert zero.stat().st_size == 0
    # another SQLite database used to get the store's tables written into it
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE x (a)")
    con.commit()
    con.close()
    with pytest.raises(InputError, match=r"other\.db: not a bench store"):
        write_materials_report(other, tmp_path / "o2" / "deeper" / "out")
    assert _tables(other) == ["x"]
    # a store that disappears after the check (another process removed it): still no store made
    gone = tmp_path / "gone.db"
    real = type(gone).is_file
    monkeypatch.setattr(type(gone), "is_file", lambda self: True if self.name == "gone.db" else real(self))
    with pytest.raises(HEAError, match="gone.db"):
        write_materials_report(gone, tmp_path / "o3")
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.db", "zero.db"]


def test_report_cli_refuses_an_empty_file(tmp_path, capsys):
    from hea.cli import main

    zero = tmp_path / "hea.db"
    zero.touch()
    rc = main(["report", "materials", "--db", str(zero), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and "hea.db: not a bench store" in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hea.db"] and zero.stat().st_size == 0
