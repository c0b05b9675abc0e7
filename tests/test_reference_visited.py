"""The reference oracle of the novelty bonus, :class:`reference.Visited` (the plain
visited-set formula that ``test_gaze_agent.py`` checks the batched table against),
on hand-worked cases."""

import pytest
from reference import Visited


@pytest.fixture
def visited():
    v = Visited(low=[0, 0, 0], high=[4, 4, 0], n_actions=2)  # last feature: zero range
    v.add((1, 1, 0), 0)
    v.add((4, 0, 0), 0)
    return v


def test_reference_visited_a_visited_pair_is_not_novel(visited):
    assert visited.novelty((1, 1, 0), 0) == 0.0


def test_reference_visited_no_visited_pair_with_that_action_is_fully_novel(visited):
    assert visited.novelty((1, 1, 0), 1) == 1.0


def test_reference_visited_one_feature_difference(visited):
    # nearest with action 0 is (1, 1, 0): |2 - 1| / 4 = 0.25 on x; 3 features
    assert visited.novelty((2, 1, 0), 0) == pytest.approx(0.25 / 3)


def test_reference_visited_nearest_state_counts_and_zero_range_features_are_skipped(visited):
    # to (4, 0, 0): 0 + 1/4 ; to (1, 1, 0): 3/4 + 0 -> min 0.25, over 3 features
    assert visited.novelty((4, 1, 0), 0) == pytest.approx(0.25 / 3)
    # differing only in a zero-range feature: distance 0, though the pair was not visited
    assert visited.novelty((4, 0, 7), 0) == 0.0


def test_reference_visited_adding_updates_the_nearest(visited):
    visited.add((2, 1, 0), 0)
    assert visited.novelty((2, 1, 0), 0) == 0.0
    assert visited.novelty((3, 1, 0), 0) == pytest.approx(0.25 / 3)
