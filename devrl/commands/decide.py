"""The extra runs that would decide an open claim, planned, computed and used.

``python -m devrl decide CLAIM_ID`` reads the claim in ``claims.json``, takes the
number of runs its interval needs (:func:`devrl.verdicts.claims.runs_to_decide`, or
``--runs``), computes the missing seeds of every configuration of its figure
through the store (new run indices: no stored run is touched, each run's seed
is its index), records in the store's ``decided.json`` that the figure's claims
use that many runs, and regenerates the chapter. A chapter reads the record
through :func:`decided_results`: a figure's claims are then computed on all its
runs, the other figures' on the profile's.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from devrl import chapters
from devrl.runs.profiles import Profile, get_profile
from devrl.runs.progress import duration
from devrl.runs.store import ResultStore, RunResult
from devrl.runs.validation import ParameterError, check_int
from devrl.verdicts.claims import Claim
from devrl.verdicts.decided import claim_configs, record
from devrl.verdicts.power import runs_to_decide
from devrl.verdicts.records import read_claims


@dataclass
class Plan:
    """The runs that would decide one claim."""

    claim: Claim
    profile: Profile
    runs: int  # per configuration, after the new ones
    names: list[str]
    missing: int  # (configuration, run) pairs not stored yet
    cost_s: float | None  # their estimated wall time here

    def describe(self) -> str:
        cost = ("unknown (no stored run to estimate from)" if self.cost_s is None
                else f"≈ {duration(self.cost_s)} of one core")
        return (f"{self.claim.id}: {self.claim.verdict} on n = {self.claim.n}; {self.runs} runs "
                f"of each of {len(self.names)} configurations of Figure {self.claim.figure} at "
                f"{self.profile.name} ({', '.join(self.names)}): {self.missing} to compute, "
                f"{cost}")


def find_claim(claim_id: str, claims_path: Path) -> Claim:
    """The claim called ``claim_id`` in ``claims_path``, or an error naming the nearest ids."""
    claims = read_claims(claims_path)
    for claim in claims:
        if claim.id == claim_id:
            return claim
    near = [c.id for c in claims if c.id.startswith(claim_id.split("-")[0] + "-")]
    raise ParameterError(f"claim={claim_id!r} is not in {claims_path}"
                         + (f"; that figure's: {', '.join(near)}" if near else ""))


def plan(claim: Claim, runs: int | None, profile: str | None, store: ResultStore) -> Plan:
    """What deciding ``claim`` takes: ``runs`` per configuration of its figure, at ``profile``.

    ``runs`` defaults to what its interval needs, ``profile`` to the claim's."""
    at = get_profile(profile or claim.profile)
    if runs is None:
        needed = runs_to_decide(claim)
        if np.isnan(needed):
            raise ParameterError(f"claim {claim.id} is {claim.verdict}: no number of runs to "
                                 "decide it; give --runs")
        if np.isinf(needed):
            raise ParameterError(f"claim {claim.id}: no feasible number of runs decides it at "
                                 "its observed effect; give --runs to add some anyway")
        runs = int(needed)
    runs = check_int("runs", runs, low=chapters.chapter(claim.chapter).runs(at) + 1)
    experiment = chapters.chapter(claim.chapter).experiment
    names = claim_configs(claim.chapter, claim.figure)
    configs = [experiment.make_config(name, at) for name in names]
    found = [store.stored(experiment, at.name, c, r) for c in configs for r in range(runs)]
    stored = [f for f in found if isinstance(f, RunResult)]
    missing = len(found) - len(stored)
    walls = [r.record["wall_time_s"] for r in stored]
    cost = float(np.mean(walls)) * missing if walls else None
    return Plan(claim, at, runs, names, missing, cost)


def execute(plan: Plan, store: ResultStore) -> None:
    """Compute the plan's missing runs and record that its figure's claims use them.

    Resumable: each batch is stored as it ends."""
    experiment = chapters.chapter(plan.claim.chapter).experiment
    experiment.results(plan.profile, store, names=plan.names, runs=plan.runs)
    record(store.root, plan.claim.chapter, plan.profile.name, plan.claim.figure, plan.runs)


def main(claim_id: str, runs: int | None, profile: str | None, results, jobs: int | None,
         dry_run: bool, no_regenerate: bool) -> int:
    """``python -m devrl decide``: decide a claim with more runs, then regenerate its chapter.

    It plans (and unless ``dry_run`` computes) the runs that would decide the claim."""
    from devrl.book.build import Source, regenerate
    from devrl.runs.executors import worker_processes
    from devrl.runs.provenance import REPO_ROOT
    from devrl.runs.store import ResultStore

    claim = find_claim(claim_id, REPO_ROOT / "claims.json")
    planned = plan(claim, runs, profile, ResultStore(results))
    print(planned.describe(), flush=True)
    if dry_run:
        return 0
    store = ResultStore(results, executor=worker_processes(jobs))  # checked before any compute
    store.check_writable()
    execute(planned, store)
    if no_regenerate:
        return 0
    return 1 if regenerate(planned.profile.name, [claim.chapter], None, Source(results)) else 0
