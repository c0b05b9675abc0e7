"""The book's chapters, declared once: every module that needs the list of
chapters, a chapter's title, notebook, experiment or figures reads it here.

Adding a chapter means writing its package (``devrl/<package>/`` with an
``experiments`` module that satisfies :class:`Experiment`, and its claims,
figures and fingerprint modules), its notebook, and one entry of
:data:`CHAPTERS`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from devrl.runs.validation import check_choice

if TYPE_CHECKING:
    from devrl.runs.weights import RunWeights


@runtime_checkable
class Experiment(Protocol):
    """What a chapter's ``devrl/<package>/experiments.py`` provides to the
    runner, the store, the status, the animation and the fingerprints."""

    #: The store's name for the experiment's runs (``results/<EXPERIMENT>/``).
    EXPERIMENT: str
    #: The numerics version: bumped when the numbers its code computes move.
    NUMERICS: int
    #: The settings the runs of one batch must share.
    SCHEDULE: tuple
    #: Whether a batch keeps a checkpoint in the store (resumable).
    CHECKPOINTED: bool
    #: The device its runs train on ("cpu"), None for the machine's default.
    DEVICE: str | None
    #: The figures of the chapter, each with the configurations it shows.
    FIGURES: dict
    #: The configuration the chapter's animation replays, and which run of it.
    WATCHED: str
    WATCHED_RUN: int

    def train(self, specs, device, *args): ...

    # One agent-step of ``config`` relative to the chapter's default runs: what the
    # executors split batches by and the estimates scale by.
    def step_cost(self, config: dict) -> float: ...

    # The bytes one run of ``config`` holds while its batch trains (measured): what
    # the executors cut a batch by where its runs would not fit in memory.
    def run_memory(self, config: dict) -> float: ...

    #: The two above, as the store and the executors take them.
    WEIGHTS: RunWeights

    def book_configs(self, profile) -> list[tuple[dict, int]]: ...

    # Every set of runs a claim of the chapter reads at ``profile`` (not the
    # sensitivity table's): what fresh seeds confirm (:mod:`devrl.runs.fresh`).
    def claim_runs(self, profile) -> list[ClaimRuns]: ...

    def watch_config(self, profile) -> dict: ...

    def make_config(self, name: str, profile, **overrides) -> dict: ...

    def results(self, profile, store=None, names=..., runs=None, **overrides) -> dict: ...


@dataclass(frozen=True)
class ClaimRuns:
    """Configurations whose claims read ``runs`` runs each (indices 0 … runs − 1),
    with the settings they share beside their names (e.g. another planner)."""

    names: tuple[str, ...]
    runs: int
    overrides: tuple[tuple[str, object], ...] = ()


@dataclass(frozen=True)
class ChapterSpec:
    """One chapter of the book."""

    number: int
    #: The chapter's package under ``devrl/`` (also its experiment's name).
    package: str
    #: The page's title (its notebook's heading after "Chapter N —"), the
    #: scorecard's too.
    title: str
    #: The page's word for the runs of one configuration: the thesis' own
    #: ("trials" in §2.4, "runs" in §3.4, "seeds" in §4.5).
    run_word: str
    #: The profile the chapter's committed results are computed at.
    profile: str
    #: The thesis figures the page regenerates (``fig<chapter>_<n>``), then the
    #: page's own (the planner comparison, the evaluation measure).
    figures: tuple[str, ...]
    extra_figures: tuple[str, ...] = ()
    #: A setting of the chapter's Deviations table at its other value: the example
    #: each figure's rerun command gives (``python -m devrl figure``).
    example_setting: tuple = ()

    @property
    def notebook(self) -> str:
        """The chapter's notebook under ``notebooks/``."""
        return f"ch{self.number}_{self.package}.ipynb"

    @property
    def experiment(self) -> ModuleType:
        """The chapter's experiments module (:class:`Experiment`)."""
        return importlib.import_module(f"devrl.{self.package}.experiments")

    def sizes(self, profile):
        """The chapter's sizes in ``profile`` (its runs, steps, ...)."""
        return getattr(profile, self.package)

    def runs(self, profile) -> int:
        """The runs of each configuration at ``profile``."""
        return self.sizes(profile).runs


CHAPTERS: dict[int, ChapterSpec] = {
    2: ChapterSpec(2, "gaze", "Novelty search and gaze following", "trials", "paper",
                   ("3", "4", "5", "6", "7"), ("3_planners",), (("sweeps", 5),)),
    3: ChapterSpec(3, "abcl", "Accuracy-based curriculum learning (ABCL)", "runs", "paper",
                   ("3", "4", "5"), ("3_evaluation",), (("n_cp", 10),)),
    4: ChapterSpec(4, "clic", "CLIC: Curriculum Learning and Imitation for Control", "seeds",
                   "paper", ("1", "2", "3", "4", "5", "6", "7"), (), (("hidden", [400, 300]),)),
}


def chapter(number) -> ChapterSpec:
    """The chapter numbered ``number``; a clear error naming the book's chapters
    for any other value."""
    return CHAPTERS[check_choice("chapter", number, CHAPTERS)]


def experiments() -> tuple[str, ...]:
    """Every chapter's experiment, in chapter order."""
    return tuple(c.package for c in CHAPTERS.values())
