import numpy as np
import pytest

from devrl.gaze.planning import value_iteration


def test_value_iteration_on_a_two_state_mdp_against_its_analytic_values():
    # State 0: action 0 stays (reward 0), action 1 goes to state 1 (reward 1).
    # State 1: both actions stay with reward 2.
    transitions = np.zeros((2, 2, 2))
    transitions[0, 0, 0] = transitions[0, 1, 1] = 1.0
    transitions[1, :, 1] = 1.0
    rewards = np.array([[0.0, 1.0], [2.0, 2.0]])
    q = value_iteration(transitions, rewards, gamma=0.9)
    v1 = 2 / (1 - 0.9)  # 20
    np.testing.assert_allclose(q[1], [v1, v1], atol=1e-6)
    np.testing.assert_allclose(q[0], [0.9 * (1 + 0.9 * v1), 1 + 0.9 * v1], atol=1e-6)


def test_value_iteration_with_a_stochastic_transition():
    # One state, one action: reward 1, back with probability 0.5, else absorbed (value 0).
    transitions = np.zeros((2, 1, 2))
    transitions[0, 0] = [0.5, 0.5]
    rewards = np.array([[1.0], [0.0]])
    q = value_iteration(transitions, rewards, gamma=0.9)
    assert q[0, 0] == pytest.approx(1 / (1 - 0.45), abs=1e-6)
