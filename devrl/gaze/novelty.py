"""The novelty bonus N(s, a, V) of eq. 2.8, as TEXPLORE-VANIR's code computes it.

N = 0 if (s, a) was visited; N = 1 if no visited pair has action a; otherwise the
distance from s to the nearest state visited with action a, summed over
features each scaled by its range, divided by the number of features.
"""

from __future__ import annotations

import numpy as np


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
