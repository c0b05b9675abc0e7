"""Plain reference implementations that the tests check the library's batched
code against (none of them runs in the book)."""

import numpy as np

from devrl.gaze.trees import entropy
from devrl.runs.validation import check_float, check_int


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


def gain_ratio(labels, goes_left) -> float:
    """Quinlan's gain ratio of the binary split ``goes_left`` (bool per example)."""
    labels, goes_left = np.asarray(labels), np.asarray(goes_left, dtype=bool)
    n, left = len(labels), int(goes_left.sum())
    if left in (0, n):
        return 0.0
    w = np.array([left, n - left]) / n
    gain = entropy(labels) - w[0] * entropy(labels[goes_left]) - w[1] * entropy(labels[~goes_left])
    split_info = float(-(w * np.log2(w)).sum())
    return gain / split_info


class Visited:
    """The set V of (state, action) pairs of the real steps so far."""

    def __init__(self, low, high, n_actions: int):
        self.low, self.high = np.asarray(low, float), np.asarray(high, float)
        span = self.high - self.low
        # Zero-range features cannot differ: they are left out of the distance.
        self.scale = np.where(span > 0, 1.0 / np.where(span > 0, span, 1.0), 0.0)
        self.states = [set() for _ in range(n_actions)]
        self._arrays: list[np.ndarray | None] = [None] * n_actions

    def add(self, state, action: int) -> None:
        key = tuple(int(v) for v in state)
        if key not in self.states[action]:
            self.states[action].add(key)
            self._arrays[action] = None

    def novelty(self, state, action: int) -> float:
        """N(s, a, V)."""
        key = tuple(int(v) for v in state)
        seen = self.states[action]
        if key in seen:
            return 0.0
        if not seen:
            return 1.0
        if self._arrays[action] is None:
            self._arrays[action] = np.array(sorted(seen), dtype=float)
        distances = (np.abs(self._arrays[action] - np.asarray(key, float)) * self.scale).sum(1)
        return float(distances.min() / len(self.scale))
