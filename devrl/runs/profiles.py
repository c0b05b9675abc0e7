"""The three run sizes of the book, defined once.

``smoke`` checks that everything runs (CI, seconds to minutes), ``small`` is the
laptop-sized check (a few hours of one core a chapter; Chapter 3's runs end before
the thesis' time points, so its claims are not testable there), ``paper`` is the
thesis protocol (its seeds, trials and steps). A notebook takes
only the profile's name and derives every size from it.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

from devrl import chapters
from devrl.runs.validation import ParameterError, check_choice, check_int

#: Environment variable overriding the default profile of every chapter.
PROFILE_ENV = "DEVRL_PROFILE"


@dataclass(frozen=True)
class GazeSizes:
    """Chapter 2 (§2.4.1): trials per configuration and real steps per trial."""

    runs: int  # trials per configuration (the thesis' word in §2.4)
    steps: int
    switch_steps: int  # steps after the MATCHING -> OPPOSITE switch (Figure 2.7)
    planner_runs: int  # trials of the UCT vs value-iteration comparison


@dataclass(frozen=True)
class AbclSizes:
    """Chapter 3 (§3.3): independent runs per strategy and DDPG training steps."""

    runs: int
    steps: int
    log_every: int  # evaluation / curriculum test period (1000 in the thesis)
    warmup: int  # updates start once more than this many transitions are stored (192)


@dataclass(frozen=True)
class ClicSizes:
    """Chapter 4 (§4.5): seeds per configuration and learner steps."""

    runs: int  # seeds per configuration (the thesis' word in §4.5)
    steps: int
    log_every: int  # 2000 in the code
    warmup: int  # transitions stored before the first update (10,000 in the code)
    demo_every: int  # F_demo, Bob's demonstration period (5000)


@dataclass(frozen=True)
class Profile:
    """One size of the whole book: every chapter's sizes under one name."""

    name: str
    gaze: GazeSizes
    abcl: AbclSizes
    clic: ClicSizes

    def __post_init__(self):
        for sizes in (self.gaze, self.abcl, self.clic):
            for field in dataclasses.fields(sizes):
                check_int(f"{self.name}.{type(sizes).__name__}.{field.name}",
                          getattr(sizes, field.name), low=1)
        for sizes in (self.abcl, self.clic):
            if sizes.steps < sizes.log_every:
                raise ParameterError(f"{self.name}.{type(sizes).__name__}.steps={sizes.steps} is "
                                     f"below its log_every={sizes.log_every}: a run would log nothing")


PROFILES: dict[str, Profile] = {
    "smoke": Profile(
        "smoke",
        GazeSizes(runs=2, steps=40, switch_steps=40, planner_runs=2),
        AbclSizes(runs=2, steps=600, log_every=200, warmup=64),
        ClicSizes(runs=2, steps=2_000, log_every=500, warmup=256, demo_every=1_000),
    ),
    "small": Profile(
        "small",
        GazeSizes(runs=5, steps=800, switch_steps=2_000, planner_runs=3),
        AbclSizes(runs=4, steps=100_000, log_every=1_000, warmup=192),
        ClicSizes(runs=10, steps=150_000, log_every=2_000, warmup=10_000, demo_every=5_000),
    ),
    "paper": Profile(
        "paper",
        GazeSizes(runs=30, steps=800, switch_steps=2_000, planner_runs=10),
        AbclSizes(runs=10, steps=500_000, log_every=1_000, warmup=192),
        ClicSizes(runs=10, steps=500_000, log_every=2_000, warmup=10_000, demo_every=5_000),
    ),
}



def get_profile(name) -> Profile:
    """Return the profile called ``name``, or raise naming the allowed ones."""
    return PROFILES[check_choice("profile", name, PROFILES)]


def resolve_profile(name, chapter: int) -> Profile:
    """The profile a chapter runs at: ``name`` if given, else ``$DEVRL_PROFILE``,
    else the chapter's default."""
    if name is None:
        # the committed profile (the registry's) unless DEVRL_PROFILE says otherwise
        name = os.environ.get(PROFILE_ENV) or chapters.chapter(chapter).profile
    else:
        chapters.chapter(chapter)
    return get_profile(name)


def check_chapter(chapter) -> int:
    """Return ``chapter`` if the book has it."""
    return chapters.chapter(chapter).number


__all__ = ["ParameterError", "Profile", "PROFILES", "get_profile", "resolve_profile",
           "check_chapter", "GazeSizes", "AbclSizes", "ClicSizes"]
