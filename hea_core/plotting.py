"""Matplotlib set-up for headless runs (Agg backend) and one house style."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

plt.rcParams.update(
    {
        "figure.dpi": 100,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "font.size": 9,
        "axes.titlesize": 10,
        "legend.fontsize": 8,
    }
)


def new_figure(nrows: int = 1, ncols: int = 1, size=(6.4, 4.0), **kw):
    """``plt.subplots`` with the house style; returns (fig, axes)."""
    return plt.subplots(nrows, ncols, figsize=size, **kw)


def save(fig, path, dpi: int = 120):
    """Save a figure (PNG or SVG by suffix) atomically and close it; returns the path."""
    from pathlib import Path

    from hea_core.atomic import atomic_path

    path = Path(path)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=path.suffix.lstrip(".").lower() or "png", dpi=dpi, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path


def close(fig) -> None:
    plt.close(fig)


def plain_log_ticks(ax, axis: str = "y") -> None:
    """Label a log axis with plain numbers (0.3, 1, 2, 5, 10) instead of matplotlib's ``4x10^0`` minor
    labels: 1-2-5 ticks over at most two decades, one tick a decade beyond. Call after plotting."""
    import math

    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    a = ax.yaxis if axis == "y" else ax.xaxis
    lo, hi = ax.get_ylim() if axis == "y" else ax.get_xlim()
    lo, hi = min(lo, hi), max(lo, hi)
    decades = math.log10(hi / lo) if lo > 0 and hi > 0 else 3.0
    subs = (1.0, 2.0, 3.0, 5.0) if decades <= 1.2 else (1.0, 2.0, 5.0) if decades <= 2.2 else (1.0,)
    a.set_major_locator(LogLocator(base=10.0, subs=subs))
    a.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    a.set_minor_formatter(NullFormatter())
