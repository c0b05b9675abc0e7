"""The contract every chapter keeps, checked over the registry (``devrl/chapters.py``):
its experiment is one object whose fields and callables have the contract's
types and signatures; its notebook opens under the registry's title; a run gives the
same numbers alone and in a batch, bit for bit; a killed batch resumes from its
checkpoint to the numbers of an uninterrupted one; a batch mixing schedules is
refused. A new chapter adds its short batch to :data:`BATCHES` (configurations
that cover its code paths, a few hundred steps, two runs each)."""

import inspect

import nbformat
import numpy as np
import pytest

from devrl.chapters import CHAPTERS, chapter, experiments
from devrl.runs import runner
from devrl.runs.checkpoint import Checkpointer, trained_before
from devrl.runs.device import one_thread
from devrl.runs.experiment import Experiment, RunSizes
from devrl.runs.profiles import PROFILES
from devrl.runs.provenance import REPO_ROOT
from devrl.runs.validation import ParameterError
from devrl.runs.weights import RunWeights

SMOKE = PROFILES["smoke"]


def _sized(package: str, **sizes):
    return CHAPTERS[chapter_of(package)].experiment.resized(SMOKE, **sizes)


def _gaze():
    # rewarded and reward-free trials, and the watched trial that records its states
    profile = _sized("gaze", steps=25)
    module = CHAPTERS[2].experiment
    return [module.make_config("ANY/R100/mu1/nu10", profile),
            module.make_config("ANY/R0/mu0/nu1", profile), module.watch_config(profile)]


def _abcl():
    # each strategy; the code's noise, target start and replay sampling
    profile = _sized("abcl", steps=400, log_every=100, warmup=64)
    make = CHAPTERS[3].experiment.make_config
    small = dict(batch=16, test_targets=2, eval_episodes=2, n_cp=1)
    return [make("baseline", profile, **small), make("random", profile, **small, noise="ou"),
            make("active", profile, **small, target_start="code", replay_sampling="code")]


def _clic():
    # E6, E1 and Eh; CLIC and CLIC-RND; Bob random and teaching; the code's LP
    profile = _sized("clic", steps=1500, log_every=250, warmup=200, demo_every=500)
    make = CHAPTERS[4].experiment.make_config
    small = dict(replay=5000, n_imit=10, demos=5, bob_horizon=60, target_every=100)
    return [make("E6/CLIC/all", profile, **small, lp="code"),
            make("E1/CLIC-RND/all", profile, **small), make("Eh/CLIC/teaching", profile, **small)]


#: Each chapter's short batch: its configurations, run 0 and run 1 of each.
BATCHES = {"gaze": _gaze, "abcl": _abcl, "clic": _clic}
PACKAGES = pytest.mark.parametrize("package", experiments())


def _specs(package):
    return [(config, run) for config in BATCHES[package]() for run in (0, 1)]


@pytest.fixture(scope="module")
def batched():
    """Every chapter's batch trained once, on one thread (multithreaded kernels
    split their sums by batch size: then a batch agrees with its runs only to
    rounding, which the arm's and the learners' dynamics amplify)."""
    with one_thread():
        yield {p: CHAPTERS[chapter_of(p)].experiment.train(_specs(p), None) for p in BATCHES}


def chapter_of(package: str) -> int:
    return next(n for n, c in CHAPTERS.items() if c.package == package)


def _assert_equal(runs, others, specs):
    for (config, run), a, b in zip(specs, runs, others, strict=True):
        assert a.keys() == b.keys()
        for name in a:
            np.testing.assert_array_equal(a[name], b[name], err_msg=f"{config} run {run}: {name}")


def test_every_chapter_has_a_short_batch_here():
    assert set(BATCHES) == set(experiments())


def _parameters(function) -> list[tuple[str, str]]:
    """(name, kind) of each parameter of ``function``, the kinds as inspect names them."""
    return [(p.name, p.kind.name) for p in inspect.signature(function).parameters.values()]


PROFILE_ONLY = [("profile", "POSITIONAL_OR_KEYWORD")]


@PACKAGES
def test_the_experiment_is_one_object_with_the_contracts_fields(package):
    spec = CHAPTERS[chapter_of(package)]
    experiment = spec.experiment
    assert isinstance(experiment, Experiment)
    assert experiment.name == package and set(experiment.schedule) >= {"steps"}
    assert set(experiment.sizes) == set(PROFILES)
    assert all(isinstance(s, RunSizes) for s in experiment.sizes.values())
    assert set(experiment.claim_configs) == set(experiment.figures)
    thesis_figures = {f"{spec.number}.{n}" for n in spec.figures}
    assert {f.rstrip("AB") for f in experiment.figures} <= thesis_figures
    assert isinstance(experiment.weights, RunWeights) and experiment.weights.step_cost
    assert experiment.settings.__module__ == f"devrl.{package}.settings"
    watched = experiment.watch_config(SMOKE)
    assert watched["watch"] is True
    assert (watched, experiment.watched_run + 1) in experiment.book_configs(SMOKE)


@PACKAGES
def test_the_experiments_callables_have_the_contracts_signatures(package):
    experiment = CHAPTERS[chapter_of(package)].experiment
    # the configuration's name and the profile by position (their names are the
    # chapter's: a strategy in Chapter 3), any setting by keyword
    assert [kind for _, kind in _parameters(experiment.make_config)] == [
        "POSITIONAL_ONLY", "POSITIONAL_ONLY", "VAR_KEYWORD"]
    assert _parameters(experiment.results) == [
        ("profile", "POSITIONAL_OR_KEYWORD"), ("store", "POSITIONAL_OR_KEYWORD"),
        ("names", "POSITIONAL_OR_KEYWORD"), ("runs", "POSITIONAL_OR_KEYWORD"),
        ("overrides", "VAR_KEYWORD")]
    for function in (experiment.book_configs, experiment.claim_runs, experiment.watch_config):
        assert _parameters(function) == PROFILE_ONLY, function
    # a checkpointed experiment's trainer takes the checkpoint the store keeps for it
    resumable = [("checkpoint", "POSITIONAL_OR_KEYWORD")] if experiment.checkpointed else []
    assert _parameters(experiment.train) == [("specs", "POSITIONAL_OR_KEYWORD"),
                                             ("device", "POSITIONAL_OR_KEYWORD"), *resumable]
    for weigh in (experiment.weights.step_cost, experiment.weights.run_memory):
        assert _parameters(weigh) == [("config", "POSITIONAL_OR_KEYWORD")]


@PACKAGES
def test_the_experiment_computes_what_it_declares(package):
    """Its configurations at every profile carry that profile's steps; its claim
    runs name configurations it has."""
    experiment = CHAPTERS[chapter_of(package)].experiment
    for profile in PROFILES.values():
        for config, runs in experiment.book_configs(profile):
            assert runs >= 1 and config["steps"] >= experiment.sizes_at(profile).steps
        for claim in experiment.claim_runs(profile):
            for name in claim.names:
                experiment.make_config(name, profile, **dict(claim.overrides))


@PACKAGES
def test_the_notebook_opens_under_the_registrys_title(package):
    spec = CHAPTERS[chapter_of(package)]
    notebook = nbformat.read(REPO_ROOT / "notebooks" / spec.notebook, as_version=4)
    assert notebook.cells[0].source.startswith(f"# Chapter {spec.number} — {spec.title}\n")


def test_a_chapter_outside_the_registry_is_refused_by_name():
    with pytest.raises(ParameterError, match=r"chapter=5 is not allowed; choose one of: 2, 3, 4"):
        chapter(5)


@PACKAGES
def test_a_run_gives_the_same_numbers_alone_and_in_a_batch(package, batched):
    specs, train = _specs(package), CHAPTERS[chapter_of(package)].experiment.train
    with one_thread():
        alone = [train([spec], None)[0] for spec in specs]
    _assert_equal(alone, batched[package], specs)


@PACKAGES
def test_a_batch_mixing_schedules_is_refused(package):
    (config, run), *_ = _specs(package)
    other = dict(config, steps=config["steps"] * 2)
    with pytest.raises(ValueError, match=r"differ in \['steps'"):
        CHAPTERS[chapter_of(package)].experiment.train([(config, run), (other, run)], None)


class Killed(Exception):
    """Stands for the process being killed."""


@pytest.mark.parametrize("package", [c.package for c in CHAPTERS.values()
                                     if c.experiment.checkpointed])
def test_a_killed_batch_resumes_from_its_checkpoint_bit_for_bit(package, batched, tmp_path,
                                                                monkeypatch):
    """Saving after every log and killed at its second save (which says how many
    agent-steps it holds), then run again from the checkpoint: the numbers of the
    batch that was never interrupted."""
    saves = []

    class SavingThenKilled(Checkpointer):
        def __init__(self, path, every=0.0):
            super().__init__(path, 0.0)

        def save_if_due(self, batch):
            super().save_if_due(batch)
            saves.append(batch.done_steps * batch.R)
            if len(saves) == 2:
                raise Killed

    specs, train = _specs(package), CHAPTERS[chapter_of(package)].experiment.train
    path = tmp_path / "batch.pt"
    with one_thread():
        with monkeypatch.context() as patch:
            patch.setattr(runner, "Checkpointer", SavingThenKilled)
            with pytest.raises(Killed):
                train(specs, None, path)
        assert path.exists() and trained_before(path) == saves[-1] > saves[0] > 0
        _assert_equal(train(specs, None, path), batched[package], specs)


@pytest.fixture(scope="module")  # module scope: it skips before ``batched`` trains
def cuda():
    import torch

    if not torch.cuda.is_available():
        pytest.skip(f"no CUDA device here (torch {torch.__version__}, "
                    f"torch.cuda.is_available() is False): the GPU path runs where one is")


@pytest.mark.parametrize("package", [c.package for c in CHAPTERS.values()
                                     if c.experiment.device is None])
def test_a_batch_runs_unchanged_on_cuda(package, cuda, batched):
    """The batched programs on a GPU (``DEVRL_DEVICE=cuda``) give every curve of the
    CPU's batch, of the same shape and type, none infinite. (Not the same numbers:
    the GPU's kernels round otherwise, and learning amplifies it.)"""
    specs = _specs(package)
    on_gpu = CHAPTERS[chapter_of(package)].experiment.train(specs, "cuda")
    for (_, run), gpu, cpu in zip(specs, on_gpu, batched[package], strict=True):
        assert gpu.keys() == cpu.keys()
        for name in cpu:
            assert gpu[name].shape == cpu[name].shape and gpu[name].dtype == cpu[name].dtype
            assert not np.isinf(np.asarray(gpu[name], dtype=float)).any(), (run, name)
