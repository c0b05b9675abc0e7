import itertools

import numpy as np
import pytest
from reference import gain_ratio

from devrl.gaze.trees import EQ, LE, Tree, best_split, entropy, split_ratios


def test_reference_gain_ratio_on_a_toy_table_by_hand():
    labels = np.array(["a", "a", "b", "b"])
    # A perfect split: gain 1 bit, split info 1 bit.
    assert gain_ratio(labels, [True, True, False, False]) == pytest.approx(1.0)
    # Left (a, a, b) right (b): gain = 1 - 3/4 H(2/3, 1/3); split info = H(3/4, 1/4).
    h = lambda *p: -sum(q * np.log2(q) for q in p)  # noqa: E731
    expected = (1 - 0.75 * h(2 / 3, 1 / 3)) / h(0.75, 0.25)
    assert gain_ratio(labels, [True, True, True, False]) == pytest.approx(expected)
    assert gain_ratio(labels, [True] * 4) == 0.0
    assert entropy(["x", "y", "y", "y"]) == pytest.approx(h(0.25, 0.75))


def test_all_candidate_ratios_match_the_reference_gain_ratio():
    rng = np.random.default_rng(3)
    inputs = rng.integers(0, 4, size=(40, 3))
    labels = (inputs[:, 0] == 2).astype(int) + (inputs[:, 1] <= 1)
    ratio, present = split_ratios(inputs, labels, 3)
    for feature, value, kind in itertools.product(range(3), range(4), (LE, EQ)):
        column = inputs[:, feature]
        left = column <= value if kind == LE else column == value
        assert present[feature, value, kind] == (value in column)
        assert ratio[feature, value, kind] == pytest.approx(gain_ratio(labels, left), abs=1e-12)


def test_best_split_finds_the_equality_split():
    inputs = np.array([[0, 1], [1, 1], [2, 0], [3, 1]])
    labels = np.array([0, 0, 1, 0])  # outcome 1 exactly when x1 == 0 (or x0 == 2)
    feature, value, kind = best_split(inputs, labels, 2, np.random.default_rng(0), skip=0.0)
    column = inputs[:, feature]
    left = column <= value if kind == LE else column == value
    assert left.tolist() in ([False, False, True, False], [True, True, False, True])


def test_every_candidate_skipped_gives_no_split():
    inputs, labels = np.array([[0], [1]]), np.array([0, 1])
    assert best_split(inputs, labels, 2, np.random.default_rng(0), skip=1.0) is None


def test_tree_predicts_a_deterministic_transition_after_seeing_it():
    inputs = np.array([[0, 0], [0, 1], [1, 0], [1, 1]])
    labels = [1, 2, 1, 0]  # the change of a feature (index 1 = no change) per (state, action)
    tree = Tree(np.random.default_rng(1), 3, default=1, skip=0.0).fit(inputs, labels)
    for x, y in zip(inputs, labels):
        np.testing.assert_array_equal(tree.predict(x), np.eye(3)[y])
    np.testing.assert_array_equal(tree.leaves_of(inputs), [tree.leaf_of(x) for x in inputs])


def test_tree_leaf_returns_a_distribution_when_outcomes_are_mixed():
    tree = Tree(np.random.default_rng(0), 2, default=0).fit([[0], [0], [0], [0]], [1, 1, 1, 0])
    np.testing.assert_allclose(tree.predict([0]), [0.25, 0.75])


def test_build_on_error_rebuilds_only_below_075():
    tree = Tree(np.random.default_rng(0), 2, default=0, skip=0.0)
    np.testing.assert_array_equal(tree.predict([0]), [1, 0])  # empty: the default, surely
    assert tree.add([0], 1) == "rebuilt"
    for _ in range(3):
        assert tree.add([0], 1) == 0  # predicted with probability 1: counts only
    # p(0) = 0 < 0.75 at the single leaf: rebuilt; x = 1 now splits from x = 0.
    assert tree.add([1], 0) == "rebuilt"
    np.testing.assert_array_equal(tree.predict([1]), [1, 0])
    np.testing.assert_array_equal(tree.predict([0]), [0, 1])
    leaf = tree.leaf_of(np.array([0]))
    tree.add([0], 1)
    np.testing.assert_array_equal(tree.counts[leaf], [0, 5])


def test_every_leafs_distribution_in_one_pass_is_each_leafs_own():
    """Three leaves (x ≤ 0, x = 1, x = 2 after growing on 0, 0, 0, 1 and 2), then an
    empty tree's single leaf: its default outcome, surely."""
    tree = Tree(np.random.default_rng(0), 3, default=2, skip=0.0).fit(
        [[0], [0], [0], [1], [2]], [0, 0, 1, 2, 1])
    table = tree.distributions()
    assert table.shape == (len(tree.counts), 3) and len(tree.counts) > 1
    for leaf, row in enumerate(table):
        np.testing.assert_array_equal(row, tree.distribution(leaf))
    np.testing.assert_array_equal(table[tree.leaf_of(np.array([0]))], [2 / 3, 1 / 3, 0])
    empty = Tree(np.random.default_rng(0), 3, default=2)
    np.testing.assert_array_equal(empty.distributions(), [[0, 0, 1]])
