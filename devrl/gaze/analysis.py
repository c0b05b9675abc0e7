"""Chapter 2's quantities, computed from the stored trials.

They are what its figures draw and its claims test (:mod:`devrl.gaze.figures`,
:mod:`devrl.gaze.claims`)."""

from __future__ import annotations

import numpy as np

from devrl.gaze.agent import PLACEMENT_CORRECT, PLACEMENT_WRONG
from devrl.runs.store import stack

#: Final-reward bins of Figure 2.4: [0, 1000), [1000, 2000), ..., the thesis' six up
#: to 6000; a final reward above 6000 falls in the last, [5000, 6000] (none has yet).
BIN_WIDTH, BINS = 1000, 6
#: Steps of the trailing window of Figure 2.7's running share of correct placements
#: (the thesis says "the evolution of the proportion", not over how many steps).
SHARE_WINDOW = 200

def accumulated_reward(runs) -> np.ndarray:
    """Trials × steps: environment reward accumulated since step 0."""
    return stack(runs, "reward").cumsum(1)


def accumulated_placements(runs) -> np.ndarray:
    """Trials × steps: blocks put in boxes × 100, accumulated (Figure 2.6)."""
    return 100 * (stack(runs, "placement") != 0).cumsum(1)


def term_shares(runs) -> np.ndarray:
    """Trials × steps × terms: each term's share |Q_k| / Σ_k |Q_k| of the chosen action's Q.

    Figure 2.5's quantity; steps where Q = 0 count as no share."""
    q = np.abs(stack(runs, "q_terms"))
    return q / np.maximum(q.sum(-1, keepdims=True), 1e-12)


def correct_share_after_switch(runs) -> np.ndarray:
    """Trials × steps after the switch: the share of correct (OPPOSITE) placements since the switch.

    The share is among the placements made since the switch (NaN before the first)."""
    switch = runs[0].record["config"]["switch_step"]
    placement = stack(runs, "placement")[:, switch:]
    correct = (placement == PLACEMENT_CORRECT).cumsum(1)
    made = correct + (placement == PLACEMENT_WRONG).cumsum(1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(made > 0, correct / made, np.nan)


def running_share(runs, window: int = SHARE_WINDOW) -> np.ndarray:
    """Trials × steps: the share of correct placements among those of the last ``window`` steps.

    A placement is correct for the task of its step (MATCHING, then OPPOSITE); the share is
    taken over the whole run (NaN where the window holds none)."""
    placement = stack(runs, "placement")
    trailing = lambda x: np.convolve(x, np.ones(window))[:len(x)]  # noqa: E731
    correct = np.apply_along_axis(trailing, 1, (placement == PLACEMENT_CORRECT).astype(float))
    made = correct + np.apply_along_axis(trailing, 1, (placement == PLACEMENT_WRONG).astype(float))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(made > 0, correct / np.maximum(made, 1), np.nan)


def mean_over_trials_with_placements(share: np.ndarray) -> np.ndarray:
    """Per step, the mean over the trials whose share is defined (NaN if none)."""
    defined = ~np.isnan(share)
    count = defined.sum(0)
    return np.where(count > 0, np.where(defined, share, 0).sum(0) / np.maximum(count, 1), np.nan)


def discovered(runs) -> np.ndarray:
    """Per trial, whether it was ever rewarded (it found the task)."""
    return np.asarray((stack(runs, "reward") > 0).any(1))
