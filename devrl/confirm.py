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

import os
from dataclasses import dataclass

import numpy as np

from devrl import chapters
from devrl.chapters import ClaimRuns
from devrl.profiles import Profile, get_profile
from devrl.status import duration
from devrl.store import ResultStore, RunResult


@dataclass(frozen=True)
class FreshRuns:
    """One set of a chapter's claim runs and its fresh runs: indices
    ``claim.runs … 2 · claim.runs − 1`` of the same configurations."""

    chapter: int
    claim: ClaimRuns

    @property
    def indices(self) -> range:
        return range(self.claim.runs, 2 * self.claim.runs)

    def configs(self, profile: Profile) -> list[dict]:
        module = chapters.chapter(self.chapter).experiment
        return [module.make_config(name, profile, **dict(self.claim.overrides))
                for name in self.claim.names]

    def stored(self, profile: Profile, store: ResultStore) -> list[RunResult | None]:
        """Each fresh (configuration, run) as stored, None where not (yet) servable."""
        found = [store.read(*self._key(profile, config), run)
                 for config in self.configs(profile) for run in self.indices]
        return [f if isinstance(f, RunResult) else None for f in found]

    def compute(self, profile: Profile, store: ResultStore) -> dict[str, list]:
        """The book's and the fresh runs, the missing ones computed (resumable)."""
        module = chapters.chapter(self.chapter).experiment
        return module.results(profile, store, names=list(self.claim.names),
                              runs=2 * self.claim.runs, **dict(self.claim.overrides))

    def describe(self, profile: Profile, store: ResultStore) -> str:
        stored = self.stored(profile, store)
        missing = sum(s is None for s in stored)
        walls = [s.record["wall_time_s"] for s in stored if s is not None]
        book = [store.read(*self._key(profile, c), r) for c in self.configs(profile)
                for r in range(self.claim.runs)]
        walls += [b.record["wall_time_s"] for b in book if isinstance(b, RunResult)]
        cost = f", ≈ {duration(float(np.mean(walls)) * missing)} of one core" if walls else ""
        extra = "".join(f" ({k} = {v})" for k, v in self.claim.overrides)
        return (f"Chapter {self.chapter}: runs {self.indices.start}–{self.indices.stop - 1} of "
                f"{len(self.claim.names)} configurations{extra}: {len(stored) - missing} stored, "
                f"{missing} to compute{cost}")

    def _key(self, profile: Profile, config: dict) -> tuple:
        module = chapters.chapter(self.chapter).experiment
        return module.EXPERIMENT, profile.name, config, module.NUMERICS


def fresh_runs(chapter: int, profile: Profile) -> list[FreshRuns]:
    """Every set of fresh runs of ``chapter`` at ``profile``."""
    module = chapters.chapter(chapter).experiment
    return [FreshRuns(chapter, claim) for claim in module.claim_runs(profile)]


def main(numbers, profile: str | None, results, jobs: int | None, dry_run: bool) -> int:
    """``python -m devrl confirm``: print (and unless ``dry_run`` compute) the fresh
    runs of the chapters ``numbers`` (default: every chapter), each at its profile
    (or ``profile``)."""
    from devrl.executors import EXECUTOR_ENV, JOBS_ENV, ProcessExecutor

    store = ResultStore(results)
    specs = [chapters.chapter(n) for n in (numbers or chapters.CHAPTERS)]
    plans = [(get_profile(profile or spec.profile), fresh)
             for spec in specs for fresh in fresh_runs(spec.number, get_profile(
                 profile or spec.profile))]
    for at, fresh in plans:
        print(fresh.describe(at, store), flush=True)
    if dry_run:
        return 0
    store.check_writable()
    workers = ProcessExecutor(jobs).jobs  # checked before any compute
    os.environ.setdefault(EXECUTOR_ENV, "processes")  # the chapters' results() compute there
    os.environ[JOBS_ENV] = str(workers)
    for at, fresh in plans:
        fresh.compute(at, store)
        print(fresh.describe(at, store), flush=True)
    return 0


def judge_frozen(numbers, profile: str | None, results) -> int:
    """``python -m devrl confirm --frozen``: for each chapter (default: every one)
    whose fresh runs are all stored, its claims on them as the analysis frozen when
    they started judges them (:func:`devrl.confirmation.frozen_claims`), written to
    ``claims/fresh/ch<N>.frozen.json`` for its page's list of changes since."""
    import json
    from pathlib import Path

    from devrl.confirmation import FROZEN_AT, fresh_files, fresh_stored, frozen_claims
    from devrl.provenance import REPO_ROOT

    store = ResultStore(results)
    for spec in [chapters.chapter(n) for n in (numbers or chapters.CHAPTERS)]:
        at = get_profile(profile or spec.profile)
        if not fresh_stored(spec.number, at, store):
            print(f"Chapter {spec.number}: fresh runs not all stored; nothing judged")
            continue
        found = frozen_claims(spec.number, at, Path(store.root).resolve(), FROZEN_AT)
        path = fresh_files(REPO_ROOT / "claims", spec.number)[2]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(found, indent=1, ensure_ascii=False) + "\n")
        print(f"Chapter {spec.number}: {len(found)} claims judged at {FROZEN_AT} → {path}")
    return 0
