"""Self-contained HTML pages: figures inline (base64 PNG or SVG text), tables from DataFrames, no network.

Every report of the toolkit is built with :class:`Page`, so they look alike and open offline.
"""

from __future__ import annotations

import base64
import html
import io
import math
import numbers
import re
from pathlib import Path

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2em}
.tw{overflow-x:auto;max-width:100%;margin:1em 0}
table{border-collapse:collapse;font-size:.86em}caption{text-align:left;color:#444;padding:.2em 0}
th,td{border:1px solid #ccc;padding:.25em .5em}th{background:#f0f0f0;vertical-align:bottom}
.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}.t{text-align:left}
td.na{color:#999;text-align:center}
figure{margin:1.2em 0}figcaption{font-size:.9em;color:#555}img{max-width:100%}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:.5em 1em}
.synthetic,.stale{background:#fdecea;border-left:4px solid #d33;padding:.5em 1em}
code,pre{background:#f6f6f6;padding:.1em .3em}pre{padding:.6em;overflow-x:auto}
details{margin:1em 0}summary{cursor:pointer;color:#335}
"""

#: what a missing value (None, NaN) shows in a table: never a raw "NaN"
NA_TEXT = "n/a"


def inline(text: str) -> str:
    """Escape ``text`` for HTML and show `backticked` spans as code (commands, file names)."""
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(str(text)))


def _is_missing(v) -> bool:
    if v is None:
        return True
    if isinstance(v, float) and math.isnan(v):
        return True
    return str(v) in ("nan", "NaN", "<NA>", "NaT", "None")


def _cell(v, float_format: str) -> tuple[str, str]:
    """(text, css class) of one table cell: numbers right-aligned, text left, missing values marked."""
    if _is_missing(v):
        return NA_TEXT, "na"
    if isinstance(v, bool) or type(v).__name__ == "bool_":
        return ("yes" if v else "no"), "t"
    if isinstance(v, numbers.Integral):
        return str(int(v)), "n"
    if isinstance(v, numbers.Real):
        f = float(v)
        return (float_format.format(f) if math.isfinite(f) else str(f)), "n"
    s = str(v)
    # a number already formatted as text (e.g. "2.12e+03") still lines up with the numbers
    return html.escape(s), "n" if _NUMBER.fullmatch(s.strip()) else "t"


_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _header(name) -> str:
    # long snake_case names may break after an underscore, so a wide table wraps its headers, not its page
    return html.escape(str(name)).replace("_", "_<wbr>")


def figure_png_base64(fig, dpi: int = 110) -> str:
    """PNG bytes of a matplotlib figure, base64-encoded."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


class Page:
    """An HTML page assembled from sections; ``write(path)`` saves it with everything inline."""

    def __init__(self, title: str, meta: dict | None = None):
        self.title = title
        self.meta = dict(meta or {})  # written as <meta name="hea:KEY" content="VALUE"> (see read_meta)
        self._parts: list[str] = []

    def h(self, text: str, level: int = 2) -> Page:
        self._parts.append(f"<h{level}>{html.escape(text)}</h{level}>")
        return self

    def p(self, text: str, cls: str | None = None) -> Page:
        """A paragraph; `backticked` spans are shown as code."""
        c = f' class="{cls}"' if cls else ""
        self._parts.append(f"<p{c}>{inline(text)}</p>")
        return self

    def details(self, summary: str, fragment: str) -> Page:
        """A collapsed block: ``summary`` is always shown, the trusted HTML ``fragment`` on a click."""
        self._parts.append(f"<details><summary>{inline(summary)}</summary>{fragment}</details>")
        return self

    def raw(self, fragment: str) -> Page:
        """Append trusted HTML (e.g. a fragment from another report)."""
        self._parts.append(fragment)
        return self

    def table(self, df, caption: str | None = None, float_format: str = "{:.4g}") -> Page:
        """A pandas DataFrame as a table (in a horizontally scrolling box when wider than the page).

        Numbers are right-aligned in ``float_format``, text left-aligned, missing values (None, NaN) shown
        as :data:`NA_TEXT`, booleans as yes/no.
        """
        self._parts.append(table_html(df, caption, float_format))
        return self

    def figure(self, fig, caption: str = "", dpi: int = 110) -> Page:
        """A matplotlib figure, embedded as base64 PNG."""
        data = figure_png_base64(fig, dpi=dpi)
        self._parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}"/>'
            f"<figcaption>{inline(caption)}</figcaption></figure>"
        )
        return self

    def image_file(self, path: str | Path, caption: str = "") -> Page:
        """An image file already written by the run (PNG/JPEG/SVG), embedded inline."""
        path = Path(path)
        if path.suffix.lower() == ".svg":
            self._parts.append(f"<figure>{path.read_text()}<figcaption>{inline(caption)}</figcaption></figure>")
            return self
        mime = "image/jpeg" if path.suffix.lower() in (".jpg", ".jpeg") else "image/png"
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self._parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:{mime};base64,{data}"/>'
            f"<figcaption>{inline(caption)}</figcaption></figure>"
        )
        return self

    def html(self) -> str:
        metas = "".join(
            f'<meta name="hea:{html.escape(str(k))}" content="{html.escape(str(v))}">' for k, v in self.meta.items()
        )
        return (
            "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"{metas}<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "\n".join(self._parts) + "</body></html>"
        )

    def write(self, path: str | Path) -> Path:
        """Write atomically (temp file then rename), so a failed run leaves no half page."""
        from hea_core.atomic import write_text

        return write_text(path, self.html())


def table_html(df, caption: str | None = None, float_format: str = "{:.4g}") -> str:
    """The HTML of :meth:`Page.table` (a ``div.tw`` around the table)."""
    cols = list(df.columns)
    rows = [[_cell(v, float_format) for v in rec] for rec in df.itertuples(index=False, name=None)]
    kinds = []
    for j in range(len(cols)):
        seen = [r[j][1] for r in rows if r[j][1] != "na"]
        kinds.append("n" if seen and seen.count("n") >= len(seen) / 2 else "t")
    cap = f"<caption>{inline(caption)}</caption>" if caption else ""
    head = "".join(f'<th class="{k}">{_header(c)}</th>' for c, k in zip(cols, kinds))
    # one alignment a column (its majority kind), so a column never zigzags; missing values stay marked
    body = "".join(
        "<tr>" + "".join(f'<td class="{"na" if c == "na" else k}">{t}</td>' for (t, c), k in zip(r, kinds)) + "</tr>"
        for r in rows
    )
    return f'<div class="tw"><table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def read_meta(path: str | Path) -> dict[str, str]:
    """The ``hea:`` meta entries of a page written by :class:`Page` (``{}`` for any other file)."""
    try:
        head = Path(path).read_text(encoding="utf-8", errors="replace")[:20000]
    except OSError:
        return {}
    return {
        html.unescape(k): html.unescape(v) for k, v in re.findall(r'<meta name="hea:([^"]*)" content="([^"]*)">', head)
    }
