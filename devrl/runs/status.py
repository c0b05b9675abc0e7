"""What the store holds for a chapter at a profile, before anything runs.

For every run the chapter's page shows (``book_configs`` of its experiment):
stored (served as it is), stale (absent for the current numerics version but
stored for another one: a bump made it stale), corrupt (stored but unusable,
see :class:`devrl.runs.store.Corrupt`) or missing; and how long computing what is
not stored would take, from the wall times of the experiment's stored records.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from devrl import chapters
from devrl.runs import leases
from devrl.runs.experiment import Computation
from devrl.runs.profiles import Profile, get_profile
from devrl.runs.progress import duration
from devrl.runs.provenance import stable_hash
from devrl.runs.store import DEFAULT_ROOT, Corrupt, ResultStore, RunResult


@dataclass
class ChapterStatus:
    """The runs of one chapter at one profile, as the store holds them."""

    chapter: int
    experiment: str
    profile: str
    runs: int = 0
    stored: int = 0
    #: The provenance records of the stored runs.
    records: list[dict] = field(default_factory=list)
    stale: int = 0
    corrupt: list[Corrupt] = field(default_factory=list)
    #: Seconds the runs to compute would take, per device type they were estimated for.
    estimate: dict[str, float] = field(default_factory=dict)
    basis: str = ""
    #: The fresh runs that confirm the claims (:mod:`devrl.runs.fresh`): stored, in all.
    fresh: tuple[int, int] = (0, 0)
    #: Missing runs another live process is computing, counted by who it is.
    computing: dict[str, int] = field(default_factory=dict)

    @property
    def to_compute(self) -> int:
        return self.runs - self.stored

    def summary(self, jobs: int = 1) -> str:
        """One line (and one per corrupt run) saying what is stored and what computing the rest takes.

        ``jobs``: the worker processes that would compute what is missing, whose
        wall time is the estimate shared among them at best (among no more of
        them than there are runs)."""
        counts = (f"chapter {self.chapter} ({self.experiment}) at {self.profile}: {self.runs} runs, "
                  f"{self.stored} stored, {self.stale} stale, {len(self.corrupt)} corrupt, "
                  f"{self.to_compute - self.stale - len(self.corrupt)} never computed")
        if self.fresh[1]:
            counts += (f"; fresh runs {self.fresh[0]} of {self.fresh[1]} stored "
                       "(python -m devrl confirm)")
        counts += "".join(f"; {n} being computed by {who}" for who, n in self.computing.items())
        if not self.to_compute:
            return counts + ": nothing to compute"
        if not self.estimate:
            when = "time unknown (no stored run of this experiment to estimate from)"
        else:
            when = ", ".join(f"≈ {duration(s, minute_digits=0)} on {device}"
                             + (f" (≈ {duration(s / min(jobs, self.to_compute), minute_digits=0)}"
                                f" with {jobs} jobs)" if jobs > 1 else "")
                             for device, s in self.estimate.items())
            when += f" ({self.basis})"
        lines = [f"{counts}: {self.to_compute} to compute, {when}"]
        lines += [f"  corrupt: {c}" for c in self.corrupt]
        return "\n".join(lines)


def survey(chapter: int, profile: Profile, store: ResultStore) -> ChapterStatus:
    """The chapter's runs at ``profile`` in ``store``; reads files, computes nothing."""
    experiment = chapters.chapter(chapter).experiment
    status = ChapterStatus(chapter, experiment.name, profile.name)
    to_compute = []
    for config, runs in experiment.book_configs(profile):
        others = store.other_versions(experiment.name, profile.name, config, experiment.numerics)
        for run in range(runs):
            status.runs += 1
            found = store.stored(experiment, profile.name, config, run)
            if isinstance(found, RunResult):
                status.stored += 1
                status.records.append(found.record)
                continue
            to_compute.append(config)
            lease = leases.holder(leases.lease_path(
                store.config_dir(experiment.name, profile.name, config, experiment.numerics)
                / f"run_{run}.json"))
            if lease is not None:
                status.computing[lease.describe()] = status.computing.get(lease.describe(), 0) + 1
            if isinstance(found, Corrupt):
                status.corrupt.append(found)
            elif any((d / f"run_{run}.json").exists() for d in others):
                status.stale += 1
    from devrl.runs.fresh import fresh_runs

    fresh = [found for f in fresh_runs(chapter, profile) for found in f.stored(profile, store)]
    status.fresh = (sum(f is not None for f in fresh), len(fresh))
    if to_compute:
        cost = estimate(store, experiment, profile.name, to_compute)
        status.estimate, status.basis = cost.seconds, cost.basis
    return status


def _rate(record: dict) -> tuple[int, float] | None:
    """(runs in its batch, seconds per agent-step) of a stored record.

    None for a resumed run whose record kept its last process only (its time is
    partial)."""
    if record.get("resumed") and "compute_time_s" not in record:
        return None
    batch = record.get("runs_in_batch", 1)
    seconds = record.get("compute_time_s", record["wall_time_s"]) * batch
    return batch, seconds / (record["config"]["steps"] * batch)


class _Rate(NamedTuple):
    """A stored run's record as an estimate reads it."""

    path: Path
    config_hash: str
    profile: str
    batch: int  # runs in its batch
    seconds: float  # per agent-step, per unit of its ``step_cost``


def _records(folder: Path, step_cost) -> dict[str, list[_Rate]]:
    """Per device type, the :class:`_Rate` of every readable record under ``folder``.

    ``folder`` is an experiment's store."""
    records = defaultdict(list)
    for path in folder.glob("*/*/run_*.json"):
        try:
            r = json.loads(path.read_text())
            rate, device = _rate(r), r["device"]["type"]
        except (OSError, ValueError, KeyError, TypeError, ZeroDivisionError):
            continue  # a corrupt record tells no time
        if rate is not None:
            batch, seconds = rate
            records[device].append(_Rate(path, r["config_hash"], r["profile"], batch,
                                         seconds / step_cost(r["config"])))
    return records


class TimeEstimate(NamedTuple):
    """What :func:`estimate` found: seconds per device type, and where they come from.

    The sentence saying what they come from (``basis``), whose records gave them
    (``source``): "stored" (the store's own), "committed" (the committed store's)
    or "stored and committed", and whether every configuration's rate came from
    runs of that same configuration (``matched``; else from other runs, scaled by
    the two's cost of an agent-step)."""

    seconds: dict
    basis: str
    source: str
    matched: bool = False


def _same_cost(config: dict) -> float:
    return 1.0


def estimate(store: ResultStore, experiment: Computation, profile: str,
             configs: list[dict]) -> TimeEstimate:
    """Seconds to compute one run of each of ``configs`` (as one batch), per device type.

    They come from the experiment's records (any numerics version): each
    configuration's rate from the nearest kind of record, of the same
    configuration, else of the profile's runs, else of any, the store's own
    before the committed store's at each (so a store holding a few smoke runs
    still takes a paper run's rate from its committed record); among them, the
    seconds per agent-step of the batches nearest in size to this one (a one-run
    batch pays its start-up alone), times the steps to compute. A rate measured
    on another configuration is scaled by the two's ``step_cost`` (the
    experiment's: a wider network's agent-step is dearer)."""
    step_cost = experiment.weights.step_cost or _same_cost
    own = _records(store.root / experiment.name, step_cost)
    committed = DEFAULT_ROOT / experiment.name
    theirs = ({} if committed.resolve() == (store.root / experiment.name).resolve()
              else _records(committed, step_cost))
    size = len(configs)
    totals: dict[str, float] = {}
    used: set = set()
    read: set = set()
    matched = bool(configs)
    for device in sorted(set(own) | set(theirs)):
        sources = (("stored", own.get(device, [])), ("committed", theirs.get(device, [])))
        total = 0.0
        for config in configs:
            key = stable_hash(config)
            source, found = _nearest_kind(sources, key, profile)
            matched = matched and found[0].config_hash == key
            used.add(source)
            nearest = min(abs(np.log(r.batch / size)) for r in found)
            rows = [r for r in found if abs(np.log(r.batch / size)) == nearest]
            read.update(r.path for r in rows)
            total += float(np.mean([r.seconds for r in rows])) * step_cost(config) * config["steps"]
        totals[device] = total
    source = " and ".join(s for s in ("stored", "committed") if s in used) or "stored"
    return TimeEstimate(totals, f"from the agent-step rates of {len(read)} {source} {experiment.name} "
                                f"runs, in batches nearest to {size} runs", source,
                        matched and bool(totals))


def _nearest_kind(sources, key: str, profile: str) -> tuple[str, list]:
    """(source, its records) of the first non-empty kind of record.

    The kinds, in order: of the configuration ``key``, of ``profile``, of any; the
    first source first at each."""
    kinds = (lambda r: r.config_hash == key, lambda r: r.profile == profile, lambda r: True)
    for matches in kinds:
        for source, rows in sources:
            found = [r for r in rows if matches(r)]
            if found:
                return source, found
    raise ValueError("no record to estimate from")  # callers pass a device that has some


def cost_per_run(profiles: dict[int, str], store) -> dict[int, float]:
    """Each chapter's median wall time per stored run at its profile (seconds).

    It gives the scorecard's cost of the runs an open claim needs: the median,
    because a few costly sensitivity runs (the code's 400 × 300 network costs
    ≈ 25 times the thesis' width) would otherwise set the price of the book's
    own runs."""
    import statistics


    costs = {}
    for chapter, profile in profiles.items():
        records = survey(chapter, get_profile(profile), store).records
        if records:
            costs[chapter] = statistics.median(r["wall_time_s"] for r in records)
    return costs
