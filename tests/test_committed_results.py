"""The book's committed results: every run of every configuration at each
chapter's committed profile, stored for the current numerics version, its
curves matching their checksum, with a provenance that can be trusted. If this
fails after bumping an experiment's ``NUMERICS``, rerun the chapter
(``make book``) from a clean commit and commit the new results."""

import json

import pytest

from devrl.chapters import CHAPTERS as REGISTRY
from devrl.runs import provenance
from devrl.runs.profiles import get_profile
from devrl.runs.provenance import REPO_ROOT
from devrl.runs.store import COMMITTED_PROFILES, ResultStore, RunResult, version_suffix

PROVENANCE = {"experiment", "profile", "run", "seed", "config", "config_hash", "numerics_version",
              "curves_sha256", "git", "packages", "machine", "device", "wall_time_s", "finished_at"}
CHAPTERS = {n: c.experiment for n, c in REGISTRY.items()}
EXPERIMENTS = {experiment.name: experiment for experiment in CHAPTERS.values()}
# Only the committed profiles: smoke's runs are gitignored, local and may be dirty.
RECORDS = sorted(path for profile in COMMITTED_PROFILES
                 for path in (REPO_ROOT / "results").glob(f"*/{profile}/*/run_*.json"))


def _label(config: dict) -> str:
    label = config.get("name", config.get("strategy"))
    return label + (" (watched)" if config.get("watch") else "")


def _book_runs():
    for chapter, experiment in CHAPTERS.items():
        profile = get_profile(REGISTRY[chapter].profile)
        for config, runs in experiment.book_configs(profile):
            label = f"{chapter}:{_label(config)}:{config.get('planner', '')}"
            yield pytest.param(experiment, profile, config, runs, id=label)


@pytest.mark.parametrize("experiment, profile, config, runs", list(_book_runs()))
def test_every_run_the_book_shows_is_committed_for_the_current_numerics(experiment, profile, config,
                                                                        runs):
    store = ResultStore(REPO_ROOT / "results", strict=True)  # a corrupt file fails here
    for run in range(runs):
        result = store.stored(experiment, profile.name, config, run)
        assert isinstance(result, RunResult), \
            f"{_label(config)} run {run} missing at profile {profile.name}"
        assert PROVENANCE <= set(result.record) and result.record["config"] == config
        assert next(iter(result.curves.values())).shape[0] == (
            config["steps"] if experiment.name == "gaze"
            else config["steps"] // config["log_every"])


def test_every_committed_record_is_keyed_by_a_numerics_version_and_loads():
    assert RECORDS
    store = ResultStore(REPO_ROOT / "results")
    for path in RECORDS:
        experiment, profile = path.parts[-4], path.parts[-3]
        record = json.loads(path.read_text())
        assert path.parent.name.endswith(f"-{version_suffix(record['numerics_version'])}"), path
        found = store.read(experiment, profile, record["config"], record["numerics_version"],
                           record["run"])
        assert isinstance(found, RunResult), found
        assert record["numerics_version"] <= EXPERIMENTS[experiment].numerics, path


def test_every_committed_record_names_a_commit_of_the_history_and_clean_code():
    """Runs computed under numerics keys come from a clean commit; the runs migrated
    from the code-hash keys the store used before numerics versions say so, and
    their first logs were recomputed identically (scripts/migrate_numerics_keys.py
    --verify)."""
    commits = {}
    for path in RECORDS:
        record = json.loads(path.read_text())
        commit = record["git"]["commit"]
        if commit not in commits:
            commits[commit] = provenance.commit_exists(commit)
        assert commits[commit], f"{path}: commit {commit} is not in the history"
        if "migrated" not in record:
            assert record["git"]["dirty"] is False, f"{path} was computed from uncommitted code"
