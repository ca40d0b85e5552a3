"""Stage 2: the material comparison page (the paper's Figs. 2-4 and Shore table) from the store."""

from __future__ import annotations

import json
from pathlib import Path

from hea.context import Section
from hea_core.errors import InputError
from hea_core.html import read_meta

#: the earlier stages whose files this stage reads (it reads the bench store)
DEPENDS_ON: tuple[str, ...] = ("bench",)


def run(ctx) -> None:
    """The material comparison report (bench figures, Shore A table, real tensile fits)."""
    from bench.report import write_materials_report

    if not ctx.db.exists():
        raise InputError("bench database not found: run the bench stage first", file=ctx.db)
    out = ctx.stage_dir("materials")
    other = read_meta(out / "materials.html").get("generator")
    if other and other != "hea pipeline":
        ctx.progress(f"      materials: replacing {out / 'materials.html'} (written by `{other}`) with this run's page")
    n_tensile = ctx.summary.get("bench", {}).get("material_tests")
    with ctx.bar(n_tensile or None, "materials: tensile fits", unit="fit") as bar:
        page = write_materials_report(ctx.db, out, generator="hea pipeline", progress=bar)
    sec = Section("2. Material comparison")
    conclusions = _read_json(out / "conclusions.json")
    if conclusions:
        for c in conclusions.get("conclusions", []):
            sec.paragraphs.append(c)
    for name, caption in (
        ("fig2_force_pressure", "Force output vs pressure per elastomer (paper Fig. 2)"),
        ("fig3_bending_top", "Bending angle at the top pressure per elastomer (paper Fig. 3)"),
        ("fig4_turns", "Effect of fiber turns on PDMS force and bending (paper Fig. 4)"),
    ):
        png = out / f"{name}.png"
        if png.exists():
            ctx.add_figure(sec, png, caption)
    shore = out / "shore_table.csv"
    if shore.exists():
        sec.tables.append(
            {
                "caption": "Shore A hardness (paper Table II) with modulus estimates and fitted moduli",
                "csv": str(shore.relative_to(ctx.out)),
            }
        )
    sec.links.append({"text": "the full material comparison page", "href": str(page.relative_to(ctx.out))})
    ctx.summary["materials"] = {"conclusions": list((conclusions or {}).get("conclusions", []))}
    ctx.save_section("materials", sec)


def _read_json(path: Path):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError):
        return None
