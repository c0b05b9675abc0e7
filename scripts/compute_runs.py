"""Compute and store missing runs of one experiment as one resumable batch.

    python scripts/compute_runs.py EXPERIMENT PROFILE OVERRIDES RUNS NAME...

EXPERIMENT is gaze, abcl or clic; OVERRIDES a JSON object of settings (``{}`` for
the book's own); RUNS comma-separated run indices; each NAME a configuration of the
experiment (a strategy for abcl, ``E1/CLIC/all`` for clic). A checkpointed
experiment's batch keeps a checkpoint in the store (every 5 minutes) and resumes
from it when started again with the same arguments; runs already stored are skipped. This is how the book's
sensitivity runs that take longer than a session are computed in the background,
from a clean commit, before their configurations join the chapter.
"""

import importlib
import json
import sys

from devrl.runs.executors import LocalExecutor
from devrl.runs.profiles import get_profile
from devrl.runs.store import ResultStore


def main(argv) -> int:
    if len(argv) < 5:
        print(__doc__, file=sys.stderr)
        return 2
    experiment, profile, overrides, runs, *names = argv
    module = importlib.import_module(f"devrl.{experiment}.experiments")
    profile = get_profile(profile)
    configs = [module.make_config(name, profile, **json.loads(overrides)) for name in names]
    store = ResultStore()
    found, tasks = store.plan(module.EXPERIMENT, profile.name, configs,
                              [int(r) for r in runs.split(",")])
    print(f"{len(found)} stored; to compute: {[task.describe() for task in tasks]}", flush=True)
    print(f"stored {len(store.compute(tasks, LocalExecutor()))} runs", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
