"""``hea app`` on an existing store: it says what the store holds and adds the bundled files it lacks."""

from __future__ import annotations

from hea.app.cli import _fill
from hea.app.services import store as services
from hea.cli import main
from hea_core.paths import data_path


def test_a_store_without_the_bundled_set_is_filled_or_described(tmp_path, capsys):
    db = tmp_path / "tour.db"
    assert main(["bench", "ingest", str(data_path("bench", "force_TPE.csv")), "--db", str(db)]) == 0
    said = []
    _fill(db, said.append, add=False)
    assert "lacks" in said[-1] and "--no-bundled" in said[-1]
    assert services.store_counts(db) == {"force": 1, "bending": 0, "tensile": 0}
    _fill(db, said.append, add=True)
    counts = services.store_counts(db)
    assert counts["force"] > 1 and counts["bending"] > 0
    assert (counts["tensile"] > 0) == (services.srmd_dir() is not None)
    said.clear()
    _fill(db, said.append, add=True)  # nothing left to add
    assert said == [
        f"{db}: {counts['force']} force and {counts['bending']} bending tests (synthetic), "
        f"{counts['tensile']} tensile tests (real) (the bundled set and the SRMD tests included)"
    ]
