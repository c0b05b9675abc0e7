"""Figures of Chapter 4."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.patches import Rectangle

from devrl.book.plotting import DISTINCT, band_plot, legend_below, legend_under
from devrl.clic.analysis import global_competence, steps_of
from devrl.clic.layouts import GRID_SIZE, START, Layout
from devrl.runs.store import stack

# Where, inside a cell, the marker of object i goes (a 3×2 arrangement, so the
# six objects of Eh that share a cell stay readable).
_SLOTS = [(0.18, 0.74), (0.5, 0.74), (0.82, 0.74), (0.18, 0.26), (0.5, 0.26), (0.82, 0.26)]


def draw_layout(ax, layout: Layout, colors=None) -> None:
    """Draw an environment like the thesis' Figure 4.1 on ``ax``.

    The drawing shows the 11×11 grid, each object's cells in its colour numbered in the
    order they must be acted on, the start cell, and uncontrollable objects (learner
    cannot advance them) drawn hollow."""
    colors = colors or DISTINCT
    ax.set_xlim(0, GRID_SIZE)
    ax.set_ylim(0, GRID_SIZE)
    ax.set_aspect("equal")
    ax.set_xticks(range(GRID_SIZE + 1), minor=False)
    ax.set_yticks(range(GRID_SIZE + 1), minor=False)
    ax.set_xticklabels([])
    ax.set_yticklabels([])
    ax.tick_params(length=0)
    ax.grid(True, color="0.85", linewidth=0.8)
    # the start cell is named in the legend: a word inside it would hide an object's marker there
    ax.add_patch(Rectangle(START, 1, 1, facecolor="0.8", edgecolor="0.5", linewidth=1.2))
    for i, (cells, controllable) in enumerate(zip(layout.objects, layout.controllable)):
        dx, dy = _SLOTS[i]
        for k, (x, y) in enumerate(cells, start=1):
            ax.scatter(x + dx, y + dy, s=115, marker="o", linewidths=1.0,
                       facecolor=colors[i] if controllable else "white", edgecolor=colors[i])
            ax.text(x + dx, y + dy, str(k), ha="center", va="center", fontsize=8,
                    color="white" if controllable else colors[i], fontweight="bold")
    ax.set_title(layout.name)


def figure_layouts(layouts) -> plt.Figure:
    """One panel per environment, with a shared legend of the objects."""
    # cells large enough for six objects' markers side by side, as in Eh's shared cells
    fig, axes = plt.subplots(1, len(layouts), figsize=(5.6 * len(layouts), 6.0))
    axes = [axes] if len(layouts) == 1 else list(axes)
    colors = DISTINCT[:max(len(layout.objects) for layout in layouts)]
    for ax, layout in zip(axes, layouts):
        draw_layout(ax, layout, colors)
    handles: list[Artist] = [plt.Line2D([], [], marker="o", linestyle="", color=c,
                                        label=f"O{i + 1}") for i, c in enumerate(colors)]
    handles.append(Rectangle((0, 0), 1, 1, facecolor="0.8", edgecolor="0.5", label="start"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
    fig.subplots_adjust(bottom=0.1, wspace=0.06)
    return fig


AGENT_STYLE = {"CLIC": dict(color="#d62728", linestyle="-"),
               "CLIC-RND": dict(color="#1f77b4", linestyle="--")}
BOB_LABELS = {"none": "no Bob", "123": "Bob on O1–O3", "all": "Bob on all", "4": "Bob on O4",
              "56": "Bob on O5, O6", "teaching": "Bob teaching"}


def _band(ax, runs, values, label, **style):
    line = band_plot(ax, steps_of(runs) / 1000, values, label, color=style.get("color"))
    line.set_linestyle(style.get("linestyle", "-"))


def _competence_panel(ax, results, names, title, label_of):
    for name in names:
        environment, agent, bob = name.split("/")
        style = AGENT_STYLE[agent] if label_of == "agent" else {}
        _band(ax, results[name], global_competence(results[name]),
              agent if label_of == "agent" else BOB_LABELS[bob], **style)
    ax.set(title=title, xlabel="steps (×1000)", ylabel="C(k)", ylim=(-0.02, 1.02))


def _panels(n, width=4.2, height=3.4):
    fig, axes = plt.subplots(1, n, figsize=(width * n, height), squeeze=False)
    return fig, list(axes[0])


def figure_4_2(results) -> plt.Figure:
    """Figure 4.2: C(k) with Bob in different roles, A in E6 and B in Eh.

    A: C(k) in E6 with Bob doing nothing, acting on O1–O3, acting on all.
    B: C(k) in Eh with no Bob, Bob on O4, Bob on O5 and O6."""
    fig, (a, b) = _panels(2)
    _competence_panel(a, results, ["E6/CLIC/none", "E6/CLIC/123", "E6/CLIC/all"], "A. E6", "bob")
    _competence_panel(b, results, ["Eh/CLIC/none", "Eh/CLIC/4", "Eh/CLIC/56"], "B. Eh", "bob")
    for ax in (a, b):  # the two panels' Bobs differ: a legend each
        legend_under(ax)
    return fig


#: Logs summed for imitation curves: demos come every 5000 steps and logs every
#: 2000, so single windows alternate between 0 and 100 minibatches.
IMITATION_LOGS = 5
PERIOD_LABEL = "$I(O_%d)$ per 10K steps"


def imitation_per_period(values: np.ndarray, logs: int = IMITATION_LOGS) -> np.ndarray:
    """Imitation minibatches over the last ``logs`` log windows (running sum on axis 1)."""
    cumulative = np.cumsum(values, axis=1)
    shifted = np.concatenate([np.zeros_like(cumulative[:, :logs]), cumulative[:, :-logs]], 1)
    return cumulative - shifted[:, :values.shape[1]]


def _per_object_panel(ax, runs, curve, title, ylabel, objects=None):
    values = stack(runs, curve)
    if curve == "imitation":
        values = imitation_per_period(values)
    for i in objects if objects is not None else range(values.shape[-1]):
        band_plot(ax, steps_of(runs) / 1000, values[..., i], f"O{i + 1}", color=DISTINCT[i])
    ax.set(title=title, xlabel="steps (×1000)", ylabel=ylabel)


def figure_4_3(results) -> plt.Figure:
    """Competence per object in E6 with Bob teaching in order: A CLIC-RND, B CLIC."""
    fig, axes = _panels(2)
    for ax, (panel, agent) in zip(axes, (("A", "CLIC-RND"), ("B", "CLIC"))):
        _per_object_panel(ax, results[f"E6/{agent}/teaching"], "competence",
                          f"{panel}. {agent}", "$C_k(O_i)$")
        ax.set_ylim(-0.02, 1.02)
    legend_below(fig, ncol=6)
    return fig


def figure_4_4(results) -> plt.Figure:
    """C(k) of CLIC-RND and CLIC with Bob acting on all objects: A E6, B E3, C E1."""
    fig, axes = _panels(3, width=3.8)
    for ax, (panel, env) in zip(axes, (("A", "E6"), ("B", "E3"), ("C", "E1"))):
        _competence_panel(ax, results, [f"{env}/CLIC-RND/all", f"{env}/CLIC/all"],
                          f"{panel}. {env}", "agent")
    legend_below(fig)
    return fig


def figure_4_5(results) -> plt.Figure:
    """E1 runs of Figure 4.4: A LP_k(O1), B I_k(O1), C C_k(O1), D I_k(O6).

    B and D are on one scale, so that their levels compare."""
    fig, axes = plt.subplots(2, 2, figsize=(8.4, 6.4))
    axes[0, 1].sharey(axes[1, 1])
    panels = (("A", "progress", 0, "$LP_k(O_1)$"), ("B", "imitation", 0, PERIOD_LABEL % 1),
              ("C", "competence", 0, "$C_k(O_1)$"), ("D", "imitation", 5, PERIOD_LABEL % 6))
    for ax, (panel, curve, obj, label) in zip(axes.flat, panels):
        for agent in ("CLIC-RND", "CLIC"):
            runs = results[f"E1/{agent}/all"]
            values = stack(runs, curve)[..., obj]
            if curve == "imitation":
                values = imitation_per_period(values)
            _band(ax, runs, values, agent, **AGENT_STYLE[agent])
        ax.set(title=f"{panel}. {label}", xlabel="steps (×1000)")
    fig.tight_layout()
    legend_below(fig)
    return fig


def figure_4_6(results) -> plt.Figure:
    """C(k) in Eh of CLIC-RND and CLIC: A Bob acting on random objects, B Bob teaching."""
    fig, axes = _panels(2)
    # Bob on all objects demonstrates one drawn at random each time: the caption's words
    titles = {"all": "Bob on random objects", "teaching": BOB_LABELS["teaching"]}
    for ax, (panel, bob) in zip(axes, (("A", "all"), ("B", "teaching"))):
        _competence_panel(ax, results, [f"Eh/CLIC-RND/{bob}", f"Eh/CLIC/{bob}"],
                          f"{panel}. Eh, {titles[bob]}", "agent")
    legend_below(fig)
    return fig


def figure_4_7(results) -> plt.Figure:
    """Eh, Bob teaching: competence and imitation minibatches per object, of CLIC-RND and CLIC.

    A/C show competence per object, B/D imitation minibatches per object, for CLIC-RND (A, B)
    and CLIC (C, D)."""
    fig, axes = plt.subplots(2, 2, figsize=(8.4, 6.4))
    for row, agent in enumerate(("CLIC-RND", "CLIC")):
        runs = results[f"Eh/{agent}/teaching"]
        _per_object_panel(axes[row, 0], runs, "competence", f"{'AC'[row]}. {agent}: competence",
                          "$C_k(O_i)$")
        axes[row, 0].set_ylim(-0.02, 1.02)
        _per_object_panel(axes[row, 1], runs, "imitation", f"{'BD'[row]}. {agent}: imitation",
                          "minibatches per 10K steps")
    fig.tight_layout()
    legend_below(fig, ncol=6)
    return fig
