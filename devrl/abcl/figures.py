"""Figures 3.3-3.5 of the thesis (§3.3.3)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns

from devrl.plotting import band_plot, log_steps
from devrl.validation import check_choice

STRATEGY_LABELS = {"baseline": "baseline (ε = 0.02)", "random": "RANDOM-ε", "active": "ACTIVE-ε"}


def steps_of(runs) -> np.ndarray:
    """The training step of each log of a strategy's runs."""
    return log_steps(runs[0].record["config"])


def curves(runs, name: str) -> np.ndarray:
    """A logged curve of every run, stacked: runs × logs (× ε)."""
    return np.stack([r.curves[name] for r in runs])


#: Figure 3.3's success at ε = 0.02: the competence test's score (the target actor
#: on the test's 10 fresh targets: the original code's measure) or the separate
#: evaluation of the online actor on 10 other targets.
MEASURES = {"test": "competence test (target actor)", "evaluation": "evaluation (online actor)"}


def success(runs, measure: str = "test") -> np.ndarray:
    """Runs × logs: the success rate at ε = 0.02 by ``measure`` (:data:`MEASURES`)."""
    check_choice("measure", measure, MEASURES)
    if measure == "evaluation":
        return curves(runs, "success")
    config = runs[0].record["config"]
    return curves(runs, "competence")[..., config["epsilons"].index(config["eval_epsilon"])]


def episode_shares(runs, cumulative: bool = False) -> np.ndarray:
    """Runs × logs × ε: share of the episodes started with each ε, in each log
    window, or (``cumulative``) since the start of training, as the original
    code counted them and the thesis' caption reads ("proportions of all ε sampled")."""
    episodes = curves(runs, "episodes")
    if cumulative:
        episodes = episodes.cumsum(1)
    return episodes / np.maximum(episodes.sum(-1, keepdims=True), 1)


def figure_3_3(results, measure: str = "test") -> plt.Figure:
    """Success rate at ε = 0.02 (``measure``), mean ± 1 std over runs, for the three
    strategies."""
    fig, ax = plt.subplots(figsize=(6, 3.8))
    for strategy, runs in results.items():
        band_plot(ax, steps_of(runs) / 1000, success(runs, measure), STRATEGY_LABELS[strategy],
                  center="mean")
    ax.set(xlabel="steps (×1000)", ylabel="success rate at ε = 0.02", ylim=(-0.02, 1.02),
           title=MEASURES[measure])
    ax.legend(loc="upper left")
    return fig


def _per_epsilon(ax, runs, values, ylabel):
    epsilons = runs[0].record["config"]["epsilons"]
    colors = sns.color_palette("viridis", len(epsilons))
    for i, eps in enumerate(epsilons):
        ax.plot(steps_of(runs) / 1000, values[..., i].mean(0), color=colors[i], label=f"ε = {eps}")
    ax.set(xlabel="steps (×1000)", ylabel=ylabel)
    ax.legend(loc="best", fontsize="small")


def figure_3_4(results) -> plt.Figure:
    """ACTIVE-ε: competence progress per ε, mean over runs."""
    fig, ax = plt.subplots(figsize=(6, 3.8))
    runs = results["active"]
    _per_epsilon(ax, runs, curves(runs, "cp"), "competence progress $cp_i$")
    return fig


def figure_3_5(results) -> plt.Figure:
    """ACTIVE-ε: share of the episodes started with each ε since the start (A, the
    thesis' and the code's quantity) and in each 1000-step window (B), mean over runs."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    runs = results["active"]
    for ax, cumulative, title in ((axes[0], True, "A: since the start of training"),
                                  (axes[1], False, "B: in each 1000-step window")):
        _per_epsilon(ax, runs, episode_shares(runs, cumulative), "share of episodes")
        ax.set(ylim=(-0.02, 1.02), title=title)
    return fig
