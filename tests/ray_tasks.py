"""Computes for the executor tests: a toy batch whose numbers come from each
run's own generator, one that dies once (after saying where), one that always
fails. Sent to Ray's workers by value (the tests register this module)."""

import os
import time
from pathlib import Path

from devrl.seeding import run_generators


def toy(pairs, device):
    return [{"curve": run_generators(config["root_seed"], [run])[0].random(50)}
            for config, run in pairs]


def dies_once(pairs, device):
    """The first try writes its process id to ``config['marker']`` and waits to be
    killed; a later try (the marker exists) computes."""
    marker = Path(pairs[0][0]["marker"])
    if not marker.exists():
        marker.write_text(str(os.getpid()))
        time.sleep(120)
    return toy(pairs, device)


def always_fails(pairs, device):
    raise ValueError(f"no numbers for {len(pairs)} runs")


def slow_when_asked(pairs, device):
    """Waits (to be interrupted) for a config marked ``slow``, else :func:`toy`."""
    if any(config.get("slow") for config, _ in pairs):
        time.sleep(300)
    return toy(pairs, device)


#: Two runs whose batches Ray computes apart: the second waits to be interrupted.
CONFIGS = [{"root_seed": 1}, {"root_seed": 2, "slow": True}]
