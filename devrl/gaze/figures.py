"""Figures 2.3-2.7 of the thesis (§2.4) and the planner comparison."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from devrl.book.plotting import DISTINCT, band_plot, legend_below, legend_under, stack_plot
from devrl.gaze.analysis import (
    BIN_WIDTH,
    BINS,
    SHARE_WINDOW,
    accumulated_placements,
    accumulated_reward,
    correct_share_after_switch,
    discovered,
    mean_over_trials_with_placements,
    running_share,
    term_shares,
)
from devrl.gaze.experiments import FIGURES, parse_name
from devrl.gaze.planning import TERMS

TERM_LABELS = {"reward": "environment reward $r_{pred}$", "novelty": "novelty $\\nu N$",
               "gaze": "gaze following $\\mu J$"}


def _label(name: str, *keys) -> str:
    parsed = parse_name(name)
    symbols = {"mu": "μ", "nu": "ν", "reward": "R"}
    return ", ".join(f"{symbols[k]} = {parsed[k]:g}" for k in keys)


def _steps(values) -> np.ndarray:
    return np.arange(1, values.shape[1] + 1)


#: One colour per ν, the same on every figure of the chapter; the ν drawn as
#: curves (Figures 2.3, 2.6, 2.7) take the most distinct (two of Tol's "muted"
#: colours complete the set).
NU_COLORS = dict(zip([1, 5, 10, 0, 0.1, 0.5, 2, 15, 20],
                     [DISTINCT[i] for i in (0, 1, 2, 5, 3, 4, 6)] + ["#332288", "#882255"]))
#: Shares of a ν's trials that Figure 2.4's size key shows.
SIZE_KEY = (0.1, 0.25, 0.5, 1.0)


def _reward_curves(ax, results) -> None:
    """Figure 2.3's curves on ``ax``: one colour per ν, dashed without the tutor."""
    for name in FIGURES["2.3"]:
        parsed, values = parse_name(name), accumulated_reward(results[name])
        ax.plot(_steps(values), values.mean(0), color=NU_COLORS[parsed["nu"]],
                linestyle="-" if parsed["mu"] else "--", label=_label(name, "mu", "nu"))
    ax.set(xlabel="step")


def figure_2_3(results) -> plt.Figure:
    """Accumulated reward, mean over trials: with (μ = 1) and without the tutor."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    _reward_curves(ax, results)
    ax.set_ylabel("accumulated reward")
    legend_below(fig)
    return fig


def figure_2_4(results) -> plt.Figure:
    """Figure 2.4: the final accumulated reward of each trial, binned per ν in the thesis' six bins.

    Each bin is a circle at its mean, its area proportional to the number of trials in it."""
    fig, ax = plt.subplots(figsize=(7, 4))
    names = FIGURES["2.4"]
    for x, name in enumerate(names):
        final = accumulated_reward(results[name])[:, -1]
        which = np.minimum(final // BIN_WIDTH, BINS - 1)
        for b in np.unique(which):
            inside = final[which == b]
            ax.scatter(x, inside.mean(), s=600 * len(inside) / len(final), alpha=0.6,
                       color=DISTINCT[0], edgecolor="black")
    ax.set_xticks(range(len(names)), [f"{parse_name(n)['nu']:g}" for n in names])
    ax.set(xlabel="ν (μ = 1)", ylabel="accumulated reward at the last step")
    key = [Line2D([], [], marker="o", linestyle="", markersize=np.sqrt(600 * share),
                  markerfacecolor=DISTINCT[0], alpha=0.6, markeredgecolor="black",
                  label=f"{share:.0%}") for share in SIZE_KEY]
    fig.legend(handles=key, loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=len(key),
               frameon=False, title="a circle's area: the share of that ν's trials in its bin",
               columnspacing=2.5)
    return fig


def figure_2_5(results) -> plt.Figure:
    """Figure 2.5: the share of each term of eq. 2.8 in the chosen action's Q, mean over trials.

    Each panel's title says how many of its trials found the task, since the mean
    mixes those with the ones that never did."""
    names = FIGURES["2.5"]
    fig, axes = plt.subplots(1, len(names), figsize=(11, 3.8), sharey=True)
    for ax, name in zip(axes, names):
        runs = results[name]
        shares = term_shares(runs).mean(0)
        stack_plot(ax, np.arange(1, len(shares) + 1), shares.T,
                   [TERM_LABELS[t] for t in TERMS], alpha=0.8)
        title = f"{_label(name, 'mu', 'nu')}: {discovered(runs).sum()} of {len(runs)} found the task"
        ax.set(title=title, xlabel="step", ylim=(0, 1))
    axes[0].set_ylabel("share of the chosen action's Q")
    legend_below(fig, ncol=3)
    return fig


def figure_2_6(results) -> plt.Figure:
    """Figure 2.6, reward-free learning: blocks put in boxes (×100) accumulated, median and band.

    The median and 25-75% band are over trials; one colour per ν, dashed without the tutor."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name in FIGURES["2.6"]:
        parsed, values = parse_name(name), accumulated_placements(results[name])
        band_plot(ax, _steps(values), values, _label(name, "mu", "nu"),
                  color=NU_COLORS[parsed["nu"]], linestyle="-" if parsed["mu"] else "--")
    ax.set(xlabel="step", ylabel="reward for blocks in boxes\n(100 a block), accumulated")
    legend_below(fig, ncol=3)
    return fig


def _share_curve(ax, name, share, steps) -> None:
    parsed = parse_name(name)
    defined = (~np.isnan(share)).any(1).sum()
    ax.plot(steps, mean_over_trials_with_placements(share), color=NU_COLORS[parsed["nu"]],
            linestyle="--" if parsed["reward"] else "-",
            label=f"{_label(name, 'reward', 'nu')} ({defined}/{len(share)})")


def figure_2_7(results, window: int = SHARE_WINDOW) -> plt.Figure:
    """Figure 2.7: the share of correct placements, MATCHING, then OPPOSITE after the switch.

    Left, the share of correct placements over the last ``window`` steps across the whole run
    (the reading of the thesis' "evolution of the proportion" the book tests); right, the share
    among all placements since the switch. Plain lines without environment reward (R = 0),
    dashed with it, as in the thesis; each curve is the mean over the trials with a placement
    in the window (their count in the legend: trials with at least one)."""
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    switch = results[FIGURES["2.7"][0]][0].record["config"]["switch_step"]
    for name in FIGURES["2.7"]:
        runs = results[name]
        share = running_share(runs, window)
        _share_curve(left, name, share, _steps(share))
        since = correct_share_after_switch(runs)
        _share_curve(right, name, since, _steps(since))
    left.axvline(switch, color="grey", linestyle=":", linewidth=1)
    left.set(xlabel="step (switch at the dotted line)", ylabel="share of correct placements",
             title=f"last {window} steps", ylim=(-0.02, 1.02))
    right.set(xlabel="steps after the switch", title="since the switch")
    for ax in (left, right):
        ax.axhline(0.5, color="grey", linewidth=0.8)
        legend_under(ax)  # the counts of trials with a placement differ by panel
    return fig


def figure_planners(comparison) -> plt.Figure:
    """Figure 2.3's curves with each planner, side by side."""
    fig, axes = plt.subplots(1, len(comparison), figsize=(11, 3.8), sharey=True)
    for ax, (planner, runs) in zip(axes, comparison.items()):
        _reward_curves(ax, runs)
        ax.set_title({"vi": "value iteration", "uct": "UCT"}[planner])
    axes[0].set_ylabel("accumulated reward")
    legend_below(fig)
    return fig
