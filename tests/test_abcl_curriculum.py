import numpy as np

from devrl.abcl.curriculum import (
    CP_BEFORE_HISTORY,
    active_probabilities,
    competence_progress,
    strategy_probabilities,
)


def test_cp_before_two_n_tests_is_uniform():
    history = np.ones((5, 4))
    np.testing.assert_array_equal(competence_progress(history, n=3), [CP_BEFORE_HISTORY] * 4)


def test_cp_normal_case_by_hand():
    # ε columns; previous 3 tests then last 3 tests
    history = np.array([[0.0, 0.5, 1.0, 0.2],
                        [0.0, 0.5, 1.0, 0.2],
                        [0.0, 0.5, 1.0, 0.2],
                        [0.3, 0.5, 0.4, 0.2],
                        [0.3, 0.5, 0.4, 0.2],
                        [0.6, 0.5, 0.4, 0.2]])
    # |1.2 - 0| / 6 = 0.2; 0; |1.2 - 3| / 6 = 0.3; 0
    np.testing.assert_allclose(competence_progress(history, n=3), [0.2, 0.0, 0.3, 0.0])
    longer = np.vstack([np.full((4, 4), 0.9), history])  # only the last 2N tests count
    np.testing.assert_allclose(competence_progress(longer, n=3), [0.2, 0.0, 0.3, 0.0])


def test_active_probabilities_by_hand():
    p = active_probabilities(np.array([0.2, 0.0, 0.3, 0.0]), beta=4)
    np.testing.assert_allclose(p, [0.0016 / 0.0097, 0, 0.0081 / 0.0097, 0])
    np.testing.assert_allclose(active_probabilities(np.full(4, 0.001)), [0.25] * 4)


def test_all_zero_cp_falls_back_to_the_most_precise_epsilon():
    np.testing.assert_array_equal(active_probabilities(np.zeros(4)), [1, 0, 0, 0])
    np.testing.assert_allclose(active_probabilities(np.zeros(4), mixing=0.4), [0.7, 0.1, 0.1, 0.1])


def test_strategies():
    cp = np.array([0.2, 0.0, 0.3, 0.0])
    np.testing.assert_array_equal(strategy_probabilities("baseline", cp, 4, 4, 0), [1, 0, 0, 0])
    np.testing.assert_array_equal(strategy_probabilities("random", cp, 4, 4, 0), [0.25] * 4)
    np.testing.assert_allclose(strategy_probabilities("active", cp, 4, 4, 0),
                               active_probabilities(cp))
