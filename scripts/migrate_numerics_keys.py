"""One-off: move the committed results from code-hash keys to numerics keys.

Until commit 560ba42 a run's directory was ``<config hash>-<code hash>``, the code
hash being an AST hash of a hand-kept list of modules. Since then it is
``<config hash>-n<numerics version>``. The results stored under the code hashes
that the code of 560ba42 computed (``LEGACY``) were computed by the numerics
that are now version 1 of each experiment: this script renames their
directories to ``-n1``, adds each record's curves checksum and numerics
version, and notes the move in the record (``migrated``). Directories of older
code hashes can never be served and are removed.

    .venv/bin/python scripts/migrate_numerics_keys.py            # migrate (idempotent)
    .venv/bin/python scripts/migrate_numerics_keys.py --verify   # then recompute the
        # first logs of every committed run with today's code and compare them, bit for bit

``--verify`` reruns each committed configuration for a short horizon (the first
``VERIFY_LOGS`` logs, or steps for Chapter 2) and checks that the stored
curves begin with exactly those numbers.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import torch

from devrl.abcl import experiments as abcl
from devrl.clic import experiments as clic
from devrl.gaze import experiments as gaze
from devrl.runs.files import atomic_write, sha256
from devrl.runs.store import DEFAULT_ROOT, ResultStore, version_suffix

#: The code hashes the code of commit 560ba42 gave each experiment.
LEGACY = {"gaze": "0bc6cf87d93e", "abcl": "1d2b30695641", "clic": "c44d9d925cf2"}
CODE_HASH = re.compile(r"^(?P<config>[0-9a-f]{16})-(?P<code>[0-9a-f]{12})$")
EXPERIMENTS = {module.EXPERIMENT.name: module for module in (gaze, abcl, clic)}
#: Steps recomputed per configuration: two logs (abcl), six logs, the last two
#: after the 10,000-step warm-up (clic), 30 real steps (gaze).
VERIFY_STEPS = {"abcl": lambda c: 2 * c["log_every"], "clic": lambda c: 6 * c["log_every"],
                "gaze": lambda c: 30}


def migrate(root: Path) -> None:
    for directory in sorted(root.glob("*/*/*")):
        match = CODE_HASH.match(directory.name)
        if not match:
            continue
        experiment = directory.parent.parent.name
        if match["code"] != LEGACY[experiment]:
            print(f"remove stale {directory} (code {match['code']})")
            shutil.rmtree(directory)
            continue
        numerics = EXPERIMENTS[experiment].NUMERICS
        target = directory.with_name(f"{match['config']}-{version_suffix(numerics)}")
        for record_path in sorted(directory.glob("run_*.json")):
            record = json.loads(record_path.read_text())
            data = record_path.with_suffix(".npz").read_bytes()
            record["migrated"] = {"from": directory.name, "code_version": record.pop("code_version")}
            record.update(numerics_version=numerics, curves_sha256=sha256(data))
            text = json.dumps(record, indent=1, sort_keys=True, default=str).encode()
            atomic_write(record_path, lambda f, text=text: f.write(text))
        directory.rename(target)
        print(f"{directory} -> {target.name}")


def verify(root: Path) -> int:
    """Recompute the first steps of every committed run, batched as it was computed
    (UCT's exploration constant depends on its batch's largest ν and μ); return
    the number of curves that differ."""
    torch.set_num_threads(1)
    store, failures = ResultStore(root), 0
    for experiment, module in EXPERIMENTS.items():
        for profile in ("small", "paper"):
            batches = _batches(root / experiment / profile)
            for specs in batches:
                failures += _compare(store, experiment, profile, module, specs)
            print(f"{experiment}/{profile}: {sum(map(len, batches))} runs in {len(batches)} "
                  "batches compared", flush=True)
    return failures


def _batches(directory: Path) -> list[list[tuple[dict, int]]]:
    """The stored runs as they were computed together: the runs of one batch share
    its wall time."""
    batches: dict[float, list] = {}
    for record_path in sorted(directory.glob("*-n*/run_*.json")):
        record = json.loads(record_path.read_text())
        batches.setdefault(record["batch_wall_time_s"], []).append((record["config"], record["run"]))
    return list(batches.values())


def _compare(store, experiment, profile, module, specs) -> int:
    short = [(dict(c, steps=VERIFY_STEPS[experiment](c)), run) for c, run in specs]
    failures = 0
    for (config, run), recomputed in zip(specs, module.train(short, torch.device("cpu"))):
        stored = store.load(experiment, profile, config, module.NUMERICS, run).curves
        for name, values in recomputed.items():
            if not np.array_equal(stored[name][:len(values)], values):
                failures += 1
                print(f"DIFFERS {experiment}/{profile} {config.get('name', config.get('strategy'))} "
                      f"run {run}: {name}")
    return failures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--verify", action="store_true")
    args = parser.parse_args()
    migrate(DEFAULT_ROOT)
    if args.verify:
        failures = verify(DEFAULT_ROOT)
        print(f"{failures} curves differ" if failures else "every compared curve is identical")
        return 1 if failures else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
