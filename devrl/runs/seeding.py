"""Explicit seeds: one root seed per experiment, one child per run.

Run ``i`` of an experiment with root seed ``r`` always draws from
``SeedSequence(r, spawn_key=(i,))``, the ``i``-th child of
``SeedSequence(r).spawn(n)`` for any ``n > i``. Adding runs (a bigger profile)
therefore leaves the first runs' numbers unchanged. No global random state is
used anywhere: generators are created here and passed down.
"""

from __future__ import annotations

import numpy as np

from devrl.runs.validation import check_int


def run_seed_sequence(root_seed: int, run: int) -> np.random.SeedSequence:
    """The seed sequence of run ``run`` of an experiment seeded ``root_seed``."""
    check_int("root_seed", root_seed, low=0)
    check_int("run", run, low=0)
    return np.random.SeedSequence(root_seed, spawn_key=(run,))


def run_generators(root_seed: int, runs) -> list[np.random.Generator]:
    """One independent numpy generator per run index in ``runs``."""
    return [np.random.default_rng(run_seed_sequence(root_seed, r)) for r in runs]


def torch_seed(root_seed: int, run: int) -> int:
    """A 63-bit integer seed for a ``torch.Generator`` of run ``run``."""
    state = run_seed_sequence(root_seed, run).generate_state(2, dtype=np.uint32)
    return (int(state[0]) << 31) ^ int(state[1])
