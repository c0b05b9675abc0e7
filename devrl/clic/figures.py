"""Figures of Chapter 4."""

from __future__ import annotations

import matplotlib.pyplot as plt
import seaborn as sns
from matplotlib.patches import Rectangle

from devrl.clic.layouts import GRID_SIZE, START, Layout

# Where, inside a cell, the marker of object i goes (a 3×2 arrangement, so the
# six objects of Eh that share a cell stay readable).
_SLOTS = [(0.22, 0.72), (0.5, 0.72), (0.78, 0.72), (0.22, 0.3), (0.5, 0.3), (0.78, 0.3)]


def draw_layout(ax, layout: Layout, colors=None) -> None:
    """Draw an environment like the thesis' Figure 4.1: the 11×11 grid, each
    object's cells in its colour numbered in the order they must be acted on,
    the start cell, and uncontrollable objects (learner cannot advance them)
    drawn hollow."""
    colors = colors or sns.color_palette("colorblind", len(layout.objects))
    ax.set_xlim(0, GRID_SIZE)
    ax.set_ylim(0, GRID_SIZE)
    ax.set_aspect("equal")
    ax.set_xticks(range(GRID_SIZE + 1), minor=False)
    ax.set_yticks(range(GRID_SIZE + 1), minor=False)
    ax.set_xticklabels([])
    ax.set_yticklabels([])
    ax.tick_params(length=0)
    ax.grid(True, color="0.85", linewidth=0.8)
    ax.add_patch(Rectangle(START, 1, 1, facecolor="0.85", edgecolor="none"))
    ax.text(START[0] + 0.5, START[1] + 0.5, "start", ha="center", va="center", fontsize=6)
    for i, (cells, controllable) in enumerate(zip(layout.objects, layout.controllable)):
        dx, dy = _SLOTS[i]
        for k, (x, y) in enumerate(cells, start=1):
            ax.scatter(x + dx, y + dy, s=90, marker="o", linewidths=1.2,
                       facecolor=colors[i] if controllable else "white", edgecolor=colors[i])
            ax.text(x + dx, y + dy, str(k), ha="center", va="center", fontsize=6,
                    color="white" if controllable else colors[i], fontweight="bold")
    ax.set_title(layout.name)


def figure_layouts(layouts) -> plt.Figure:
    """One panel per environment, with a shared legend of the objects."""
    fig, axes = plt.subplots(1, len(layouts), figsize=(4.2 * len(layouts), 4.6))
    axes = [axes] if len(layouts) == 1 else list(axes)
    colors = sns.color_palette("colorblind", max(len(l.objects) for l in layouts))
    for ax, layout in zip(axes, layouts):
        draw_layout(ax, layout, colors)
    handles = [plt.Line2D([], [], marker="o", linestyle="", color=c, label=f"O{i + 1}")
               for i, c in enumerate(colors)]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    fig.subplots_adjust(bottom=0.12, wspace=0.08)
    return fig
