
import numpy as np
import pytest
import torch

from devrl.abcl.experiments import EXPERIMENT, make_config
from devrl.abcl.training import AbclBatch
from devrl.runs.device import one_thread as torch_on_one_thread
from devrl.runs.profiles import PROFILES
from devrl.runs.validation import ParameterError

TINY = EXPERIMENT.resized(PROFILES["smoke"], steps=400, log_every=100, warmup=64)
SETTINGS = dict(batch=16, test_targets=2, eval_episodes=2, n_cp=1)


def _specs():
    """Runs that differ in their per-run settings: the code's noise for RANDOM-ε,
    the code's target start and replay sampling for ACTIVE-ε."""
    configs = [make_config(s, TINY, **SETTINGS) for s in ("baseline", "random")]
    configs[1] = dict(configs[1], noise="ou")
    configs.append(make_config("active", TINY, **SETTINGS, target_start="code",
                               replay_sampling="code"))
    return [(c, run) for c in configs for run in (0, 1)]


@pytest.fixture(scope="module")
def one_thread():
    """Multithreaded matrix kernels split their work by batch size, so results then
    agree only to rounding, which chaotic arm dynamics amplify within a few hundred
    steps; on one thread the batched and single runs are bit-identical."""
    with torch_on_one_thread():
        yield


@pytest.fixture(scope="module")
def batched(one_thread):
    return AbclBatch(_specs()).run()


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


def test_ou_noise_is_the_codes_step_of_0_01_and_carries_over_episodes(one_thread):
    """x ← x − θ x dt + σ √dt n: from 0, one step gives 0.3 · 0.1 · n; an episode
    start does not reset it."""
    batch = AbclBatch([(make_config("random", TINY, **SETTINGS, noise="ou"), 0)])
    batch.act(0)
    np.testing.assert_allclose(batch.ou, 0.03 * batch.normal[:, 0])
    before = batch.ou.copy()
    batch._start_episodes(np.array([0]), row=1)
    np.testing.assert_array_equal(batch.ou, before)
    batch.act(1)
    np.testing.assert_allclose(batch.ou, before * (1 - 0.15 * 0.01) + 0.03 * batch.normal[:, 1])


def test_summed_and_averaged_actor_gradients_differ_and_both_run(one_thread):
    """Adam is nearly invariant to the gradient's scale, not quite (its ε): the
    actors end close but different."""
    actors = {}
    for grad in ("sum", "mean"):
        batch = AbclBatch([(make_config("baseline", TINY, **SETTINGS, actor_grad=grad), 0)])
        batch.run()
        actors[grad] = batch.flat["actor"].data
    assert not torch.equal(actors["sum"], actors["mean"])
    with pytest.raises(ValueError, match="actor_grad='median'"):
        make_config("baseline", TINY, actor_grad="median")


@pytest.mark.parametrize("arms", ["fresh", "shared"])
def test_a_competence_test_shares_its_targets_over_epsilon_and_redraws_the_arm_unless_shared(
        arms, monkeypatch):
    batch = AbclBatch([(make_config("active", TINY, **SETTINGS, test_arms=arms), 0)])
    starts = []
    episodes = AbclBatch._episodes

    def recording(self, env, actor, epsilon, per_run, qpos, qvel):
        starts.append(qpos.reshape(self.R, per_run, -1))
        return episodes(self, env, actor, epsilon, per_run, qpos, qvel)

    monkeypatch.setattr(AbclBatch, "_episodes", recording)
    batch.log()
    test = starts[1].reshape(4, 2, -1)  # (ε, targets, qpos) of the one run
    assert (test[..., -2:] == test[:1, :, -2:]).all()  # the same targets for every ε
    assert (test[..., :2] == test[:1, :, :2]).all() == (arms == "shared")


@pytest.mark.parametrize("last", [False, True])
def test_a_success_on_the_last_test_step_counts_only_when_asked(last, monkeypatch):
    batch = AbclBatch([(make_config("baseline", TINY, **SETTINGS, last_step_success=last), 0)])
    steps = []
    monkeypatch.setattr(type(batch.test_env), "step", lambda env, action: steps.append(1))
    batch._episodes(batch.test_env, batch.target_actor, 0.02, 8,
                    *(np.repeat(x[:, None], 4, 1) for x in batch._draw_states(2)))
    assert len(steps) == (50 if last else 49)


def test_a_run_shorter_than_its_log_period_stops_before_training():
    config = dict(make_config("active", TINY, **SETTINGS), steps=99)  # log_every 100
    batch = AbclBatch([(config, 0)])
    with pytest.raises(ParameterError, match=r"DDPG: steps=99 is below log_every=100"):
        batch.run()
    assert batch.done_steps == 0


def test_a_late_setting_at_its_default_leaves_the_config_and_its_key_unchanged():
    default = make_config("active", TINY)
    assert make_config("active", TINY, target_start="copied", replay_sampling="uniform") == default
    assert "target_start" not in default and "replay_sampling" not in default
    code = make_config("active", TINY, target_start="code")
    assert code == dict(default, target_start="code")
    with pytest.raises(ParameterError, match="replay_sampling='oldest'"):
        make_config("active", TINY, replay_sampling="oldest")


def test_the_target_networks_start_as_copies_unless_the_codes_start_is_asked(one_thread):
    copied, code = (make_config("active", TINY, **SETTINGS, target_start=t) for t in ("copied", "code"))
    agent = AbclBatch([(copied, 0), (code, 0)])
    for name in ("actor", "critic"):
        online, target = agent.flat[name].data, agent.flat[f"target_{name}"].data
        assert torch.equal(online[0], target[0]) and not torch.equal(online[1], target[1])
        assert torch.equal(online[0], online[1])  # the same seed: the same online networks


def test_bf16_precision_rounds_the_updates_products_only_and_is_repeatable(one_thread):
    """The same run in fp32 and in bf16: the same acting until the first update,
    then critics apart by bf16's rounding (8 bits: relative 2⁻⁸ per product, far
    above fp32's 2⁻²⁴), and two bf16 runs equal bit for bit."""
    def critic_after(precision, steps):
        agent = AbclBatch([(make_config("active", TINY, **SETTINGS, precision=precision), 0)])
        for k in range(steps):
            agent.step(k)
        return agent.flat["critic"].data.clone()

    assert torch.equal(critic_after("fp32", 64), critic_after("bf16", 64))  # no update yet
    fp32, bf16 = critic_after("fp32", 70), critic_after("bf16", 70)
    assert torch.equal(bf16, critic_after("bf16", 70))
    moved = (fp32 - critic_after("fp32", 64)).abs().max()
    assert 1e-3 * moved < (bf16 - fp32).abs().max() < 2 * moved


def test_a_batch_cannot_mix_precisions():
    configs = [make_config("active", TINY, precision=p) for p in ("fp32", "bf16")]
    with pytest.raises(ValueError, match="differ in \\['precision'\\]"):
        AbclBatch([(configs[0], 0), (configs[1], 0)])
    with pytest.raises(ParameterError, match="precision='fp16'"):
        make_config("active", TINY, precision="fp16")


def test_the_cp_window_changes_only_the_logged_cp_of_random_eps_and_the_baseline(one_thread):
    """n_cp enters eq. 3.5, which only ACTIVE-ε's sampler reads: RANDOM-ε and the
    baseline train the same with N = 3 and N = 10, so the sensitivity table's
    N = 10 rows reuse their book runs and recompute ACTIVE-ε's alone."""
    often = EXPERIMENT.resized(TINY, steps=600, log_every=20)
    settings = dict(SETTINGS, episode_steps=10)  # 30 short tests: N = 10 needs 20
    for strategy in ("random", "baseline"):
        window_3, window_10 = (AbclBatch([(make_config(strategy, often, **dict(settings, n_cp=n)),
                                           0)]).run()[0] for n in (3, 10))
        for name in ("competence", "success", "episodes"):
            np.testing.assert_array_equal(window_3[name], window_10[name], err_msg=strategy)
        assert not np.array_equal(window_3["cp"], window_10["cp"])
