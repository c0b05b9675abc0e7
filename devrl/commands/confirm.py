"""``python -m devrl confirm``: compute the fresh runs and judge them by the frozen analysis.

The fresh runs are those of :mod:`devrl.runs.fresh`.
"""

from __future__ import annotations

from devrl import chapters
from devrl.runs.fresh import fresh_runs
from devrl.runs.profiles import get_profile
from devrl.runs.store import ResultStore


def main(numbers, profile: str | None, results, jobs: int | None, dry_run: bool) -> int:
    """``python -m devrl confirm``: print (and unless ``dry_run`` compute) the chapters' fresh runs.

    The chapters are ``numbers`` (default: every chapter), each at its profile (or
    ``profile``)."""
    from devrl.runs.executors import worker_processes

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
    store = ResultStore(results, executor=worker_processes(jobs))  # checked before any compute
    for at, fresh in plans:
        fresh.compute(at, store)
        print(fresh.describe(at, store), flush=True)
    return 0


def judge_frozen(numbers, profile: str | None, results) -> int:
    """``python -m devrl confirm --frozen``: each chapter's fresh runs judged by the frozen analysis.

    For each chapter (default: every one) whose fresh runs are all stored, its claims on them
    as the analysis frozen when they started judges them
    (:func:`devrl.verdicts.confirmation.frozen_claims`), written to
    ``claims/fresh/ch<N>.frozen.json`` for its page's list of changes since."""
    import json
    from pathlib import Path

    from devrl.runs.provenance import REPO_ROOT
    from devrl.verdicts.confirmation import FROZEN_AT, fresh_files, fresh_stored, frozen_claims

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
