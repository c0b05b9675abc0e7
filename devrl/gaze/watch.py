"""Chapter 2's animation: one trial of the book's best configuration (μ = 1, ν = 10), step by step.

The trial is replayed with its states and the tutor's gaze recorded, and drawn
step by step around its first placements.

The replay is a trial of the committed profile trained again (a few seconds);
its actions must equal the stored trial's, so the animation shows the run
behind the figures and never a stale one.
"""

from __future__ import annotations

import numpy as np

from devrl.book import animation
from devrl.book.animation import figure_frame
from devrl.gaze import experiments
from devrl.gaze.agent import PLACEMENT_CORRECT
from devrl.gaze.environment import BLUE_BOX, BLUE_SOURCE, PICK, PUT, RED_BOX, RED_SOURCE, SIZE
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore

#: Steps shown: before the trial's first placement (at step 192 at ``paper``) and
#: after; a profile with shorter trials shows all of them.
SHOWN = (150, 330)
FPS = 8


def watched_run(profile: Profile, store: ResultStore, book_run) -> dict[str, np.ndarray]:
    """The watched trial's curves (computed if missing); refused if they differ from ``book_run``'s.

    ``book_run`` is the stored trial it replays."""
    return animation.watched_run(experiments.EXPERIMENT, profile, store, book_run)


def frames(curves: dict[str, np.ndarray], shown=SHOWN) -> list[np.ndarray]:
    """One frame per step of ``shown``, drawing the grid, the agent and the two gazes.

    Each frame shows the grid with the sources and boxes, the agent and the block it holds,
    where it looks and where the tutor looks."""
    import matplotlib.pyplot as plt

    steps = len(curves["action"])
    first, last = shown if shown[1] <= steps else (0, steps)
    fig, ax = plt.subplots(figsize=(3.2, 3.6), dpi=120)  # its texts legible
    out = []
    for k in range(first, last):
        ax.clear()
        _draw(ax, curves, k)
        out.append(figure_frame(fig))
    plt.close(fig)
    return out


def _draw(ax, curves, k):
    state, tutor = curves["state"][k], curves["tutor_gaze"][k]
    ax.set(xlim=(-0.5, SIZE - 0.5), ylim=(-0.5, SIZE - 0.5), xticks=[], yticks=[], aspect="equal")
    for x in range(SIZE + 1):
        ax.axhline(x - 0.5, color="0.85", lw=0.8)
        ax.axvline(x - 0.5, color="0.85", lw=0.8)
    for (x, y), colour in ((RED_BOX, "tab:red"), (BLUE_BOX, "tab:blue")):
        ax.add_patch(plt_rectangle((x - 0.4, y - 0.4), 0.8, 0.8, colour, fill=False, lw=2.5))
    for (x, y), colour in ((RED_SOURCE, "tab:red"), (BLUE_SOURCE, "tab:blue")):
        ax.scatter([x - 0.15, x, x + 0.15], [y - 0.15, y, y - 0.15], s=60, marker="s", c=colour)
    gx, gy = state[4], state[5]
    ax.add_patch(plt_rectangle((gx - 0.47, gy - 0.47), 0.94, 0.94, "0.2", fill=False, lw=1.2,
                               ls="--"))
    ax.scatter([tutor[0]], [tutor[1]], s=700, facecolors="none", edgecolors="tab:orange", lw=2.5)
    ax.scatter([state[0]], [state[1]], s=260, c="black", zorder=3)
    if state[2] or state[3]:
        ax.scatter([state[0] + 0.22], [state[1] + 0.22], s=70, marker="s", zorder=4,
                   c="tab:red" if state[2] else "tab:blue", edgecolors="white")
    placed = int((curves["placement"][:k] == PLACEMENT_CORRECT).sum())
    action = {PICK: "→ pick", PUT: "→ put"}.get(int(curves["action"][k]), "")
    ax.set_title(f"step {k} {action}\nblocks placed: {placed}", fontsize=9, loc="left")


def plt_rectangle(xy, width, height, colour, **style):
    from matplotlib.patches import Rectangle

    return Rectangle(xy, width, height, edgecolor=colour, facecolor=colour, **style)
