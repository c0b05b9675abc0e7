"""Chapter 4's fingerprint (:mod:`devrl.fingerprint`): four configurations (E6,
E3 and Eh; CLIC and CLIC-RND; Bob absent, random, restricted and teaching; the
thesis' and the code's progress, reward, early LP, demonstration set and target
copy after imitation), two seeds each, 3,000
steps in one batch: three demonstration phases with their imitation, the
warm-up, 2,744 updates and two target copies.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from devrl.clic.experiments import make_config
from devrl.clic.training import ClicBatch
from devrl.fingerprint import batch_numbers
from devrl.profiles import PROFILES, ClicSizes

SEEDS, STEPS, LOG_EVERY, WARMUP, DEMO_EVERY = 2, 3_000, 500, 256, 1_000
#: The ``early`` block: a demonstration phase, the warm-up, 44 updates and one log.
EARLY_STEPS = 300
CONFIGS = [("E6/CLIC/all", {}), ("E3/CLIC-RND/none", {}), ("Eh/CLIC/teaching", {}),
           ("Eh/CLIC-RND/56", dict(lp="code", early_lp="zero", reward="code", empty_demos=True,
                                   target_after_imitation=False))]


def _trained(steps: int, log_every: int) -> dict[str, np.ndarray]:
    sizes = ClicSizes(runs=SEEDS, steps=steps, log_every=log_every, warmup=WARMUP,
                      demo_every=DEMO_EVERY)
    profile = dataclasses.replace(PROFILES["smoke"], name="fingerprint", clic=sizes)
    specs = [(make_config(name, profile, **settings), seed)
             for name, settings in CONFIGS for seed in range(SEEDS)]
    return batch_numbers(ClicBatch(specs, "cpu"))


def compute() -> dict[str, dict[str, np.ndarray]]:
    return {"early": _trained(EARLY_STEPS, EARLY_STEPS), "full": _trained(STEPS, LOG_EVERY)}
