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
