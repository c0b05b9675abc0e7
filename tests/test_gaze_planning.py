import numpy as np
import pytest
from reference import value_iteration


def test_reference_value_iteration_on_a_two_state_mdp_against_its_analytic_values():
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


def test_reference_value_iteration_with_a_stochastic_transition():
    # One state, one action: reward 1, back with probability 0.5, else absorbed (value 0).
    transitions = np.zeros((2, 1, 2))
    transitions[0, 0] = [0.5, 0.5]
    rewards = np.array([[1.0], [0.0]])
    q = value_iteration(transitions, rewards, gamma=0.9)
    assert q[0, 0] == pytest.approx(1 / (1 - 0.45), abs=1e-6)


from devrl.gaze.environment import LOOK_RED_BOX, N_ACTIONS, RED_BOX, initial_state, step  # noqa: E402
from devrl.gaze.model import VARIABLE, StateSpace  # noqa: E402
from devrl.gaze.planning import TERMS, UCT, Transitions, ValueIteration, first_occurrences, transition_entries  # noqa: E402


def test_transition_entries_are_the_product_of_the_feature_distributions():
    certain = [np.array([[0.0, 1.0]]), np.array([[1.0, 0.0, 0.0]])]
    mixed = [np.array([[0.25, 0.75]]), np.array([[0.0, 0.5, 0.5]])]
    strides = [3, 1]
    rows, index, prob = transition_entries([np.concatenate(p) for p in zip(certain, mixed)], strides)
    entries = sorted(zip(rows.tolist(), index.tolist(), prob.tolist()))
    assert entries == [(0, 3, 1.0), (1, 1, 0.125), (1, 2, 0.125), (1, 4, 0.375), (1, 5, 0.375)]


class TableRewards:
    """Rewards from a (trials, pairs, terms) table, in the planners' interface."""

    def __init__(self, table):
        self.table = table

    def of(self, t, pairs):
        return self.table[t, pairs]

    def at(self, pairs):
        return self.table[np.arange(len(pairs)), pairs]


class TrueModel:
    """The environment's own deterministic dynamics as marginals over the space."""

    def __init__(self, space):
        following = np.array([step(tuple(space.states[s]), a)[0]
                              for s, a in zip(space.pair_state, np.tile(range(N_ACTIONS), space.n))])
        self.marginals = [np.eye(int(n))[following[:, f]] for n, f in zip(space.sizes, VARIABLE)]
        self._changed = True

    def take_changed(self):
        rows = np.arange(len(self.marginals[0])) if self._changed else np.zeros(0, dtype=np.int64)
        self._changed = False
        return rows


@pytest.fixture(scope="module")
def true_world():
    space = StateSpace()
    model = TrueModel(space)
    rewards = np.zeros((1, space.n * N_ACTIONS, len(TERMS)))
    looking = (space.states[space.pair_state][:, 4:6] == RED_BOX).all(1)
    rewards[0, :, 2] = looking  # the gaze term: J = 1 when looking at the red box
    rewards[0, :, 1] = 0.1 * (np.arange(space.n * N_ACTIONS) % N_ACTIONS == 0)  # some NORTH bonus
    return space, model, TableRewards(rewards)


def test_value_iteration_planner_solves_the_true_model(true_world):
    space, model, rewards = true_world
    planner = ValueIteration(1, space, gamma=0.9, tolerance=1e-10, sweeps=1000)
    q = planner.plan([model], rewards, [space.index(initial_state())])[0]
    np.testing.assert_allclose(planner.q[0].sum(-1), planner.total[0])  # the terms sum to Q
    reach, _, _ = planner.transitions[0].reachable(space.index(initial_state()))
    # True dynamics: 25 cells × 4 objects looked at × 3 hands, plus the start (nothing moves
    # while the agent looks at its own cell, and no action brings the gaze back there).
    assert len(reach) == 25 * 4 * 3 + 1
    # Looking at the red box earns 1 from the next state on, for ever:
    # Q = 0.9 / (1 - 0.9) + NORTH's 0.1 first.
    assert q[LOOK_RED_BOX].sum() == pytest.approx(0.9 * (1 + 0.1) / (1 - 0.9), rel=1e-6)
    assert q.sum(-1).argmax() == LOOK_RED_BOX


def test_uct_approaches_value_iteration_as_rollouts_grow(true_world):
    space, model, rewards = true_world
    start = [space.index(initial_state())]
    exact = ValueIteration(1, space, gamma=0.9, tolerance=1e-10, sweeps=1000).plan(
        [model], rewards, start)[0].sum(-1)
    errors = []
    for rollouts in (5, 1000):
        uct = UCT(1, space, [np.random.default_rng(0)], rollouts=rollouts, depth=30, gamma=0.9,
                  lam=0.1, reward_range=1.0)
        estimate = uct.plan([model], rewards, start)[0].sum(-1)
        errors.append(abs(estimate.max() - exact.max()))
    assert errors[1] < errors[0] and errors[1] < 0.1 * exact.max()


def test_transitions_rebuilt_row_by_row_equal_a_full_build(true_world):
    space, model, _ = true_world
    transitions = Transitions(space)
    transitions.update(model)
    changed = np.array([5, 17, 2000])
    model.marginals[0][changed] = 0.5 / model.marginals[0].shape[1] + 0.5 * model.marginals[0][changed]
    model.take_changed = lambda: changed
    incremental = transitions.update(model).toarray()
    full = transition_entries(model.marginals, space.strides)
    expected = np.zeros_like(incremental)
    np.add.at(expected, (full[0], full[1]), full[2])
    np.testing.assert_allclose(incremental, expected)


def test_transition_entries_keep_the_most_likely_successors_renormalised():
    marginals = [np.array([[0.1, 0.2, 0.7]]), np.array([[0.5, 0.5]])]
    rows, index, prob = transition_entries(marginals, [2, 1], limit=2)
    assert sorted(index.tolist()) == [4, 5]  # value 2 of the first feature, either of the second
    np.testing.assert_allclose(prob, [0.5, 0.5])


def test_first_occurrences_mark_each_states_outermost_visit_on_the_path():
    path = np.array([[4, 7, 4, 4, 9], [1, 2, 3, 2, 1]])
    np.testing.assert_array_equal(first_occurrences(path), [[1, 1, 0, 0, 1], [1, 1, 1, 0, 0]])


class _Rewards:
    """One reward term, 1 at every pair."""

    def at(self, pairs):
        return np.tile([1.0, 0.0, 0.0], (len(pairs), 1))


class _StayModel:
    """A one-feature model where every action stays in state 0; ``changed`` says
    whether its predictions changed since the last plan."""

    def __init__(self, changed):
        self.marginals, self.changed = [np.tile([1.0, 0.0], (2 * N_ACTIONS, 1))], changed

    def take_changed(self):
        return np.arange(3) if self.changed else np.zeros(0, np.int64)


def _uct_on_one_state(depth):
    space = type("Space", (), {"n": 2, "sizes": (2,), "strides": np.array([1])})()
    return UCT(1, space, [np.random.default_rng(0)], rollouts=1, depth=depth, gamma=0.5, lam=0.5,
               reward_range=1.0)


def test_uct_updates_a_state_once_per_rollout_at_its_outermost_visit():
    # Every step stays in state 0: only the first of the 3 visits updates Q and the
    # counts; the inner ones pass R + γ G on unblended (TEXPLORE's visited guard).
    uct = _uct_on_one_state(depth=3)
    q0 = uct.q[0, :N_ACTIONS].copy()
    uct.plan([_StayModel(False)], _Rewards(), [0])
    assert uct.n_state[0, 0] == 2 and uct.n_pair[0, :N_ACTIONS].sum() == N_ACTIONS + 1
    chosen = int(np.flatnonzero(uct.n_pair[0, :N_ACTIONS] == 2)[0])
    g3 = q0.sum(1).max()                      # depth limit: the best Q of the last state
    g2 = 1 + 0.5 * g3                         # inner visit: unblended
    g1 = 1 + 0.5 * g2
    g0 = 1 + 0.5 * g1                         # the outermost visit gets R + γ G
    step = 10 / (1 + 10)
    assert uct.q[0, chosen, 0] == pytest.approx(q0[chosen, 0] + step * (g0 - q0[chosen, 0]))


def test_uct_caps_its_counts_when_the_model_changes():
    uct = _uct_on_one_state(depth=1)
    uct.n_pair[0, :] = 50
    uct.n_state[0, :] = 500
    uct.plan([_StayModel(False)], _Rewards(), [0])
    assert uct.n_pair[0, :N_ACTIONS].max() == 51
    uct.plan([_StayModel(True)], _Rewards(), [0])
    assert uct.n_pair[0, :N_ACTIONS].max() == UCT.RESET_VISITS + 1
    assert uct.n_state[0, 0] == UCT.RESET_VISITS * N_ACTIONS + 1
