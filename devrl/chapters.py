"""The book's chapters, declared once, for every module that needs them.

Every module that needs the list of chapters, a chapter's title, notebook,
experiment or figures reads it here.

Adding a chapter means writing its package (``devrl/<package>/`` with an
``experiments`` module that builds its :class:`devrl.runs.experiment.Experiment`
as ``EXPERIMENT``, and its claims,
figures and fingerprint modules), its notebook, and one entry of
:data:`CHAPTERS`.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from devrl.runs.profiles import PROFILE_ENV, get_profile
from devrl.runs.validation import check_choice

if TYPE_CHECKING:
    from devrl.runs.experiment import Experiment, RunSizes
    from devrl.runs.profiles import Profile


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
    #: The chapter's main findings, as its conclusion (§2.6, §3.4, §4.7) states them, each the
    #: start of the sentences of one or more of its claims (claims of one finding differ by a
    #: parameter in parentheses): what the book's answer, the scorecard and the page name
    #: first, chosen for their place in the thesis, never for their verdicts.
    findings: tuple[str, ...] = ()

    @property
    def notebook(self) -> str:
        """The chapter's notebook under ``notebooks/``."""
        return f"ch{self.number}_{self.package}.ipynb"

    @property
    def experiment(self) -> Experiment:
        """The chapter's experiment (``EXPERIMENT`` of its ``experiments`` module)."""
        return importlib.import_module(f"devrl.{self.package}.experiments").EXPERIMENT

    def sizes(self, profile: Profile) -> RunSizes:
        """The chapter's sizes in ``profile`` (its runs, steps, ...)."""
        return self.experiment.sizes_at(profile)

    def runs(self, profile: Profile) -> int:
        """The runs of each configuration at ``profile``."""
        return self.experiment.runs_at(profile)


CHAPTERS: dict[int, ChapterSpec] = {
    2: ChapterSpec(2, "gaze", "Novelty search and gaze following", "trials", "paper",
                   ("3", "4", "5", "6", "7"), ("3_planners",), (("sweeps", 5),),
                   ("the task is discovered faster with the tutor",
                    "the tutor's gaze leads to better policies",
                    "without reward, the tutor makes the task happen regularly",
                    "R = 0 reacts faster to the switch than R = 100")),
    3: ChapterSpec(3, "abcl", "Accuracy-based curriculum learning (ABCL)", "runs", "paper",
                   ("3", "4", "5"), ("3_evaluation",), (("n_cp", 10),),
                   ("RANDOM-ε beats the baseline", "ACTIVE-ε beats RANDOM-ε",
                    "ACTIVE-ε reaches a higher final accuracy",
                    "in the end ε = 0.02 is sampled almost exclusively")),
    4: ChapterSpec(4, "clic", "CLIC: Curriculum Learning and Imitation for Control", "seeds",
                   "paper", ("1", "2", "3", "4", "5", "6", "7"), (), (("hidden", [400, 300]),),
                   ("CLIC learns faster the more objects Bob acts on",
                    "CLIC follows the order of Bob's demonstrations",
                    "in E1, CLIC learns faster than CLIC-RND",
                    "CLIC imitates the uncontrollable O6 less than CLIC-RND",
                    "CLIC stops imitating O1 once it masters it")),
}


def chapter(number) -> ChapterSpec:
    """The chapter numbered ``number``.

    Any other value raises a clear error naming the book's chapters."""
    return CHAPTERS[check_choice("chapter", number, CHAPTERS)]


def experiments() -> tuple[str, ...]:
    """Every chapter's experiment, in chapter order."""
    return tuple(c.package for c in CHAPTERS.values())


def check_chapter(number) -> int:
    """``number`` if the book has that chapter; a clear error naming them otherwise."""
    return chapter(number).number


def resolve_profile(name, number: int) -> Profile:
    """The profile chapter ``number`` runs at.

    ``name`` if given, else ``$DEVRL_PROFILE``, else the chapter's committed
    profile (the registry's)."""
    spec = chapter(number)
    return get_profile(name or os.environ.get(PROFILE_ENV) or spec.profile)
