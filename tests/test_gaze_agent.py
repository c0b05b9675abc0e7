import numpy as np
import pytest
from reference import Visited

from devrl.gaze.agent import PLACEMENT_CORRECT, GazeTrials, novelty_update
from devrl.gaze.environment import HIGH, LOW, N_ACTIONS, GazeEnv, initial_state, step
from devrl.gaze.model import StateSpace

BASE = dict(steps=25, planner="vi", rollouts=3, depth=10, gamma=0.9, lam=0.1, tolerance=1e-3,
            sweeps=20, trees=5, share=0.55, skip=0.2, task="ANY", second_task=None,
            switch_step=None, nu=10.0, mu=1.0, learn_reward=True, root_seed=5,
            tutor_retarget=True)


@pytest.fixture(scope="module")
def space():
    return StateSpace()


def test_novelty_table_equals_the_visited_set_formula(space):
    rng = np.random.default_rng(0)
    table = np.ones(space.n * N_ACTIONS)
    visited = Visited(LOW, HIGH, N_ACTIONS)
    state = initial_state()
    for _ in range(30):
        action = int(rng.integers(N_ACTIONS))
        novelty_update(table, space, state, action)
        visited.add(state, action)
        state = step(state, action)[0]
    for pair in rng.integers(0, len(table), 60):
        s, a = divmod(int(pair), N_ACTIONS)
        assert table[pair] == pytest.approx(visited.novelty(space.states[s], a))


@pytest.fixture(scope="module")
def trials(space):
    specs = [(dict(BASE, planner=planner, learn_reward=learn), trial)
             for planner, learn in (("vi", True), ("vi", False)) for trial in (0, 1)]
    vi = GazeTrials(specs[:4], space)
    # UCT's batch mixes ν and μ: a trial's plans must not depend on its batch-mates'.
    uct = GazeTrials([(dict(specs[0][0], planner="uct", nu=0.0, mu=0.0), 0),
                      (dict(specs[1][0], planner="uct"), 1)], space)
    return specs, vi, vi.run(), uct.run()


def test_logged_rewards_replay_in_the_gym_environment(trials):
    _, _, runs, _ = trials
    for run in runs:
        env = GazeEnv("ANY")
        env.reset(seed=0)
        rewards = [env.step(a)[1] for a in run["action"]]
        np.testing.assert_array_equal(rewards, run["reward"])
        assert (run["reward"] > 0).sum() == (run["placement"] == PLACEMENT_CORRECT).sum()


def test_the_three_q_terms_sum_to_the_chosen_actions_q(trials):
    _, vi, _, _ = trials
    state = vi.space.index(vi.states[0])
    q = vi.planner.plan(vi.models, vi.rewards(), [vi.space.index(s) for s in vi.states])[0]
    pair = state * N_ACTIONS + q.sum(-1).argmax()
    assert q.sum(-1).max() == pytest.approx(vi.planner.total[0, pair])


def test_reward_free_trials_learn_no_reward(trials):
    _, vi, _, _ = trials
    assert all(m.reward_forest is None and not m.reward.any() for m in vi.models[2:])


def test_a_uct_trial_plans_alone_as_beside_trials_of_other_nu_and_mu(space, trials):
    specs, _, _, uct_runs = trials
    uct_alone = GazeTrials([(dict(specs[1][0], planner="uct"), 1)], space).run()[0]
    for name in uct_runs[1]:
        np.testing.assert_array_equal(uct_alone[name], uct_runs[1][name])


def test_each_trial_gets_the_tutor_its_config_asks_for(space):
    """What each tutor does at the switch is tested on a scripted episode
    (``test_gaze_environment.py``); here, that a batch gives each trial its own."""
    from devrl.gaze.experiments import make_config
    from devrl.runs.profiles import PROFILES
    configs = [make_config("SWITCH/R0/mu1/nu5", PROFILES["smoke"], tutor_retarget=r)
               for r in (True, False)]
    trials = GazeTrials([(configs[0], 0), (configs[1], 0)], space)
    assert [tutor.retarget for tutor in trials.tutors] == [True, False]


def test_tutor_retarget_must_be_a_bool():
    from devrl.gaze.experiments import make_config
    from devrl.runs.profiles import PROFILES
    from devrl.runs.validation import ParameterError
    with pytest.raises(ParameterError, match="tutor_retarget"):
        make_config("SWITCH/R0/mu1/nu5", PROFILES["smoke"], tutor_retarget="no")


def test_a_step_costs_less_in_a_longer_trial_and_more_with_uct():
    """Trials of 800 and 2,800 steps took 3.56 s and 7.37 s (steps^0.58): a step of
    the longer one costs 3.5^−0.42 ≈ 0.59 of one of the shorter; UCT, 3.2 times."""
    from devrl.gaze.experiments import make_config, step_cost
    from devrl.runs.profiles import PROFILES

    paper = PROFILES["paper"]
    short = make_config("ANY/R100/mu1/nu10", paper)
    assert short["steps"] == 800 and step_cost(short) == 1.0
    assert step_cost(dict(short, steps=2800)) == pytest.approx(0.59, abs=0.005)
    assert step_cost(dict(short, planner="uct")) == pytest.approx(3.2)
