"""C4.5-style decision trees of TEXPLORE's factored model (Hester & Stone 2013).

Each tree maps (state features, one-hot action) to a distribution over one
feature's relative change (an outcome index). Candidate splits are ``x_j <= v``
and ``x_j == v`` for every feature j and every value v it takes, chosen by gain
ratio (at least 1e-4); with probability 0.2 each candidate is skipped, which
makes the five trees of a forest differ. Leaves keep outcome counts. A new
experience only updates its leaf's counts, unless the leaf gave its outcome a
probability below 0.75: then the tree is rebuilt from all its experiences
("build on error").
"""

from __future__ import annotations

import numpy as np

MIN_GAIN_RATIO = 1e-4
SKIP = 0.2
REBUILD_BELOW = 0.75
LE, EQ = 0, 1


def entropy(labels) -> float:
    """Shannon entropy (bits) of the empirical distribution of ``labels``."""
    _, counts = np.unique(np.asarray(labels), return_counts=True, axis=0)
    p = counts / counts.sum()
    return float(-(p * np.log2(p)).sum())


def _entropy_of_counts(counts: np.ndarray) -> np.ndarray:
    """Entropy (bits) of the outcome counts along the last axis (0 for no examples)."""
    total = counts.sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        plogp = np.where(counts > 0, counts * np.log2(np.where(counts > 0, counts, 1)), 0.0).sum(-1)
        return np.where(total > 0, np.log2(np.where(total > 0, total, 1)) - plogp / total, 0.0)


def split_ratios(inputs: np.ndarray, labels: np.ndarray, n_outcomes: int):
    """Gain ratios of every candidate split at once, and which candidates exist.

    Both are arrays (features, values, 2) for the kinds (≤, ==); a candidate exists where
    its value is present."""
    n, features = inputs.shape
    n_values = int(inputs.max()) + 1
    index = (np.arange(features) * n_values + inputs) * n_outcomes + labels[:, None]
    counts = np.bincount(index.ravel(), minlength=features * n_values * n_outcomes)
    counts = counts.reshape(features, n_values, n_outcomes).astype(float)
    left = np.stack([counts.cumsum(1), counts], 2)  # (F, V, kind, outcomes)
    right = counts.sum(1)[:, None, None] - left
    n_left = left.sum(-1)
    w = n_left / n
    gain = (_entropy_of_counts(counts[0].sum(0)) - w * _entropy_of_counts(left)
            - (1 - w) * _entropy_of_counts(right))
    with np.errstate(divide="ignore", invalid="ignore"):
        split_info = -(np.where(w > 0, w * np.log2(np.where(w > 0, w, 1)), 0)
                       + np.where(w < 1, (1 - w) * np.log2(np.where(w < 1, 1 - w, 1)), 0))
        ratio = np.where((n_left > 0) & (n_left < n), gain / split_info, 0.0)
    present = counts.sum(-1) > 0
    return ratio, np.repeat(present[..., None], 2, 2)


def best_split(inputs: np.ndarray, labels: np.ndarray, n_outcomes: int,
               rng: np.random.Generator, skip: float = SKIP):
    """(feature, value, kind) of the highest gain ratio (≥ 1e-4) among the candidates not skipped, or None.

    One uniform is drawn per candidate, in the order feature, value, kind."""
    ratio, present = split_ratios(inputs, labels, n_outcomes)
    kept = present.copy()
    kept[present] = rng.random(int(present.sum())) >= skip
    ratio = np.where(kept, ratio, 0.0)
    best = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if not ratio[best] >= MIN_GAIN_RATIO:
        return None
    feature, value, kind = (int(i) for i in best)
    return feature, value, kind


class Tree:
    """A C4.5-style classification tree over integer inputs and outcome indices.

    Nodes live in flat lists: ``feature``/``value``/``kind`` and children for
    splits, ``leaf`` (index into ``counts``) for leaves. An empty tree predicts
    ``default`` with certainty.
    """

    def __init__(self, rng: np.random.Generator, n_outcomes: int, default: int, skip: float = SKIP):
        self.rng, self.n_outcomes, self.default, self.skip = rng, n_outcomes, default, skip
        self.inputs: list[np.ndarray] = []
        self.labels: list[int] = []
        self._build()

    def _build(self) -> None:
        self.feature: list[int] = []
        self.value: list[float] = []
        self.kind: list[int] = []
        self.left: list[int] = []
        self.right: list[int] = []
        self.leaf: list[int] = []
        self.counts: list[np.ndarray] = []
        if self.labels:
            self._grow(np.array(self.inputs), np.array(self.labels))
        else:
            self._set_leaf(self._new_node(), np.zeros(self.n_outcomes))

    def _new_node(self) -> int:
        for column in (self.feature, self.value, self.kind, self.left, self.right, self.leaf):
            column.append(-1)
        return len(self.leaf) - 1

    def _set_leaf(self, node: int, counts: np.ndarray) -> None:
        self.leaf[node] = len(self.counts)
        self.counts.append(counts.astype(float))

    def _grow(self, inputs: np.ndarray, labels: np.ndarray) -> int:
        node = self._new_node()
        counts = np.bincount(labels, minlength=self.n_outcomes)
        split = None
        if (counts > 0).sum() > 1:
            split = best_split(inputs, labels, self.n_outcomes, self.rng, self.skip)
        if split is None:
            self._set_leaf(node, counts)
            return node
        feature, value, kind = split
        self.feature[node], self.value[node], self.kind[node] = feature, value, kind
        goes = inputs[:, feature] <= value if kind == LE else inputs[:, feature] == value
        self.left[node] = self._grow(inputs[goes], labels[goes])
        self.right[node] = self._grow(inputs[~goes], labels[~goes])
        return node

    def leaf_of(self, x) -> int:
        """Index (into ``counts``) of the leaf that input ``x`` reaches."""
        node = 0
        while self.leaf[node] < 0:
            column, value = x[self.feature[node]], self.value[node]
            goes = column <= value if self.kind[node] == LE else column == value
            node = self.left[node] if goes else self.right[node]
        return self.leaf[node]

    def leaves_of(self, inputs: np.ndarray) -> np.ndarray:
        """Leaf index of every row of ``inputs``.

        The rows are split node by node, each node's test one array operation over the
        rows that reach it (a tree has tens of nodes, a table tens of thousands of rows)."""
        columns = np.asarray(inputs).T
        leaves = np.empty(columns.shape[1], dtype=np.int64)
        reaching = [(0, np.arange(columns.shape[1]))]
        while reaching:
            node, rows = reaching.pop()
            if self.leaf[node] >= 0:
                leaves[rows] = self.leaf[node]
                continue
            column, value = columns[self.feature[node]][rows], self.value[node]
            goes = column <= value if self.kind[node] == LE else column == value
            reaching += [(self.right[node], rows[~goes]), (self.left[node], rows[goes])]
        return leaves

    def distribution(self, leaf: int) -> np.ndarray:
        counts = self.counts[leaf]
        total = counts.sum()
        if total == 0:
            return np.eye(self.n_outcomes)[self.default]
        return counts / total

    def distributions(self) -> np.ndarray:
        """Every leaf's :meth:`distribution`, one row each, in one pass.

        The counts are whole numbers, so their totals do not depend on the order of the sum."""
        counts = np.array(self.counts)
        totals = counts.sum(1)
        empty = totals == 0
        table = counts / np.where(empty, 1.0, totals)[:, None]
        table[empty] = np.eye(self.n_outcomes)[self.default]
        return table

    def predict(self, x) -> np.ndarray:
        """The outcome distribution of the leaf ``x`` reaches."""
        return self.distribution(self.leaf_of(np.asarray(x)))

    def rebuilds_at(self, leaf: int, label: int) -> bool:
        """Whether learning an experience that reaches ``leaf`` with ``label`` rebuilds the tree.

        It does when the leaf is empty or gives ``label`` a probability below 0.75."""
        counts = self.counts[leaf]
        total = counts.sum()
        return total == 0 or counts[label] / total < REBUILD_BELOW

    def add(self, x, label: int):
        """Learn one experience and return "rebuilt", or the leaf whose counts changed.

        The leaf's distribution may be unchanged."""
        x = np.asarray(x)
        leaf = self.leaf_of(x)
        return self.add_at(x, label, leaf, self.rebuilds_at(leaf, label))

    def add_at(self, x: np.ndarray, label: int, leaf: int, rebuild: bool):
        """:meth:`add`, with the leaf ``x`` reaches and whether it rebuilds known."""
        self.inputs.append(x)
        self.labels.append(int(label))
        if rebuild:
            self._build()
            return "rebuilt"
        self.counts[leaf][label] += 1
        return leaf

    def fit(self, inputs, labels) -> Tree:
        """Build from a whole table of experiences."""
        self.inputs, self.labels = list(np.asarray(inputs)), [int(y) for y in labels]
        self._build()
        return self
