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
