"""Figures 3.3-3.5 of the thesis (§3.3.3)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from devrl.abcl.analysis import MEASURES, episode_shares, steps_of, success
from devrl.abcl.noise import fallback_logs, noise_cp_curves, noise_window_shares
from devrl.book.plotting import DISTINCT, band_plot, legend_below
from devrl.runs.store import stack
from devrl.verdicts.estimates import verdict_rng

STRATEGY_LABELS = {"baseline": "baseline (ε = 0.02)", "random": "RANDOM-ε", "active": "ACTIVE-ε"}


def figure_3_3(results, measure: str = "test") -> plt.Figure:
    """Figure 3.3: the success rate at ε = 0.02 (``measure``) of the three strategies.

    Each curve is the mean ± 1 std over runs."""
    fig, ax = plt.subplots(figsize=(6, 3.8))
    for strategy, runs in results.items():
        band_plot(ax, steps_of(runs) / 1000, success(runs, measure), STRATEGY_LABELS[strategy],
                  center="mean")
    ax.set(xlabel="steps (×1000)", ylabel="success rate at ε = 0.02", ylim=(-0.02, 1.02),
           title=MEASURES[measure])
    legend_below(fig, ncol=3)
    return fig


#: The logs a noisy panel's running mean spans (a log every 1000 steps): 10K steps.
SMOOTHED_LOGS = 10


def _per_epsilon(ax, runs, values, ylabel, title, smooth: int = 1):
    """Draw on ``ax`` one line per ε, the mean over runs of ``values``.

    ``values`` is runs × logs × ε; a log where no run has a value is left blank. With ``smooth``
    > 1, each line is the centred running mean over that many logs, drawn over the mean at
    each log (faint), which the figure's data keep too."""
    epsilons = runs[0].record["config"]["epsilons"]
    defined = ~np.isnan(values)
    mean = np.where(defined.any(0), np.where(defined, values, 0).sum(0)
                    / np.maximum(defined.sum(0), 1), np.nan)
    steps = steps_of(runs) / 1000
    for i, eps in enumerate(epsilons):
        if smooth > 1:
            raw, = ax.plot(steps, mean[..., i], color=DISTINCT[i], alpha=0.25, linewidth=0.6,
                           label="_each log")
            raw.series = f"ε = {eps}, each log"
            ax.plot(steps, pd.Series(mean[..., i]).rolling(smooth, center=True, min_periods=1)
                    .mean().to_numpy(), color=DISTINCT[i], label=f"ε = {eps}")
        else:
            ax.plot(steps, mean[..., i], color=DISTINCT[i], label=f"ε = {eps}")
    ax.set(xlabel="steps (×1000)", ylabel=ylabel, title=title)


def figure_3_4(results) -> plt.Figure:
    """Figure 3.4: ACTIVE-ε's competence progress per ε, mean over runs, beside the tests' noise.

    A is the thesis' figure; B, beside it, the cp the tests' noise alone gives around the
    competences measured."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    runs = results["active"]
    _per_epsilon(axes[0], runs, stack(runs, "cp"), "competence progress $cp_i$",
                 "A: measured (eq. 3.5), 10K-step mean", SMOOTHED_LOGS)
    _per_epsilon(axes[1], runs, noise_cp_curves(runs), "competence progress $cp_i$",
                 "B: the tests' noise alone")
    axes[1].tick_params(labelleft=True)  # the shared scale read on each panel
    legend_below(fig)
    return fig


def figure_3_5(results) -> plt.Figure:
    """Figure 3.5: ACTIVE-ε's share of the episodes started with each ε, mean over runs.

    The share since the start (A, the thesis' and the code's quantity) and in each 1000-step
    window (B); beside them (C) the shares eq. 3.6 gives when cp is the tests' noise alone, and
    (dotted) the share of runs whose every cp is 0, so that the next window falls back to
    ε = 0.02."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8), sharey=True)
    runs = results["active"]
    _per_epsilon(axes[0], runs, episode_shares(runs, True), "share of episodes",
                 "A: since the start of training")
    _per_epsilon(axes[1], runs, episode_shares(runs), "share of episodes",
                 "B: per 1000-step window, 10K-step mean", SMOOTHED_LOGS)
    _per_epsilon(axes[2], runs, noise_window_shares(runs, verdict_rng()), "share of episodes",
                 "C: eq. 3.6 on the tests' noise, 10K-step mean", SMOOTHED_LOGS)
    axes[2].plot(steps_of(runs) / 1000, fallback_logs(runs).mean(0), color="0.3", linestyle=":",
                 linewidth=1.2, label="runs with every cp = 0 (→ ε = 0.02)")
    for ax in axes:
        ax.set(ylim=(-0.02, 1.02))
        ax.tick_params(labelleft=True)
    legend_below(fig, ncol=5)
    return fig


def fallback_table(runs, start: int, end: int) -> list[dict]:
    """A row per run of ACTIVE-ε on the logs whose every cp is 0.

    The sampler then falls back to ε = 0.02 for the next window. Each row counts those logs over
    the whole run and over the logs in (start, end], and gives the share of ε = 0.02 among the
    episodes of those windows and the share of those episodes that the fallback drew."""
    steps = steps_of(runs)
    inside = (steps > start) & (steps <= end)
    fallback = fallback_logs(runs)
    if steps[-1] < end:  # the runs end before the window: only the whole-run count
        return [{"run": i, "logs with every cp = 0": f"{fallback[i].sum()} of {len(steps)}"}
                for i in range(len(runs))]
    episodes = stack(runs, "episodes")[:, inside]  # runs × windows × ε
    per_window = episodes.sum(-1)
    total = np.maximum(per_window.sum(1), 1)
    after_fallback = np.concatenate([np.zeros_like(fallback[:, :1]), fallback[:, :-1]], 1)[:, inside]
    share_002 = episodes[..., 0].sum(1) / total
    drawn = (per_window * after_fallback).sum(1) / total
    window = f"{start // 1000}K–{end // 1000}K"
    return [{"run": i, "logs with every cp = 0": f"{fallback[i].sum()} of {len(steps)}",
             f"of the {inside.sum()} logs in {window}": int(fallback[i, inside].sum()),
             f"share of ε = 0.02 in {window}": f"{share_002[i]:.2f}",
             "share of the episodes there drawn by the fallback": f"{drawn[i]:.2f}"}
            for i in range(len(runs))]
