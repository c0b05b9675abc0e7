"""The book's one figure style and the curve plots every chapter uses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import seaborn as sns

from devrl.stats import mean_std, median_iqr

#: Formats every figure is saved in: a bitmap for the book, a vector for print.
FORMATS = ("png", "svg")


def use_style() -> None:
    """Apply the shared style (seaborn ``whitegrid``, colour-blind palette)."""
    sns.set_theme(context="notebook", style="whitegrid", palette="colorblind",
                  rc={"figure.dpi": 100, "savefig.dpi": 150, "savefig.bbox": "tight",
                      "axes.titleweight": "bold", "svg.hashsalt": "devrl"})


def band_plot(ax, steps, runs, label: str, center: str = "median", color=None,
              linestyle: str = "-"):
    """Plot curves over seeds (``runs``: seeds × steps) as a centre line and band.

    ``center="median"``: median with the 25-75% band (Chapters 2 and 4);
    ``center="mean"``: mean with ±1 standard deviation (Chapter 3).
    """
    if center == "median":
        mid, low, high = median_iqr(runs)
    elif center == "mean":
        mid, std = mean_std(runs)
        low, high = mid - std, mid + std
    else:
        raise ValueError(f"center={center!r}; choose 'median' or 'mean'")
    (line,) = ax.plot(steps, mid, label=label, color=color, linestyle=linestyle)
    ax.fill_between(steps, low, high, color=line.get_color(), alpha=0.25, linewidth=0)
    return line


def save_figure(fig, directory: str | Path, chapter: int, number) -> list[Path]:
    """Save ``fig`` as ``fig<chapter>_<number>.{png,svg}`` in ``directory``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = [directory / f"fig{chapter}_{number}.{fmt}" for fmt in FORMATS]
    for path in paths:
        fig.savefig(path, metadata={"Date": None} if path.suffix == ".svg" else None)
    return paths


def log_steps(config: dict) -> np.ndarray:
    """The training step at which each log of a run with ``config`` was taken."""
    n = config["steps"] // config["log_every"]
    return config["log_every"] * np.arange(1, n + 1)
