"""Fresh seeds: every run a claim reads, again, on run indices the book never used.

The book's claims read runs ``0 … n − 1`` of their configurations
(:func:`Experiment.claim_runs`). Their confirmation reads runs ``n … 2n − 1``
of the same configurations, computed through the store as ``decide`` adds runs
(new indices, each run's seed its index), so no stored run is touched and the
book's runs with the fresh ones are simply more seeds of the same thing. The
analysis that judges them is the one committed when they started
(the commit their records name). The sensitivity table's deviations are not
confirmed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from devrl import chapters
from devrl.runs.experiment import ClaimRuns
from devrl.runs.profiles import Profile
from devrl.runs.progress import duration
from devrl.runs.store import ResultStore, RunResult


@dataclass(frozen=True)
class FreshRuns:
    """One set of a chapter's claim runs and its fresh runs.

    The fresh runs are indices ``claim.runs … 2 · claim.runs − 1`` of the same
    configurations."""

    chapter: int
    claim: ClaimRuns

    @property
    def indices(self) -> range:
        return range(self.claim.runs, 2 * self.claim.runs)

    def configs(self, profile: Profile) -> list[dict]:
        experiment = chapters.chapter(self.chapter).experiment
        return [experiment.make_config(name, profile, **dict(self.claim.overrides))
                for name in self.claim.names]

    def stored(self, profile: Profile, store: ResultStore) -> list[RunResult | None]:
        """Each fresh (configuration, run) as stored, None where not (yet) servable."""
        experiment = chapters.chapter(self.chapter).experiment
        found = [store.stored(experiment, profile.name, config, run)
                 for config in self.configs(profile) for run in self.indices]
        return [f if isinstance(f, RunResult) else None for f in found]

    def compute(self, profile: Profile, store: ResultStore) -> dict[str, list]:
        """The book's and the fresh runs, the missing ones computed (resumable)."""
        experiment = chapters.chapter(self.chapter).experiment
        return experiment.results(profile, store, names=list(self.claim.names),
                              runs=2 * self.claim.runs, **dict(self.claim.overrides))

    def describe(self, profile: Profile, store: ResultStore) -> str:
        stored = self.stored(profile, store)
        missing = sum(s is None for s in stored)
        walls = [s.record["wall_time_s"] for s in stored if s is not None]
        experiment = chapters.chapter(self.chapter).experiment
        book = [store.stored(experiment, profile.name, c, r) for c in self.configs(profile)
                for r in range(self.claim.runs)]
        walls += [b.record["wall_time_s"] for b in book if isinstance(b, RunResult)]
        cost = f", ≈ {duration(float(np.mean(walls)) * missing)} of one core" if walls else ""
        extra = "".join(f" ({k} = {v})" for k, v in self.claim.overrides)
        return (f"Chapter {self.chapter}: runs {self.indices.start}–{self.indices.stop - 1} of "
                f"{len(self.claim.names)} configurations{extra}: {len(stored) - missing} stored, "
                f"{missing} to compute{cost}")

def fresh_runs(chapter: int, profile: Profile) -> list[FreshRuns]:
    """Every set of fresh runs of ``chapter`` at ``profile``."""
    experiment = chapters.chapter(chapter).experiment
    return [FreshRuns(chapter, claim) for claim in experiment.claim_runs(profile)]
