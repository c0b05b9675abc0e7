"""A process that fills a result store, for the tests that kill it (kill -9).

Usage: python store_worker.py ROOT LOG MODE. It computes runs 0..5 of a toy
experiment one at a time, appending each computed run index to LOG.
MODE ``slow`` sleeps in every compute so the test can kill it from outside;
MODE ``die-mid-write`` kills itself with SIGKILL half-way through writing
run 2's curves (to their temporary file); MODE ``normal`` just runs.
"""

import os
import signal
import sys
import time

from toy import get_or_compute

from devrl.runs import store
from devrl.runs.seeding import run_generators
from devrl.runs.store import ResultStore

CONFIG = {"root_seed": 3, "lr": 0.1}
RUNS = list(range(6))


def compute(config, runs, device):
    with open(LOG, "a") as log:
        log.write(" ".join(map(str, runs)) + "\n")
    if MODE == "slow":
        time.sleep(0.4)
    return [{"curve": g.random(1000)} for g in run_generators(config["root_seed"], runs)]


_atomic_write = store.atomic_write


def dying_atomic_write(path, write):
    def half_then_die(handle):
        handle.write(b"PK\x03\x04 half a zip file")
        handle.flush()
        os.kill(os.getpid(), signal.SIGKILL)

    _atomic_write(path, half_then_die if path.name == "run_2.npz" else write)


if __name__ == "__main__":
    ROOT, LOG, MODE = sys.argv[1:4]
    if MODE == "die-mid-write":
        store.atomic_write = dying_atomic_write
    get_or_compute(ResultStore(ROOT), "toy", "smoke", CONFIG, RUNS, compute, numerics=1,
                                     batch_size=1)
