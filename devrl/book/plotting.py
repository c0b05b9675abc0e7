"""The book's one figure style and the curve plots every chapter uses."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.text
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.transforms import offset_copy

from devrl.verdicts.stats import mean_std, median_iqr

#: Formats every figure is saved in: a bitmap for the book, a vector for print.
FORMATS = ("png", "svg")
#: Paul Tol's "bright" scheme: colours that stay apart under the common colour-vision
#: deficiencies, for series told apart by colour alone (objects, ε values); seaborn's
#: colour-blind palette has three near oranges among its first six.
DISTINCT = ("#4477AA", "#EE6677", "#228833", "#CCBB44", "#66CCEE", "#AA3377", "#BBBBBB")
#: The key, in a saved PNG's text chunks, of the height of the figure's smallest
#: text in that bitmap's pixels: what a page's test scales by the size the figure
#: is shown at (legible on a phone).
SMALLEST_TEXT_KEY = "devrl:smallest-text-px"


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
    line.band = (np.asarray(low), np.asarray(high))  # for figure_data
    return line


def legend_below(fig, ncol: int = 4) -> None:
    """One legend for the whole figure, under its panels, so that it never hides data.

    It holds each label once, in the order the panels first draw it (the panels' own legends
    removed)."""
    entries: dict = {}
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            entries.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    fig.legend(list(entries.values()), list(entries), loc="upper center",
               bbox_to_anchor=(0.5, -0.01), ncol=min(ncol, len(entries)), frameon=False)


def legend_under(ax, ncol: int = 2) -> None:
    """A panel's own legend under its x label, for panels whose series differ."""
    under_label = offset_copy(ax.transAxes, fig=ax.figure, y=-34, units="points")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0), bbox_transform=under_label,
              ncol=ncol, frameon=False)


def smallest_text_px(fig) -> float | None:
    """The height of the figure's smallest visible text (its font size) in its saved bitmap's pixels.

    The bitmap is at ``savefig.dpi``, which may be "figure"; None for a figure without text."""
    sizes = [t.get_fontsize() for t in fig.findobj(matplotlib.text.Text)
             if t.get_visible() and t.get_text().strip()]
    dpi = matplotlib.rcParams["savefig.dpi"]
    return min(sizes) * (fig.dpi if dpi == "figure" else dpi) / 72 if sizes else None


def stack_plot(ax, x, layers, labels, **style):
    """``ax.stackplot`` of ``layers`` (layers × steps), each layer keeping its own values.

    The values kept are the layer's (not the stacked sums), for :func:`figure_data`."""
    polygons = ax.stackplot(x, layers, labels=labels, **style)
    for polygon, y in zip(polygons, layers):
        polygon.layer = (np.asarray(x), np.asarray(y))
    return polygons


def save_figure(fig, directory: str | Path, chapter: int, number) -> list[Path]:
    """Save ``fig`` and what it plots in ``directory``; return the paths written.

    The figure is ``fig<chapter>_<number>.{png,svg}``, what it plots (:func:`figure_data`)
    ``fig<chapter>_<number>.csv``."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = [directory / f"fig{chapter}_{number}.{fmt}" for fmt in FORMATS]
    smallest = smallest_text_px(fig)
    for path in paths:
        fig.savefig(path, metadata={"Date": None} if path.suffix == ".svg" else
                    {SMALLEST_TEXT_KEY: f"{smallest:.1f}"} if smallest is not None else None)
    data = directory / f"fig{chapter}_{number}.csv"
    figure_data(fig).to_csv(data, index=False, float_format="%.6g", lineterminator="\n")
    return paths + [data]


def _panels(fig):
    """The figure's data axes (colour bars left out) with a name for each, in plain words."""
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    return [(ax, plain(ax.get_title()) or f"panel {i + 1}") for i, ax in enumerate(axes)]


def _y_label(ax) -> str:
    """The y label of ``ax``, or of a panel it shares its y axis with (which then shows it)."""
    return ax.get_ylabel() or next((other.get_ylabel() for other in
                                    ax.get_shared_y_axes().get_siblings(ax)
                                    if other.get_ylabel()), "")


def figure_data(fig) -> pd.DataFrame:
    """Every value a figure plots, one row per point: its panel, series, x and y.

    A curve drawn by :func:`band_plot` also has its band; a layer of :func:`stack_plot` its
    own value; a scatter point its marker size. Reference lines (drawn in axes coordinates)
    are left out."""
    rows = []
    for ax, panel in _panels(fig):
        common = {"panel": panel, "x_label": plain(ax.get_xlabel()), "y_label": plain(_y_label(ax))}
        lines = [line for line in ax.get_lines() if line.get_transform() == ax.transData]
        for k, line in enumerate(lines):
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            low, high = getattr(line, "band", (np.full_like(y, np.nan),) * 2)
            label = line.get_label()
            series = getattr(line, "series", None) or (
                plain(label) if not label.startswith("_") else f"line {k + 1}")
            rows += [{**common, "series": series, "x": a, "y": b, "band_low": lo,
                      "band_high": hi} for a, b, lo, hi in zip(x, y, low, high)]
        for layer in (c for c in ax.collections if hasattr(c, "layer")):
            rows += [{**common, "series": plain(layer.get_label()), "x": a, "y": b}
                     for a, b in zip(*(np.asarray(v, float) for v in layer.layer))]
        for k, points in enumerate(c for c in ax.collections if hasattr(c, "get_offsets")
                                   and not hasattr(c, "layer") and len(c.get_sizes())):
            sizes = np.broadcast_to(points.get_sizes(), (len(points.get_offsets()),))
            label = points.get_label()
            series = plain(label) if not label.startswith("_") else f"points {k + 1}"
            rows += [{**common, "series": series, "x": a, "y": b, "marker_size": size}
                     for (a, b), size in zip(np.asarray(points.get_offsets(), float), sizes)]
    columns = ["panel", "x_label", "y_label", "series", "x", "y", "band_low", "band_high",
               "marker_size"]
    return pd.DataFrame(rows, columns=columns)


def _number(value: float) -> str:
    """A value as a sentence says it: three significant digits, "≈ 0" below a thousandth."""
    if value != 0 and abs(value) < 1e-3:
        return "≈ 0"
    return f"{value:.3g}" if abs(value) < 100 else f"{value:,.0f}"


#: The TeX a figure's labels write and the characters a plain text says them with.
_TEX = {"\\nu": "ν", "\\mu": "μ", "\\varepsilon": "ε", "\\epsilon": "ε", "\\gamma": "γ",
        "\\beta": "β", "\\Sigma": "Σ", "\\sum": "Σ", "\\leq": "≤", "\\geq": "≥", "\\times": "×"}


def plain(label: str) -> str:
    """A label in plain text, without matplotlib's math markup.

    ``$\\nu N$`` → ``ν N``, ``$r_{pred}$`` → ``r pred``, ``$C_k(O_i)$`` → ``Cₖ(Oᵢ)``; a line
    break becomes a space."""
    for tex, character in _TEX.items():
        label = re.sub(re.escape(tex) + r"(?![A-Za-z])", character, label)
    label = re.sub(r"_\{?([A-Za-z0-9]+)\}?", _subscript, label)
    label = label.replace("$", "").replace("{", "").replace("}", "").replace("\\", "")
    return " ".join(label.split())


_SUBSCRIPTS = str.maketrans("0123456789aehijklmnoprstuvx", "₀₁₂₃₄₅₆₇₈₉ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ")


def _subscript(match: re.Match) -> str:
    """A TeX subscript in Unicode subscripts, or after a space where one of its characters has none.

    ``k`` → ``ₖ``; ``pred`` → `` pred``."""
    text = match.group(1)
    shown = text.translate(_SUBSCRIPTS)
    return shown if all(a != b for a, b in zip(text, shown)) else f" {text}"


def alt_text(fig, what: str) -> str:
    """A figure described from its data for a reader who cannot see it.

    Per panel, it says what is plotted against what, and where each series ends (a curve)
    or lies (points)."""
    data = figure_data(fig)
    parts = [what]
    for panel, rows in data.groupby("panel", sort=False):
        first = rows.iloc[0]
        axes = (f"{first.y_label} against {first.x_label}; "
                if first.y_label and first.x_label else "")
        points = rows[rows.marker_size.notna()]
        ends = [f"{series} ends at {_number(curve.y.iloc[-1])} (x = {_number(curve.x.iloc[-1])})"
                for series, curve in rows[rows.marker_size.isna()].groupby("series", sort=False)]
        if len(points):
            ends.append(f"{len(points)} points, y from {_number(points.y.min())} to "
                        f"{_number(points.y.max())}")
        parts.append(f"{panel}: {axes}" + "; ".join(ends))
    return ". ".join(parts) + "."


def log_steps(config: dict) -> np.ndarray:
    """The training step at which each log of a run with ``config`` was taken."""
    n = config["steps"] // config["log_every"]
    return config["log_every"] * np.arange(1, n + 1)
