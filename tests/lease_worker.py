"""A process computing the toy runs through the store, for the lease tests:
``python lease_worker.py ROOT COUNTER MODE`` computes runs 0-2 of two
configurations, appending one line per run it trains to COUNTER; MODE ``slow``
takes 3 s a batch, ``dies`` is ray_tasks.dies_once (saves a checkpoint, waits to
be killed; a retry resumes from it)."""

import sys
import time
from pathlib import Path

import ray_tasks
from toy import toy

from devrl.runs.executors import LocalExecutor
from devrl.runs.store import ResultStore

ROOT, COUNTER, MODE = sys.argv[1:4]
CONFIGS = [{"root_seed": 1, "steps": 50}, {"root_seed": 2, "steps": 50}]


def counted(pairs, device, checkpoint=None):
    with open(COUNTER, "a") as handle:
        handle.writelines(f"{config['root_seed']} {run}\n" for config, run in pairs)
    if MODE == "slow":
        time.sleep(3)
        return ray_tasks.toy(pairs, device)
    return ray_tasks.dies_once(pairs, device, checkpoint)


if __name__ == "__main__":
    configs = [dict(c, marker=str(Path(COUNTER).with_suffix(".pid"))) for c in CONFIGS]
    found = ResultStore(ROOT, executor=LocalExecutor()).runs(
        toy(counted, checkpointed=MODE == "dies"), "smoke", configs, range(3))
    print(sum(len(runs) for runs in found), "runs", flush=True)
