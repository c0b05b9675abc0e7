"""The book's committed results: every run of every configuration at each
chapter's committed profile, for the current code, with its provenance. If this
fails after a change to the training code, rerun the chapter (``make book``)
and commit the new results."""

import pytest

from devrl.clic.experiments import CONFIG_NAMES, EXPERIMENT, TRAINING_CODE, make_config
from devrl.profiles import DEFAULT_PROFILES, get_profile
from devrl.provenance import REPO_ROOT, code_version
from devrl.store import ResultStore

PROVENANCE = {"experiment", "profile", "run", "seed", "config", "config_hash", "code_version",
              "git", "packages", "machine", "device", "wall_time_s", "finished_at"}


@pytest.mark.parametrize("name", CONFIG_NAMES)
def test_chapter_4_results_are_committed_for_the_current_code(name):
    profile = get_profile(DEFAULT_PROFILES[4])
    config = make_config(name, profile)
    store, code = ResultStore(REPO_ROOT / "results"), code_version(*TRAINING_CODE)
    for seed in range(profile.clic.seeds):
        result = store.load(EXPERIMENT, profile.name, config, code, seed)
        assert result is not None, f"{name} seed {seed} missing at profile {profile.name}"
        assert PROVENANCE <= set(result.record)
        assert result.record["config"] == config and result.record["git"]["commit"]
        assert result.curves["competence"].shape == (profile.clic.steps // profile.clic.log_every, 6)


@pytest.mark.parametrize("strategy", ["baseline", "random", "active"])
def test_chapter_3_results_are_committed_for_the_current_code(strategy):
    from devrl.abcl import experiments as abcl

    profile = get_profile(DEFAULT_PROFILES[3])
    config = abcl.make_config(strategy, profile)
    store, code = ResultStore(REPO_ROOT / "results"), code_version(*abcl.TRAINING_CODE)
    for run in range(profile.abcl.runs):
        result = store.load(abcl.EXPERIMENT, profile.name, config, code, run)
        assert result is not None, f"{strategy} run {run} missing at profile {profile.name}"
        assert PROVENANCE <= set(result.record) and result.record["config"] == config
        assert result.curves["success"].shape == (profile.abcl.steps // profile.abcl.log_every,)


@pytest.mark.parametrize("name", __import__("devrl.gaze.experiments").gaze.experiments.CONFIG_NAMES)
def test_chapter_2_results_are_committed_for_the_current_code(name):
    from devrl.gaze import experiments as gaze

    profile = get_profile(DEFAULT_PROFILES[2])
    config = gaze.make_config(name, profile)
    store, code = ResultStore(REPO_ROOT / "results"), code_version(*gaze.TRAINING_CODE)
    for trial in range(profile.gaze.trials):
        result = store.load(gaze.EXPERIMENT, profile.name, config, code, trial)
        assert result is not None, f"{name} trial {trial} missing at profile {profile.name}"
        assert PROVENANCE <= set(result.record) and result.record["config"] == config
        assert result.curves["q_terms"].shape == (config["steps"], 3)
