"""What the pipeline's stages share: the run's :class:`Context` and each stage's report :class:`Section`."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from hea_core.atomic import write_table, write_text
from hea_core.output import to_jsonable


@dataclass
class Section:
    """What one stage contributes to the report, saved as ``out/<stage>/section.json``.

    Tables are CSV files and figures image files inside the stage folder (paths relative to ``out``), so
    the report is a pure function of the output folder and can be rebuilt alone (``--stages report``).
    """

    title: str
    paragraphs: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # highlighted remarks
    tables: list[dict] = field(default_factory=list)  # {"caption", "csv"}
    figures: list[dict] = field(default_factory=list)  # {"caption", "file"}
    links: list[dict] = field(default_factory=list)  # {"text", "href"}

    def to_dict(self) -> dict:
        return {
            "title": self.title,
            "paragraphs": self.paragraphs,
            "notes": self.notes,
            "tables": self.tables,
            "figures": self.figures,
            "links": self.links,
        }


@dataclass
class Context:
    """State handed from stage to stage (no globals).

    ``progress`` receives one status line per event; ``bar(total, desc, unit)`` is the one way a stage shows
    a progress bar for its long loops (tqdm on stderr, :mod:`hea_core.progress`), quiet when ``bars`` is
    False (``hea pipeline --json``) and shown on a terminal when it is None.
    """

    cfg: dict
    out: Path
    db: Path
    progress: Callable[[str], None]
    summary: dict = field(default_factory=dict)
    sections: dict[str, Section] = field(default_factory=dict)
    artefacts: dict[str, Path] = field(default_factory=dict)
    bars: bool | None = None

    def bar(self, total: int | None, desc: str, unit: str = "it"):
        """A progress bar for one of the stage's loops (a context manager with ``update(n=1)``)."""
        from hea_core.progress import bar

        return bar(total=total, desc=desc, unit=unit, enabled=self.bars)

    def stage_dir(self, name: str) -> Path:
        d = self.out / name
        d.mkdir(parents=True, exist_ok=True)
        return d

    def add_table(self, section: Section, stage: str, name: str, df, caption: str) -> None:
        """Save ``df`` as ``out/<stage>/<name>.csv`` and list it in ``section``."""
        path = write_table(df, self.stage_dir(stage) / f"{name}.csv")
        section.tables.append({"caption": caption, "csv": str(path.relative_to(self.out))})

    def add_figure(self, section: Section, path: Path, caption: str) -> None:
        section.figures.append({"caption": caption, "file": str(Path(path).relative_to(self.out))})

    def save_section(self, stage: str, section: Section) -> None:
        write_json(self.stage_dir(stage) / "section.json", section.to_dict())
        self.sections[stage] = section


def write_json(path: Path, obj) -> Path:
    """Write JSON atomically (temp file, then rename)."""
    return write_text(path, json.dumps(to_jsonable(obj), indent=2) + "\n")
