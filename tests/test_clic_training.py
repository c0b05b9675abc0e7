import json

import numpy as np
import pytest
import torch

from devrl.clic.experiments import EXPERIMENT, make_config
from devrl.clic.training import ClicBatch
from devrl.runs.device import one_thread
from devrl.runs.profiles import PROFILES
from devrl.runs.validation import ParameterError

TINY = EXPERIMENT.resized(PROFILES["smoke"], steps=1500, log_every=250, warmup=200,
                          demo_every=500)
SMALL_SETTINGS = dict(replay=5000, n_imit=10, demos=5, bob_horizon=60, target_every=100)
NAMES = ["E6/CLIC/all", "E1/CLIC-RND/all", "Eh/CLIC/teaching"]


def _specs():
    configs = [make_config(name, TINY, **SMALL_SETTINGS) for name in NAMES]
    configs[0] = dict(configs[0], lp="code")
    return [(config, run) for config in configs for run in (0, 1)]


@pytest.fixture(scope="module")
def batched():
    return ClicBatch(_specs()).run()


def test_same_seed_same_numbers_and_seeds_differ(batched):
    again = ClicBatch(_specs()).run()
    for a, b in zip(batched, again):
        for name in a:
            np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(batched[0]["q_start"], batched[1]["q_start"])


def test_curves_have_one_row_per_log_and_one_column_per_object(batched):
    for curves in batched:
        for name, values in curves.items():
            assert values.shape == (6, 6), name
    e6, e1 = batched[0], batched[2]
    assert e6["pursuit"].sum() == 1500  # every learner step pursues one object
    assert e6["imitation"].sum() > 0 and e6["bob_object"].sum() == 3
    assert e1["imitation"].sum() <= 10 * 3


def test_config_validation_names_the_parameter():
    with pytest.raises(ValueError, match="lp='fancy'"):
        make_config("E6/CLIC/all", TINY, lp="fancy")
    with pytest.raises(ValueError, match="agent='DQN'"):
        make_config("E6/DQN/all", TINY)
    with pytest.raises(ValueError, match="unknown CLIC settings"):
        make_config("E6/CLIC/all", TINY, tau=3)


@pytest.mark.parametrize("copy", [True, False])
def test_imitation_ends_with_a_hard_target_copy_unless_told_not_to(copy):
    """Step 0 is a demonstration phase: with the code's copy the target equals the
    online network after it; without, the target keeps its initial copy."""
    config = make_config("E6/CLIC/all", TINY, **SMALL_SETTINGS, target_after_imitation=copy)
    batch = ClicBatch([(config, 0)])
    initial = batch.flat_target.data.clone()
    batch.demo_phase()
    assert batch.window["imitation"].sum() > 0  # some minibatches ran
    same = torch.equal(batch.flat_target.data, batch.flat_online.data)
    assert same is copy and torch.equal(batch.flat_target.data, initial) is not copy


@pytest.mark.parametrize("empty", [False, True])
def test_the_demonstration_set_is_kept_or_emptied_after_each_phase(empty):
    config = make_config("E6/CLIC/all", TINY, **SMALL_SETTINGS, empty_demos=empty)
    batch = ClicBatch([(config, 0)])
    batch.demo_phase()
    kept = int(batch.demo_buffer.size.sum())
    assert (kept == 0) is empty
    assert int(batch.replay.size.sum()) > 0  # the demos stay in the replay buffer either way


def test_each_new_chapter_4_setting_runs_at_smoke():
    smoke = PROFILES["smoke"]
    specs = [(make_config("Eh/CLIC/teaching", smoke, empty_demos=True, target_after_imitation=False), 0),
             (make_config("Eh/CLIC/teaching", smoke), 0)]
    curves = ClicBatch(specs).run()
    assert not np.array_equal(curves[0]["q_start"], curves[1]["q_start"])


def test_the_sensitivity_runs_are_distinct_and_differ_from_the_book_runs_only_by_their_deviation():
    from devrl.clic import experiments
    from devrl.runs.profiles import PROFILES
    profile = PROFILES["small"]
    pairs = experiments.sensitivity_configs(profile)
    assert len({json.dumps(c, sort_keys=True) for _, c in pairs}) == len(pairs)
    for deviation, config in pairs:
        book = experiments.make_config(config["name"], profile)
        assert {k for k in config if config[k] != book[k]} == {deviation}


def test_a_run_shorter_than_its_log_period_stops_before_training():
    config = dict(make_config(NAMES[0], TINY, **SMALL_SETTINGS), steps=200)  # log_every 250
    batch = ClicBatch([(config, 0)])
    with pytest.raises(ParameterError, match=r"CLIC: steps=200 is below log_every=250"):
        batch.run()
    assert batch.done_steps == 0


def test_a_watched_run_is_its_book_run_and_keeps_its_final_network():
    config = make_config("Eh/CLIC/teaching", TINY, **SMALL_SETTINGS)
    plain = ClicBatch([(config, 0)])
    [book] = plain.run()
    [watched] = ClicBatch([(dict(config, watch=True), 0)]).run()
    assert watched.keys() == book.keys() | {"online"}
    for name in book:
        np.testing.assert_array_equal(watched[name], book[name])
    np.testing.assert_array_equal(watched["online"], plain.flat_online.data[0].numpy())


def _shifted_run(config, shift: float):
    """One run of ``config`` with every Q-value started ``shift`` away from the
    network's own initialisation (its output biases moved, online and target)."""
    batch = ClicBatch([(config, 0)])
    with torch.no_grad():
        for network in (batch.online, batch.target):
            network.biases[-1].add_(shift)
    return batch.run()[0]


def test_the_codes_reward_is_the_thesis_reward_with_q_values_started_at_minus_100():
    """The original code's 0 / +100 rewards (clip [0, 100]) are eq. 4.1's 0 / −1
    (clip [−100, 0]) shifted by +100 at γ = 0.99: softmax, the TD and margin losses
    and Adam see only differences of Q-values, so a run with the code's rewards is
    the thesis' run with every Q-value started 100 lower (a pessimistic start), up
    to float32 rounding (spacing 7.6e-6 at 100), which the updates then amplify as
    they amplify any perturbation of that size."""
    short = EXPERIMENT.resized(TINY, steps=800, log_every=100)
    thesis = make_config("E6/CLIC/all", short, **SMALL_SETTINGS)
    code = make_config("E6/CLIC/all", short, **SMALL_SETTINGS, reward="code")
    with_code, started_low = _shifted_run(code, 0.0), _shifted_run(thesis, -100.0)
    for name in ("competence", "progress", "imitation", "pursuit", "bob_object"):
        np.testing.assert_array_equal(with_code[name], started_low[name], err_msg=name)
    gap = np.abs(with_code["q_start"] - 100.0 - started_low["q_start"]).max(1)
    assert gap[:2].max() < 0.01 and gap.max() < 3.0  # measured: 3e-5 ... 1.8
    # without the shift the two are 100 apart: the start is what the setting changes
    started_at_0 = _shifted_run(thesis, 0.0)
    assert np.abs(with_code["q_start"] - 100.0 - started_at_0["q_start"]).max(1).min() > 99.0


def test_the_hidden_layers_are_a_setting_that_keeps_the_committed_keys():
    default = make_config("E1/CLIC/all", TINY)
    assert "hidden" not in default  # the committed runs' keys are unchanged
    assert make_config("E1/CLIC/all", TINY, hidden=(32, 32)) == default
    wide = make_config("E1/CLIC/all", TINY, **SMALL_SETTINGS, hidden=[400, 300])
    assert wide["hidden"] == [400, 300]
    batch = ClicBatch([(wide, 0)])
    assert [tuple(w.shape[1:]) for w in batch.online.weights] == [(8, 400), (400, 300), (300, 30)]
    for bad in ([], [0], "32", [1.5], [True]):
        with pytest.raises(ValueError, match="hidden"):
            make_config("E1/CLIC/all", TINY, hidden=bad)
    with pytest.raises(ValueError, match="differ in"):
        ClicBatch([(wide, 0), (make_config("E1/CLIC/all", TINY, **SMALL_SETTINGS), 0)])


def test_a_run_that_stores_at_episode_end_holds_its_episode_back_from_the_replay():
    step = make_config("E6/CLIC/all", TINY, **SMALL_SETTINGS)
    episode = make_config("E6/CLIC/all", TINY, **SMALL_SETTINGS, learner_storage="episode")
    assert "learner_storage" not in step and episode["learner_storage"] == "episode"
    batch = ClicBatch([(step, 0), (episode, 0)])
    flushed = 0
    for k in range(600):
        before = batch.pending_count[1].item()
        batch.step(k)
        held = batch.pending_count[1].item()
        flushed += held < before + 1
        # the same episodes so far (the replays differ only by what is held back)
        assert batch.replay.size[0] - batch.replay.size[1] == held
    assert flushed > 0  # episodes ended, and their transitions entered the replay


def test_the_codes_output_biases_start_small_and_the_default_at_zero():
    biased = make_config("E6/CLIC/all", TINY, output_bias="code")
    batch = ClicBatch([(make_config("E6/CLIC/all", TINY), 0), (biased, 0)])
    default, code = batch.online.biases[-1][0], batch.online.biases[-1][1]
    assert torch.count_nonzero(default) == 0
    assert 0 < code.abs().max() <= 3e-4 and len(torch.unique(code)) == code.numel()
    with pytest.raises(ValueError, match="output_bias"):
        make_config("E6/CLIC/all", TINY, output_bias="keras")


def test_the_target_network_starts_as_a_copy_unless_the_codes_start_is_asked():
    copied = make_config("E6/CLIC/all", TINY)
    own = make_config("E6/CLIC/all", TINY, target_start="code")
    assert "target_start" not in copied and own["target_start"] == "code"
    batch = ClicBatch([(copied, 0), (own, 0)])
    same = torch.equal(batch.flat_target.data[0], batch.flat_online.data[0])
    assert same and not torch.equal(batch.flat_target.data[1], batch.flat_online.data[1])


def test_the_backward_over_the_k_states_gives_the_numbers_of_one_over_all_rows():
    """Where this machine's kernels let the update's backward skip the next
    states' rows, 1500 steps of three runs give the parameters of the same runs
    with the backward over all 2K rows, bit for bit."""
    specs = _specs()[::2]
    probe = ClicBatch(specs)
    k = probe.s["batch"]
    with one_thread():
        exact = probe.online.backward_rows(2 * k, k) == k
    if not exact:
        pytest.skip("on this machine the K-row sums round unlike the 2K-row ones: "
                    "the update's backward runs over all rows")
    batches = [probe, ClicBatch(specs)]
    batches[1].online.backward_rows = lambda total, rows: total
    with one_thread():  # as every stored run trains
        for batch in batches:
            batch.run()
    assert torch.equal(batches[0].flat_online.data, batches[1].flat_online.data)
    assert torch.equal(batches[0].flat_target.data, batches[1].flat_target.data)
    assert torch.equal(batches[0].flat_online.grad, batches[1].flat_online.grad)
