"""One-off: the Chapter 2 paper records whose git state was read at
the wrong moment.

Until the provenance fix that follows commit aac0de4, a batch's record took
the git state of the working tree when the *batch* began. The Chapter 2 paper
recompute (numerics 2) ran in two processes started from the clean commit
408693b; while they ran, the working tree was edited and committed (6fd6eba,
then uncommitted claim and figure changes), so the batches begun then were
recorded as "6fd6eba, dirty" although the processes ran the code they had
loaded at 408693b. No file they import changed (``git diff 408693b aac0de4 --
devrl/gaze devrl/runs/seeding.py devrl/learning/batching.py devrl/runs/store.py devrl/runs/runner.py``
is empty). This script gives those records the commit their process started
from, keeps what had been recorded under ``provenance_corrected``, and with
``--verify N`` first recomputes N of them (each trial alone, which the tests
show equals it in its batch) and refuses to correct anything unless every
curve is identical.

    .venv/bin/python scripts/correct_batch_provenance.py --verify 8
"""

from __future__ import annotations

import argparse
import json
import random
import subprocess
import sys

import numpy as np

from devrl.gaze.agent import GazeTrials
from devrl.gaze.model import StateSpace
from devrl.runs.files import atomic_write
from devrl.runs.store import DEFAULT_ROOT

STARTED_AT, RECORDED = "408693b", "6fd6eba"
REASON = ("the batch's git state was read when the batch began, after the tree had been "
          "edited; the process that computed it started from the clean commit above and "
          "imported no edited file")


def _full(commit: str) -> str:
    return subprocess.run(["git", "rev-parse", commit], capture_output=True, text=True,
                          check=True).stdout.strip()


def affected() -> list:
    recorded = _full(RECORDED)
    paths = sorted((DEFAULT_ROOT / "gaze" / "paper").glob("*-n2/run_*.json"))
    records = [(p, json.loads(p.read_text())) for p in paths]
    return [(p, r) for p, r in records
            if r["git"]["commit"] == recorded and r["git"]["dirty"]]


def verify(records, n: int) -> bool:
    space, same = StateSpace(), True
    for path, record in random.Random(0).sample(records, min(n, len(records))):
        curves = GazeTrials([(record["config"], record["run"])], space).run()[0]
        stored = np.load(path.with_suffix(".npz"))
        ok = all(np.array_equal(curves[k], stored[k]) for k in curves)
        print(f"{record['config']['name']} run {record['run']}: {'identical' if ok else 'DIFFERENT'}",
              flush=True)
        same &= ok
    return same


def correct(records) -> None:
    commit = _full(STARTED_AT)
    for path, record in records:
        record["provenance_corrected"] = {"recorded_git": record["git"], "reason": REASON}
        record["git"] = {"commit": commit, "dirty": False}
        text = json.dumps(record, indent=1, sort_keys=True).encode()
        atomic_write(path, lambda handle, text=text: handle.write(text))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--verify", type=int, default=8, help="records to recompute first")
    args = parser.parse_args()
    records = affected()
    print(f"{len(records)} records recorded as {RECORDED}, dirty")
    if not records:
        return 0
    if not verify(records, args.verify):
        print("a recomputed trial differs: nothing corrected", file=sys.stderr)
        return 1
    correct(records)
    print(f"corrected {len(records)} records to {STARTED_AT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
