"""Planning on the learnt tabular model (thesis §2.2.2).

:func:`value_iteration` solves the expected model exactly over an enumerated
state space, which is what UCT's estimates converge to with enough rollouts.
"""

from __future__ import annotations

import numpy as np

from devrl.validation import check_float, check_int


def value_iteration(transitions: np.ndarray, rewards: np.ndarray, gamma: float = 0.9,
                    tolerance: float = 1e-8, max_sweeps: int = 10_000) -> np.ndarray:
    """Q* of a finite MDP: ``transitions`` (S, A, S) next-state probabilities,
    ``rewards`` (S, A) expected rewards. Returns Q (S, A)."""
    check_float("gamma", gamma, low=0.0, high=0.999999)
    check_int("max_sweeps", max_sweeps, low=1)
    q = np.zeros_like(rewards, dtype=float)
    for _ in range(max_sweeps):
        updated = rewards + gamma * transitions @ q.max(1)
        if np.abs(updated - q).max() < tolerance:
            return updated
        q = updated
    return q
