"""Self-contained HTML pages: figures inline (base64 PNG or SVG text), tables from DataFrames, no network.

Every report of the toolkit is built with :class:`Page`, so they look alike and open offline.
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #444}h2{border-bottom:1px solid #bbb;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;font-size:.92em;display:block;overflow-x:auto;max-width:100%}
th,td{border:1px solid #ccc;padding:.3em .6em;text-align:right}th{background:#f0f0f0}
td:first-child,th:first-child{text-align:left}
figure{margin:1.2em 0}figcaption{font-size:.9em;color:#555}img{max-width:100%}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:.5em 1em}
.synthetic{background:#fdecea;border-left:4px solid #d33;padding:.5em 1em}
code,pre{background:#f6f6f6;padding:.1em .3em}pre{padding:.6em;overflow-x:auto}
"""


def figure_png_base64(fig, dpi: int = 110) -> str:
    """PNG bytes of a matplotlib figure, base64-encoded."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


class Page:
    """An HTML page assembled from sections; ``write(path)`` saves it with everything inline."""

    def __init__(self, title: str):
        self.title = title
        self._parts: list[str] = []

    def h(self, text: str, level: int = 2) -> Page:
        self._parts.append(f"<h{level}>{html.escape(text)}</h{level}>")
        return self

    def p(self, text: str, cls: str | None = None) -> Page:
        c = f' class="{cls}"' if cls else ""
        self._parts.append(f"<p{c}>{html.escape(text)}</p>")
        return self

    def raw(self, fragment: str) -> Page:
        """Append trusted HTML (e.g. a fragment from another report)."""
        self._parts.append(fragment)
        return self

    def table(self, df, caption: str | None = None, float_format: str = "{:.4g}") -> Page:
        """A pandas DataFrame as a table."""
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        body = df.to_html(index=False, border=0, float_format=lambda v: float_format.format(v), escape=True)
        self._parts.append(body.replace("<thead>", cap + "<thead>", 1))
        return self

    def figure(self, fig, caption: str = "", dpi: int = 110) -> Page:
        """A matplotlib figure, embedded as base64 PNG."""
        data = figure_png_base64(fig, dpi=dpi)
        self._parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}"/>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        return self

    def image_file(self, path: str | Path, caption: str = "") -> Page:
        """An image file already written by the run (PNG/JPEG/SVG), embedded inline."""
        path = Path(path)
        if path.suffix.lower() == ".svg":
            self._parts.append(f"<figure>{path.read_text()}<figcaption>{html.escape(caption)}</figcaption></figure>")
            return self
        mime = "image/jpeg" if path.suffix.lower() in (".jpg", ".jpeg") else "image/png"
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        self._parts.append(
            f'<figure><img alt="{html.escape(caption)}" src="data:{mime};base64,{data}"/>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        return self

    def html(self) -> str:
        return (
            "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "\n".join(self._parts) + "</body></html>"
        )

    def write(self, path: str | Path) -> Path:
        """Write atomically (temp file then rename), so a failed run leaves no half page."""
        from hea_core.atomic import write_text

        return write_text(path, self.html())
