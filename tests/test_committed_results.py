"""The book's committed results: every run of every configuration at each
chapter's committed profile, for the current code, with its provenance. If this
fails after a change to the training code, rerun the chapter (``make book``)
and commit the new results."""

import pytest

from devrl.abcl import experiments as abcl
from devrl.clic import experiments as clic
from devrl.gaze import experiments as gaze
from devrl.profiles import DEFAULT_PROFILES, get_profile
from devrl.provenance import REPO_ROOT, code_version
from devrl.store import ResultStore

PROVENANCE = {"experiment", "profile", "run", "seed", "config", "config_hash", "code_version",
              "git", "packages", "machine", "device", "wall_time_s", "finished_at"}


def committed_runs(experiment: str, profile, config: dict, runs: int, training_code, label: str):
    """Runs 0 … ``runs`` − 1 of ``config`` at ``profile``, checked present, with
    their provenance, for the current code."""
    store = ResultStore(REPO_ROOT / "results")
    code = code_version(*training_code)
    results = []
    for run in range(runs):
        result = store.load(experiment, profile.name, config, code, run)
        assert result is not None, f"{label} run {run} missing at profile {profile.name}"
        assert PROVENANCE <= set(result.record)
        assert result.record["config"] == config and result.record["git"]["commit"]
        results.append(result)
    return results


def chapter_runs(chapter: int, experiments, name: str, runs_of):
    """Every committed run of configuration ``name`` at the chapter's committed profile."""
    profile = get_profile(DEFAULT_PROFILES[chapter])
    config = experiments.make_config(name, profile)
    return profile, committed_runs(experiments.EXPERIMENT, profile, config, runs_of(profile),
                                   experiments.TRAINING_CODE, name)


@pytest.mark.parametrize("name", clic.CONFIG_NAMES)
def test_chapter_4_results_are_committed_for_the_current_code(name):
    profile, results = chapter_runs(4, clic, name, lambda p: p.clic.seeds)
    for result in results:
        assert result.curves["competence"].shape == (profile.clic.steps // profile.clic.log_every, 6)


@pytest.mark.parametrize("strategy", ["baseline", "random", "active"])
def test_chapter_3_results_are_committed_for_the_current_code(strategy):
    profile, results = chapter_runs(3, abcl, strategy, lambda p: p.abcl.runs)
    for result in results:
        assert result.curves["success"].shape == (profile.abcl.steps // profile.abcl.log_every,)


@pytest.mark.parametrize("index", range(len(gaze.book_configs(get_profile(DEFAULT_PROFILES[2])))))
def test_chapter_2_results_are_committed_for_the_current_code(index):
    """Every configuration the page shows, the UCT half of the planner comparison included."""
    profile = get_profile(DEFAULT_PROFILES[2])
    config, trials = gaze.book_configs(profile)[index]
    results = committed_runs(gaze.EXPERIMENT, profile, config, trials, gaze.TRAINING_CODE,
                             config["name"])
    for result in results:
        assert result.curves["q_terms"].shape == (config["steps"], 3)
