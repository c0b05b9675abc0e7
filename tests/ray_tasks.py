"""Computes for the executor tests: a toy batch whose numbers come from each
run's own generator, one that dies once (after saying where and saving a
checkpoint), one that waits to be interrupted, one that always fails. Sent to
Ray's workers by value (the tests register this module)."""

import os
import time
from pathlib import Path

import numpy as np

from devrl.runs.seeding import run_generators


def toy(pairs, device):
    return [{"curve": run_generators(config["root_seed"], [run])[0].random(50)}
            for config, run in pairs]


def dies_once(pairs, device, checkpoint=None):
    """The first try saves half of each curve to ``checkpoint``, writes its process
    id to ``config['marker']`` and waits to be killed; the retry (the marker exists)
    must resume: it takes the first halves from the checkpoint and computes the rest."""
    marker = Path(pairs[0][0]["marker"])
    curves = toy(pairs, device)
    if not marker.exists():
        Path(checkpoint).parent.mkdir(parents=True, exist_ok=True)
        with open(checkpoint, "wb") as handle:
            np.save(handle, np.stack([c["curve"][:25] for c in curves]))
        marker.write_text(str(os.getpid()))
        time.sleep(120)
    with open(checkpoint, "rb") as handle:  # a retry without its checkpoint fails here
        saved = np.load(handle)
    return [{"curve": np.concatenate([first, c["curve"][25:]])} for first, c in zip(saved, curves)]


def always_fails(pairs, device):
    raise ValueError(f"no numbers for {len(pairs)} runs")


def slow_when_asked(pairs, device):
    """Waits (to be interrupted) for a config marked ``slow``, else :func:`toy`."""
    if any(config.get("slow") for config, _ in pairs):
        time.sleep(300)
    return toy(pairs, device)


#: Two runs, one batch each: the second waits to be interrupted.
CONFIGS = [{"root_seed": 1}, {"root_seed": 2, "slow": True}]


def counts_steps(pairs, device):
    """:func:`toy` trained over 40 steps through the book's progress loop."""
    from devrl.runs import progress

    for _ in progress.steps(0, 40, len(pairs), "toy"):
        pass
    return toy(pairs, device)


def counts_steps_from_checkpoint(pairs, device, checkpoint):
    """:func:`counts_steps` from the step its checkpoint's saved agent-steps reach."""
    from devrl.runs import progress
    from devrl.runs.checkpoint import trained_before

    for _ in progress.steps(trained_before(checkpoint) // len(pairs), 40, len(pairs), "toy"):
        pass
    return toy(pairs, device)
