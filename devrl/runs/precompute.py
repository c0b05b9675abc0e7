"""Every run the book's chapters show that the store lacks, planned as batches
for one executor at once: the step of ``regenerate --executor ray`` that fans
the whole run grid out over a cluster before the notebooks read it.

The runs of a chapter are grouped as its experiments' batched trainers require
(the settings in the experiment's ``SCHEDULE`` shared, one compute, one number
of runs); the executor may split a group further. Numbers do not depend on the
grouping: every run draws from its own generators.
"""

from __future__ import annotations

import json

from devrl.chapters import chapter as chapter_spec
from devrl.runs.device import default_device
from devrl.runs.executors import BatchTask
from devrl.runs.profiles import resolve_profile
from devrl.runs.store import ResultStore


def _group_key(module, config: dict, runs: int):
    # A late setting (one a config names only when it departs from its default) may be absent.
    return runs, json.dumps([config.get(k) for k in module.SCHEDULE], sort_keys=True, default=str)


def book_tasks(chapters, profile: str | None, store: ResultStore) -> list[BatchTask]:
    """The batches that would compute every missing run of ``chapters`` at
    ``profile`` (each chapter's committed profile if None)."""
    tasks = []
    for chapter in chapters:
        module = chapter_spec(chapter).experiment
        resolved = resolve_profile(profile, chapter)
        groups: dict = {}
        for config, runs in module.book_configs(resolved):
            groups.setdefault(_group_key(module, config, runs), []).append(config)
        device = default_device(module.DEVICE)
        for (runs, _), configs in groups.items():
            tasks += store.plan(module.EXPERIMENT, resolved.name, configs, range(runs), module.train,
                                module.NUMERICS, device, checkpoints=module.CHECKPOINTED,
                                weights=module.WEIGHTS)[1]
    return tasks


def compute_missing(chapters, profile: str | None, store: ResultStore, executor) -> int:
    """Compute and store every missing run of ``chapters``; returns how many."""
    computed = 0
    for done in executor.run(book_tasks(chapters, profile, store)):
        computed += len(store.store_finished(done))
    return computed
