import numpy as np
import pytest

from devrl.abcl.analysis import episode_shares, success
from devrl.runs.store import RunResult
from devrl.runs.validation import ParameterError

CONFIG = {"epsilons": [0.02, 0.03, 0.04, 0.05], "eval_epsilon": 0.02, "steps": 3000, "log_every": 1000}


def _run(competence_at_002, evaluation):
    competence = np.zeros((3, 4))
    competence[:, 0] = competence_at_002
    competence[:, 1] = 0.9  # another ε, never Figure 3.3's
    return RunResult({"competence": competence, "success": np.asarray(evaluation)}, {"config": CONFIG})


def test_figure_3_3_measures_the_tests_epsilon_002_score_or_the_separate_evaluation():
    runs = [_run([0.1, 0.2, 0.3], [0.0, 0.5, 1.0]), _run([0.4, 0.5, 0.6], [1.0, 1.0, 1.0])]
    np.testing.assert_array_equal(success(runs), [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    np.testing.assert_array_equal(success(runs, "evaluation"), [[0.0, 0.5, 1.0], [1.0, 1.0, 1.0]])
    with pytest.raises(ParameterError, match="measure='online'"):
        success(runs, "online")


def test_episode_shares_per_window_and_since_the_start():
    run = RunResult({"episodes": np.array([[2.0, 0, 0, 0], [0, 2.0, 0, 0], [0, 0, 0, 0]])},
                    {"config": CONFIG})

    np.testing.assert_array_equal(episode_shares([run])[0, :, :2], [[1, 0], [0, 1], [0, 0]])
    np.testing.assert_array_equal(episode_shares([run], cumulative=True)[0, :, :2],
                                  [[1, 0], [0.5, 0.5], [0.5, 0.5]])


def _fallback_run():
    """Four logs: every cp 0 at logs 1 and 2 (the next windows fall back to ε = 0.02)."""
    config = dict(CONFIG, steps=4000, n_cp=1, test_targets=10, beta=4.0)
    cp = np.array([[0.1, 0.2, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0.1, 0, 0]])
    episodes = np.array([[1.0, 1, 1, 1], [2, 2, 0, 0], [4, 0, 0, 0], [3, 0, 0, 1]])
    competence = np.ones((4, 4))
    return RunResult({"cp": cp, "episodes": episodes, "competence": competence},
                     {"config": config})


def test_the_fallback_to_eps_002_is_counted_where_every_cp_is_0():
    from devrl.abcl.figures import fallback_table
    from devrl.abcl.noise import fallback_logs
    run = _fallback_run()
    assert fallback_logs([run]).tolist() == [[False, True, True, False]]
    # the window (1000, 4000]: logs 2-4, 2 fallback logs among them; ε = 0.02 is 9 of
    # their 12 episodes; logs 3 and 4 follow a fallback log: 4 + 4 of the 12 episodes
    [row] = fallback_table([run], 1000, 4000)
    assert row["logs with every cp = 0"] == "2 of 4" and row["of the 3 logs in 1K–4K"] == 2
    assert row["share of ε = 0.02 in 1K–4K"] == "0.75"
    assert row["share of the episodes there drawn by the fallback"] == "0.67"
    # runs that end before the window: only the whole-run count
    assert list(fallback_table([run], 1000, 5000)[0]) == ["run", "logs with every cp = 0"]


def test_eq_3_6_on_noise_alone_is_uniform_before_2n_tests_and_falls_back_at_full_competence():
    from devrl.abcl.noise import noise_window_shares
    shares = noise_window_shares([_fallback_run()], np.random.default_rng(0))
    np.testing.assert_array_equal(shares[0, :2], np.full((2, 4), 0.25))  # before 2N = 2 tests
    # every ε always succeeds: the noise gives every cp 0, and the sampler ε = 0.02
    np.testing.assert_array_equal(shares[0, 2:], [[1, 0, 0, 0], [1, 0, 0, 0]])
