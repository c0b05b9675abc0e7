import numpy as np
import pytest

from devrl.abcl.figures import episode_shares, success
from devrl.store import RunResult
from devrl.validation import ParameterError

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
