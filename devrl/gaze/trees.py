"""C4.5-style decision trees of TEXPLORE's factored model (Hester & Stone 2013).

Each tree maps (state features, one-hot action) to a distribution over one
feature's relative change. Candidate splits are ``x_j <= v`` and ``x_j == v``
for every feature j and every value v it takes, chosen by gain ratio (at least
1e-4); with probability 0.2 each candidate is skipped, which makes the five
trees of a forest differ.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

MIN_GAIN_RATIO = 1e-4
SKIP = 0.2


def entropy(labels) -> float:
    """Shannon entropy (bits) of the empirical distribution of ``labels``."""
    _, counts = np.unique(np.asarray(labels), return_counts=True, axis=0)
    p = counts / counts.sum()
    return float(-(p * np.log2(p)).sum())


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


@dataclass(frozen=True)
class Split:
    feature: int
    value: float
    kind: str  # "<=" or "=="

    def goes_left(self, x: np.ndarray) -> np.ndarray:
        column = x[..., self.feature]
        return column <= self.value if self.kind == "<=" else column == self.value


def best_split(inputs: np.ndarray, labels, rng: np.random.Generator, skip: float = SKIP):
    """The candidate split of highest gain ratio (≥ 1e-4), or None."""
    best, best_ratio = None, MIN_GAIN_RATIO
    for feature in range(inputs.shape[1]):
        for value in np.unique(inputs[:, feature]):
            for kind in ("<=", "=="):
                if rng.random() < skip:
                    continue
                split = Split(feature, float(value), kind)
                ratio = gain_ratio(labels, split.goes_left(inputs))
                if ratio >= best_ratio and ratio > 0:
                    best, best_ratio = split, ratio
    return best


class Tree:
    """A C4.5-style classification tree whose leaves return outcome distributions."""

    def __init__(self, rng: np.random.Generator, skip: float = SKIP):
        self.rng, self.skip = rng, skip
        self.root = None

    def fit(self, inputs, labels) -> Tree:
        self.root = self._grow(np.asarray(inputs, float), list(labels))
        return self

    def _grow(self, inputs, labels):
        split = None if len(set(labels)) <= 1 else best_split(inputs, labels, self.rng, self.skip)
        if split is None:
            counts = Counter(labels)
            return {label: count / len(labels) for label, count in counts.items()}
        left = split.goes_left(inputs)
        labels = np.array(labels, dtype=object)
        return (split, self._grow(inputs[left], list(labels[left])),
                self._grow(inputs[~left], list(labels[~left])))

    def predict(self, x) -> dict:
        """The leaf's distribution over outcomes for input ``x``."""
        node, x = self.root, np.asarray(x, float)
        while isinstance(node, tuple):
            split, left, right = node
            node = left if split.goes_left(x) else right
        return node
