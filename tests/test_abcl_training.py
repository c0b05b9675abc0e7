import dataclasses

import numpy as np
import pytest
import torch

from devrl.abcl.experiments import make_config
from devrl.abcl.training import AbclBatch
from devrl.profiles import PROFILES
from resuming import resumes_bit_for_bit

TINY = dataclasses.replace(PROFILES["smoke"], abcl=dataclasses.replace(
    PROFILES["smoke"].abcl, steps=400, log_every=100, warmup=64))
SETTINGS = dict(batch=16, test_targets=2, eval_episodes=2, n_cp=1)


def _specs():
    configs = [make_config(s, TINY, **SETTINGS) for s in ("baseline", "random", "active")]
    configs[1] = dict(configs[1], noise="ou")
    return [(c, run) for c in configs for run in (0, 1)]


@pytest.fixture(scope="module")
def one_thread():
    """Multithreaded matrix kernels split their work by batch size, so results then
    agree only to rounding, which chaotic arm dynamics amplify within a few hundred
    steps; on one thread the batched and single runs are bit-identical."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def batched(one_thread):
    return AbclBatch(_specs()).run()


def test_batched_runs_equal_single_runs(batched):
    for spec, together in zip(_specs(), batched):
        alone = AbclBatch([spec]).run()[0]
        for name in together:
            np.testing.assert_allclose(together[name], alone[name], atol=1e-6,
                                       err_msg=f"{spec[0]['strategy']} run {spec[1]}: {name}")


def test_curves_and_strategies(batched):
    baseline, active = batched[0], batched[4]
    assert baseline["success"].shape == (4,) and baseline["competence"].shape == (4, 4)
    assert baseline["episodes"][:, 1:].sum() == 0 and baseline["episodes"][:, 0].sum() >= 8
    # n_cp = 1: from the second test on, ACTIVE-ε has a real competence progress
    assert np.all(active["cp"][0] == 0.001)


def test_bad_settings_are_rejected_before_compute():
    with pytest.raises(ValueError, match="strategy='greedy'"):
        make_config("greedy", TINY)
    with pytest.raises(ValueError, match="noise='gauss'"):
        make_config("active", TINY, noise="gauss")


@pytest.mark.parametrize("fixed", [False, True])
def test_test_targets_are_redrawn_unless_fixed(fixed):
    config = make_config("active", TINY, **SETTINGS, fixed_test_targets=fixed)
    agent = AbclBatch([(config, 0)])
    agent.log()
    first = agent.test_states
    agent.log()
    same = all(np.array_equal(a, b) for a, b in zip(first, agent.test_states))
    assert same == fixed



def test_a_killed_batch_resumes_from_its_checkpoint_bit_for_bit(batched, tmp_path, monkeypatch):
    path = tmp_path / "batch.pt"
    assert resumes_bit_for_bit(lambda: AbclBatch(_specs()), batched, path, monkeypatch) == 200
