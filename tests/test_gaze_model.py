import numpy as np
import pytest

from devrl.gaze.environment import LOOK_RED_BOX, NORTH, PUT, RED_BOX, SIZE, initial_state, step
from devrl.gaze.model import VARIABLE, FactoredModel, Forest, StateSpace, model_input


@pytest.fixture(scope="module")
def space():
    return StateSpace()


def test_state_space_enumerates_every_variable_combination(space):
    assert space.n == SIZE * SIZE * 2 * 2 * SIZE * SIZE
    for i in (0, 1, 777, space.n - 1):
        assert space.index(space.states[i]) == i
    assert space.index(initial_state()) == space.index(np.array(initial_state()))
    np.testing.assert_array_equal(space.pair_inputs[3 * 10 + 4, :14], space.states[3])
    assert space.pair_inputs[3 * 10 + 4, 14 + 4] == 1


def test_model_predicts_a_deterministic_transition_after_seeing_it(space):
    model = FactoredModel(space, np.random.default_rng(0))
    state = initial_state()
    looked, _ = step(state, LOOK_RED_BOX)
    for _ in range(12):  # enough that every tree has taken it (each misses it w.p. 0.45^12)
        model.add(state, LOOK_RED_BOX, looked, 0.0)
    assert all(t.labels for t in model.forests[0].trees)
    pair = space.index(state) * 10 + LOOK_RED_BOX
    for i, f in enumerate(VARIABLE):
        expected = np.zeros(int(space.sizes[i]))
        expected[looked[f]] = 1.0
        np.testing.assert_allclose(model.marginals[i][pair], expected, atol=1e-12)
    assert tuple(looked[4:6]) == RED_BOX and model.reward[pair] == 0.0


def test_incremental_tables_equal_the_trees_predictions(space):
    rng = np.random.default_rng(1)
    model = FactoredModel(space, rng)
    state = initial_state()
    for _ in range(150):
        action = int(rng.integers(10))
        following, placement = step(state, action)
        model.add(state, action, following, 100.0 if placement else 0.0)
        state = following
    rows = rng.integers(0, len(space.pair_inputs), 40)
    for forest in [*model.forests, model.reward_forest]:
        for row in rows:
            expected = np.mean([t.predict(space.pair_inputs[row]) for t in forest.trees], 0)
            np.testing.assert_allclose(forest.table[row], expected, atol=1e-12)
    for i, f in enumerate(VARIABLE):  # next values: the changes, clipped to the grid
        span = int(space.sizes[i]) - 1
        for row in rows:
            current = space.pair_inputs[row, f]
            expected = np.zeros(span + 1)
            for k, p in enumerate(model.forests[i].table[row]):
                expected[np.clip(current + k - span, 0, span)] += p
            np.testing.assert_allclose(model.marginals[i][row], expected, atol=1e-12)


def test_each_experience_reaches_about_55_percent_of_the_trees():
    rng = np.random.default_rng(2)
    forest = Forest(rng, 3, 1, np.zeros((1, 2), dtype=np.int64))
    for k in range(400):
        forest.add(np.array([k % 2, 0]), 1)
    seen = np.array([len(t.labels) for t in forest.trees])
    assert ((seen > 0.45 * 400) & (seen < 0.65 * 400)).all()


def test_reward_free_model_predicts_no_reward(space):
    model = FactoredModel(space, np.random.default_rng(0), learn_reward=False)
    state = (0, 4, 1, 0, 0, 4, *initial_state()[6:])  # on the red box, holding red, looking at it
    following, placement = step(state, PUT)
    assert placement is not None
    model.add(state, PUT, following, 100.0)
    assert model.reward_forest is None and not model.reward.any()


def test_model_input_is_features_then_one_hot_action():
    x = model_input(initial_state(), NORTH)
    assert len(x) == 24 and x[14 + NORTH] == 1 and x[14:].sum() == 1


def test_a_rebuilds_moved_rows_are_those_whose_leaf_distribution_changed():
    """Rows 0, 1, 2 went from leaves 0, 0, 1 to leaves 1, 0, 0: row 0 from (1, 0)
    to (½, ½), row 1 stays at (1, 0), row 2 from (0, 1) to (1, 0)."""
    from devrl.gaze.model import _moved

    rows, change = _moved(np.array([0, 0, 1]), np.array([[1.0, 0.0], [0.0, 1.0]]),
                          np.array([1, 0, 0]), np.array([[1.0, 0.0], [0.5, 0.5]]))
    np.testing.assert_array_equal(rows, [0, 2])
    np.testing.assert_array_equal(change, [[-0.5, 0.5], [1.0, -1.0]])
