import numpy as np
import pytest

from devrl.gaze.trees import Tree, best_split, entropy, gain_ratio


def test_gain_ratio_on_a_toy_table_by_hand():
    labels = np.array(["a", "a", "b", "b"])
    # A perfect split: gain 1 bit, split info 1 bit.
    assert gain_ratio(labels, [True, True, False, False]) == pytest.approx(1.0)
    # Left (a, a, b) right (b): gain = 1 - 3/4 H(2/3, 1/3); split info = H(3/4, 1/4).
    h = lambda *p: -sum(q * np.log2(q) for q in p)  # noqa: E731
    expected = (1 - 0.75 * h(2 / 3, 1 / 3)) / h(0.75, 0.25)
    assert gain_ratio(labels, [True, True, True, False]) == pytest.approx(expected)
    assert gain_ratio(labels, [True] * 4) == 0.0
    assert entropy(["x", "y", "y", "y"]) == pytest.approx(h(0.25, 0.75))


def test_best_split_finds_the_equality_split():
    inputs = np.array([[0, 1], [1, 1], [2, 0], [3, 1]])
    labels = ["no", "no", "yes", "no"]  # outcome "yes" exactly when x1 == 0 (or x0 == 2)
    split = best_split(inputs, labels, np.random.default_rng(0), skip=0.0)
    assert split.goes_left(inputs).tolist() in ([False, False, True, False],
                                                [True, True, False, True])


def test_tree_predicts_a_deterministic_transition_after_seeing_it():
    inputs = np.array([[0, 0], [0, 1], [1, 0], [1, 1]])
    labels = [0, 1, 0, -1]  # the change of a feature under each (state, action)
    tree = Tree(np.random.default_rng(1), skip=0.0).fit(inputs, labels)
    for x, y in zip(inputs, labels):
        assert tree.predict(x) == {y: 1.0}


def test_tree_leaf_returns_a_distribution_when_outcomes_are_mixed():
    tree = Tree(np.random.default_rng(0)).fit([[0], [0], [0], [0]], [1, 1, 1, 0])
    assert tree.predict([0]) == {1: 0.75, 0: 0.25}
