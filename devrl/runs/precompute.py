"""Every run the book's chapters show that the store lacks, planned as batches for one executor.

They are planned all at once: the step of ``regenerate --executor ray`` that
fans the whole run grid out over a cluster before the notebooks read it.

The runs of a chapter are grouped as its experiment's batched trainer requires
(one number of runs, and the store groups them by the settings in the
experiment's ``schedule``); the executor may split a group further. Numbers do not depend on the
grouping: every run draws from its own generators.
"""

from __future__ import annotations

from devrl.chapters import chapter as chapter_spec
from devrl.chapters import resolve_profile
from devrl.runs.executors import BatchTask
from devrl.runs.store import ResultStore


def book_tasks(chapters, profile: str | None, store: ResultStore) -> list[BatchTask]:
    """The batches that would compute every missing run of ``chapters`` at ``profile``.

    A ``profile`` of None means each chapter's committed profile."""
    tasks = []
    for chapter in chapters:
        experiment = chapter_spec(chapter).experiment
        resolved = resolve_profile(profile, chapter)
        by_runs: dict[int, list[dict]] = {}
        for config, runs in experiment.book_configs(resolved):
            by_runs.setdefault(runs, []).append(config)
        for runs, configs in by_runs.items():
            tasks += store.plan(experiment, resolved.name, configs, range(runs))[1]
    return tasks


def compute_missing(chapters, profile: str | None, store: ResultStore, executor) -> int:
    """Compute and store every missing run of ``chapters``; returns how many."""
    return len(store.compute(book_tasks(chapters, profile, store), executor))
