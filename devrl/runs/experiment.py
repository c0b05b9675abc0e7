"""An experiment: one chapter's runs, built once in its ``experiments.py`` (:class:`Experiment`).

It holds the runs as the store, the executors, the status, the animation and
the fingerprints see them."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from devrl.runs.validation import ParameterError, check_choice, check_int
from devrl.runs.weights import UNWEIGHTED, RunWeights

if TYPE_CHECKING:
    from devrl.runs.profiles import Profile

#: ``train([(config, run), ...], device, checkpoint=None) -> one dict of curves
#: per pair``: the (config, run) pairs trained as one batched program.
TrainFn = Callable[..., list]


@dataclass(frozen=True)
class RunSizes:
    """The sizes of one chapter's runs at one profile.

    Each chapter extends it with its own (its steps, logging period, ...): every
    field a positive integer, and ``steps`` at least ``log_every`` where a chapter
    logs."""

    runs: int  # runs of each configuration (trials, runs or seeds: the thesis' word)
    steps: int

    def __post_init__(self):
        name = type(self).__name__
        for field in dataclasses.fields(self):
            check_int(f"{name}.{field.name}", getattr(self, field.name), low=1)
        log_every = getattr(self, "log_every", None)
        if log_every is not None and self.steps < log_every:
            raise ParameterError(f"{name}.steps={self.steps} is below its "
                                 f"log_every={log_every}: a run would log nothing")


@dataclass(frozen=True)
class ClaimRuns:
    """Configurations whose claims read ``runs`` runs each (indices 0 … runs − 1).

    ``overrides`` holds the settings they share beside their names (e.g. another
    planner)."""

    names: tuple[str, ...]
    runs: int
    overrides: tuple[tuple[str, object], ...] = ()


class MakeConfig(Protocol):
    def __call__(self, name: str, profile: Profile, /, **overrides: Any) -> dict: ...


class Results(Protocol):
    def __call__(self, profile: Profile, store: Any = None, names: Sequence[str] | None = None,
                 runs: int | None = None, **overrides: Any) -> dict[str, list]: ...


@dataclass(frozen=True, kw_only=True, eq=False)
class Computation:
    """What the store needs to key, batch and compute an experiment's runs.

    :meth:`devrl.runs.store.ResultStore.runs` reads it."""

    #: The store's name for the runs (``results/<name>/``).
    name: str
    #: The numerics version, part of every run's key: bumped when the numbers its
    #: code computes move (:mod:`devrl.runs.fingerprint`).
    numerics: int
    #: The batched trainer (:data:`TrainFn`).
    train: TrainFn
    #: The settings the runs of one batch must share.
    schedule: tuple[str, ...] = ()
    #: Whether a batch keeps a checkpoint in the store (resumable).
    checkpointed: bool = False
    #: The device its runs train on ("cpu"), None for the machine's default.
    device: str | None = None
    #: What the executors weigh its runs by (an agent-step's cost, a run's bytes).
    weights: RunWeights = UNWEIGHTED


@dataclass(frozen=True, kw_only=True, eq=False)
class Experiment(Computation):
    """One chapter's runs, declared once in its ``experiments.py``.

    It holds what the store computes (:class:`Computation`), its sizes at each
    profile, its figures and the functions that name its configurations.

    ``make_config`` builds every config from a configuration's name and a
    profile, so the chapter's package and one registry entry are all a new
    chapter adds.
    """

    #: The settings dataclass its configurations' options come from (:mod:`devrl.learning.settings`).
    settings: type
    #: The chapter's run sizes at each profile of the book, by profile name.
    sizes: Mapping[str, RunSizes]
    #: The figures of the chapter, each with the configurations it plots.
    figures: Mapping[str, Sequence[str]]
    #: The configurations each figure's claims compare (a figure's own, or more).
    claim_configs: Mapping[str, Sequence[str]]
    #: ``make_config(name, profile, **overrides)``: a configuration's full settings.
    make_config: MakeConfig
    #: ``results(profile, store, names, runs, **overrides)``: ``{name: runs}``, computed if missing.
    results: Results
    #: Every configuration the chapter shows at a profile, with its number of runs.
    book_configs: Callable[[Profile], list[tuple[dict, int]]]
    #: Every set of runs a claim reads at a profile (what fresh seeds confirm).
    claim_runs: Callable[[Profile], list[ClaimRuns]]
    #: The configuration the chapter's animation replays at a profile, and which run of it.
    watch_config: Callable[[Profile], dict]
    watched: str
    watched_run: int

    def sizes_at(self, profile: Profile) -> Any:
        """The chapter's run sizes at ``profile`` (its own dataclass of them)."""
        return (profile.sizes_of(self.name)
                or self.sizes[check_choice("profile", profile.name, self.sizes)])

    def resized(self, profile: Profile, name: str | None = None, **sizes: int) -> Profile:
        """``profile`` with some of this chapter's run sizes replaced, checked as the chapter's own are.

        For a test's or a fingerprint's short runs."""
        return profile.with_sizes(self.name, dataclasses.replace(self.sizes_at(profile), **sizes),
                                  name)

    def runs_at(self, profile: Profile) -> int:
        """The runs of each configuration at ``profile``."""
        return self.sizes_at(profile).runs
