"""Chapter 3's quantities, computed from the stored runs.

They are what its figures draw and its claims test (:mod:`devrl.abcl.figures`,
:mod:`devrl.abcl.claims`; the tests' noise alone is :mod:`devrl.abcl.noise`)."""

from __future__ import annotations

import numpy as np

from devrl.book.plotting import log_steps
from devrl.runs.store import stack
from devrl.runs.validation import check_choice


def steps_of(runs) -> np.ndarray:
    """The training step of each log of a strategy's runs."""
    return log_steps(runs[0].record["config"])


#: Figure 3.3's success at ε = 0.02: the competence test's score (the target actor
#: on the test's 10 fresh targets: the original code's measure) or the separate
#: evaluation of the online actor on 10 other targets.
MEASURES = {"test": "competence test (target actor)", "evaluation": "evaluation (online actor)"}


def success(runs, measure: str = "test") -> np.ndarray:
    """Runs × logs: the success rate at ε = 0.02 by ``measure`` (:data:`MEASURES`)."""
    check_choice("measure", measure, MEASURES)
    if measure == "evaluation":
        return stack(runs, "success")
    config = runs[0].record["config"]
    return stack(runs, "competence")[..., config["epsilons"].index(config["eval_epsilon"])]


def episode_shares(runs, cumulative: bool = False) -> np.ndarray:
    """Runs × logs × ε: the share of the episodes started with each ε.

    The share is taken in each log window, or (``cumulative``) since the start of training, as the
    original code counted them and the thesis' caption reads ("proportions of all ε sampled")."""
    episodes = stack(runs, "episodes")
    if cumulative:
        episodes = episodes.cumsum(1)
    return episodes / np.maximum(episodes.sum(-1, keepdims=True), 1)
