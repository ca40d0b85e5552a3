"""Refresh the README's generated block from a pipeline run (``make readme`` after ``make demo``).

Copies the first figure of each stage's report section from ``out/`` into ``docs/figures/`` and rewrites
the text between ``<!-- generated:start -->`` and ``<!-- generated:end -->`` in README.md with those
figures and the headline numbers of ``out/summary.json``. Nothing in that block is typed by hand.

Usage: python scripts/update_readme.py [OUT]   (default OUT = out)
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hea.report import headline_rows  # noqa: E402

START, END = "<!-- generated:start -->", "<!-- generated:end -->"
STAGES = ("bench", "materials", "design", "control", "loop")


def block(out: Path) -> str:
    summary = json.loads((out / "summary.json").read_text())
    figs = ROOT / "docs" / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    lines = [
        START,
        "",
        f"Generated from `{out.name}/summary.json` of `make demo` "
        f"(commit {summary.get('run', {}).get('software', {}).get('git_commit', '?')}, "
        f"{summary.get('run', {}).get('total_wall_s', 0):.0f} s).",
        "",
    ]
    for stage in STAGES:
        sec_path = out / stage / "section.json"
        if not sec_path.exists():
            continue
        sec = json.loads(sec_path.read_text())
        lines.append(f"### {sec['title']}")
        lines.append("")
        if sec.get("figures"):
            f = sec["figures"][0]
            src = out / f["file"]
            dst = figs / f"{stage}_{src.name}"
            shutil.copyfile(src, dst)
            lines.append(f"![{f['caption']}](docs/figures/{dst.name})")
            lines.append("")
            lines.append(f"*{f['caption']}*")
            lines.append("")
        for c in summary.get(stage, {}).get("conclusions", []):
            lines.append(f"- {c}")
        if summary.get(stage, {}).get("conclusions"):
            lines.append("")
        rows = [(label, value) for st, label, value in headline_rows(summary) if st == stage]
        if rows:
            lines.append("| figure | value |")
            lines.append("| --- | --- |")
            lines += [f"| {label} | {value} |" for label, value in rows]
            lines.append("")
    lines.append(END)
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else ROOT / "out"
    readme = ROOT / "README.md"
    text = readme.read_text()
    if START not in text or END not in text:
        sys.stderr.write("README.md has no generated block markers\n")
        return 2
    stale = json.loads((out / "summary.json").read_text()).get("stale") or {}
    if stale:
        sys.stderr.write(
            f"{out / 'summary.json'} has stale stages ({', '.join(stale)}): run the whole pipeline (make demo) first\n"
        )
        return 2
    pre, rest = text.split(START, 1)
    _, post = rest.split(END, 1)
    readme.write_text(pre + block(out) + post)
    print(f"README.md updated from {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
