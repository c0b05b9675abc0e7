"""TEXPLORE's factored model (thesis §2.1.2) and the tabular model built from it.

One random forest per state feature predicts that feature's relative change
s'_j − s_j from (s, a); one more predicts the reward. Each forest holds five
C4.5-style trees; each experience goes to each tree with probability 0.55 (to
one random tree if none took it). The tabular model is the forests'
prediction for every (state, action) of the enumerated state space, kept up to
date leaf by leaf; the next-state distribution is the product of the
per-feature distributions (the factored MDP's independence assumption).

The four object cells never change, so their forests would only ever see the
change 0 and predict it with certainty: they are replaced by that prediction,
which is exact, and the enumerated space fixes them at their cells.
"""

from __future__ import annotations

import itertools

import numpy as np

from devrl.gaze.environment import HIGH, LOW, N_ACTIONS, initial_state
from devrl.gaze.trees import SKIP, Tree

#: The features that can change: agent x, y, red held, blue held, gaze x, y.
VARIABLE = (0, 1, 2, 3, 4, 5)
REWARDS = (0.0, 100.0)
TREES, SHARE = 5, 0.55


class StateSpace:
    """Every combination of the variable features (5·5·2·2·5·5 = 2,500 states), the object cells fixed.

    Pairs are numbered ``state * N_ACTIONS + action``."""

    def __init__(self):
        self.sizes = HIGH[list(VARIABLE)] - LOW[list(VARIABLE)] + 1
        self.strides = np.cumprod([1, *self.sizes[::-1][:-1]])[::-1]
        fixed = np.array(initial_state())
        grid = np.array(list(itertools.product(*(range(n) for n in self.sizes))))
        self.states = np.repeat(fixed[None], len(grid), 0)
        self.states[:, list(VARIABLE)] = grid + LOW[list(VARIABLE)]
        self.n = len(self.states)
        actions = np.eye(N_ACTIONS, dtype=np.int64)
        self.pair_inputs = np.concatenate([np.repeat(self.states, N_ACTIONS, 0),
                                           np.tile(actions, (self.n, 1))], 1)
        self.pair_state = np.repeat(np.arange(self.n), N_ACTIONS)
        self.change_maps = [self._change_map(f) for f in VARIABLE]

    def _change_map(self, f: int):
        """Per current value of feature f: the pairs at it and the (changes, next values) 0/1 matrix.

        Outcome k is the change k − span, clipped to the grid."""
        span = int(HIGH[f] - LOW[f])
        current = self.pair_inputs[:, f]
        maps = []
        for value in range(int(LOW[f]), int(HIGH[f]) + 1):
            following = np.clip(value + np.arange(-span, span + 1), LOW[f], HIGH[f]) - LOW[f]
            maps.append((np.flatnonzero(current == value), np.eye(span + 1)[following]))
        return maps

    def index(self, state) -> int:
        values = np.asarray(state)[list(VARIABLE)] - LOW[list(VARIABLE)]
        return int(values @ self.strides)


def model_input(state, action: int) -> np.ndarray:
    """The trees' input: the 14 features, then the action one-hot."""
    return np.concatenate([np.asarray(state, dtype=np.int64), np.eye(N_ACTIONS, dtype=np.int64)[action]])


class Forest:
    """Five trees voting on one target, and the table of their mean distribution.

    ``table`` is their mean distribution for every row of ``table_inputs``, updated as the trees
    learn."""

    def __init__(self, rng, n_outcomes: int, default: int, table_inputs: np.ndarray,
                 trees: int = TREES, share: float = SHARE, skip: float = SKIP):
        self.rng, self.share, self.table_inputs = rng, share, table_inputs
        self.trees = [Tree(rng, n_outcomes, default, skip) for _ in range(trees)]
        self.leaves = [t.leaves_of(table_inputs) for t in self.trees]
        self.table = np.zeros((len(table_inputs), n_outcomes))
        self.table[:, default] = 1.0

    def add(self, x: np.ndarray, label: int) -> np.ndarray:
        """Train the trees that take this experience; the table rows that changed."""
        takes = self.rng.random(len(self.trees)) < self.share
        if not takes.any():
            takes[self.rng.integers(len(self.trees))] = True
        changed = []
        for k in np.flatnonzero(takes):
            tree = self.trees[k]
            leaf = tree.leaf_of(x)
            before, rebuild = tree.distribution(leaf), tree.rebuilds_at(leaf, label)
            old = (self.leaves[k], tree.distributions()) if rebuild else None
            result = tree.add_at(x, label, leaf, rebuild)
            if result == "rebuilt":
                self.leaves[k] = tree.leaves_of(self.table_inputs)
                assert old is not None, "a rebuild keeps the leaves it moves from"
                rows, delta = _moved(*old, self.leaves[k], tree.distributions())
                self.table[rows] += delta / len(self.trees)
                changed.append(rows)
            elif not np.array_equal(after := tree.distribution(result), before):
                rows = np.flatnonzero(self.leaves[k] == result)
                self.table[rows] += (after - before) / len(self.trees)
                changed.append(rows)
        return np.unique(np.concatenate(changed)) if changed else np.zeros(0, dtype=np.int64)


def _moved(old_leaves, old_table, new_leaves, new_table):
    """The table rows whose distribution a tree's rebuild changed, and by how much (new − old).

    They come from the rows' leaves before and after and the leaves' distributions: each
    pair of (old leaf, new leaf) is computed once, the rows taking their pair's change (the
    same numbers as row by row)."""
    pair = old_leaves * len(new_table) + new_leaves
    present = np.flatnonzero(np.bincount(pair, minlength=len(old_table) * len(new_table)))
    change = new_table[present % len(new_table)] - old_table[present // len(new_table)]
    moving = change.any(1)
    index = np.full(len(old_table) * len(new_table), -1)
    index[present[moving]] = np.arange(int(moving.sum()))
    rows = np.flatnonzero(index[pair] >= 0)
    return rows, change[moving][index[pair[rows]]]


class FactoredModel:
    """The learnt model of one trial over a :class:`StateSpace`.

    ``marginals[f]`` (pairs, values of feature f) is the predicted distribution
    of the next value of variable feature f (changes clipped to the grid);
    ``reward`` (pairs,) the predicted expected reward, 0 when ``learn_reward``
    is off (the reward-free runs of §2.4).
    """

    def __init__(self, space: StateSpace, rng: np.random.Generator, learn_reward: bool = True,
                 trees: int = TREES, share: float = SHARE, skip: float = SKIP):
        self.space, self.learn_reward = space, learn_reward
        inputs = space.pair_inputs
        self.forests = [Forest(rng, 2 * int(HIGH[f] - LOW[f]) + 1, int(HIGH[f] - LOW[f]), inputs,
                               trees, share, skip) for f in VARIABLE]
        self.reward_forest = (Forest(rng, len(REWARDS), 0, inputs, trees, share, skip)
                              if learn_reward else None)
        self.marginals = [self._marginal(i) for i in range(len(VARIABLE))]
        self.reward = np.zeros(len(inputs))
        self.changed = np.ones(len(inputs), dtype=bool)

    def _marginal(self, i: int, rows=None) -> np.ndarray:
        """Feature i's next-value distribution for ``rows`` (all pairs by default)."""
        table = self.forests[i].table
        if rows is None:
            marginal = np.empty((len(table), int(self.space.sizes[i])))
            for group, to_value in self.space.change_maps[i]:
                marginal[group] = table[group] @ to_value
            return marginal
        marginal = self.marginals[i]
        current = self.space.pair_inputs[rows, VARIABLE[i]] - LOW[VARIABLE[i]]
        for value, (_, to_value) in enumerate(self.space.change_maps[i]):
            group = rows[current == value]
            marginal[group] = table[group] @ to_value
        return marginal

    def add(self, state, action: int, next_state, reward: float) -> None:
        """Learn one real transition."""
        x = model_input(state, action)
        for i, f in enumerate(VARIABLE):
            change = int(next_state[f] - state[f] + HIGH[f] - LOW[f])
            rows = self.forests[i].add(x, change)
            if len(rows):
                self.marginals[i] = self._marginal(i, rows)
                self.changed[rows] = True
        if self.reward_forest is not None and len(self.reward_forest.add(x, REWARDS.index(reward))):
            self.reward = self.reward_forest.table @ np.array(REWARDS)

    def take_changed(self) -> np.ndarray:
        """The pairs whose next-state distribution changed since the last call."""
        rows = np.flatnonzero(self.changed)
        self.changed[:] = False
        return rows
