"""Chapter 3's fingerprint (:mod:`devrl.runs.fingerprint`): short trainings of its strategies.

The three strategies, and ACTIVE-ε with the code's exploration noise and the
averaged actor gradient, two seeds each, trained for 600 steps in one batch; and
ACTIVE-ε with the other values of the batch-wide test options in a second batch
and with its networks in bfloat16 in a third.

Its accuracies are coarser than the book's (ε ∈ {0.05, …, 0.2}, evaluation at
0.15) so that successes and competences are already non-zero within 600 steps,
and it tests every 100 steps with N = 2 so that the competence progress of
eq. 3.5 (hence ACTIVE-ε's choices) is computed from the fourth test on.
"""

from __future__ import annotations

import numpy as np

from devrl.abcl.curriculum import STRATEGIES
from devrl.abcl.experiments import AbclSizes, make_config
from devrl.abcl.training import AbclBatch
from devrl.runs.fingerprint import batch_numbers
from devrl.runs.profiles import PROFILES

SEEDS, STEPS, LOG_EVERY, WARMUP = 2, 600, 100, 64
#: The ``early`` block: the warm-up, then 8 updates and one log.
EARLY_STEPS = WARMUP + 8
SETTINGS = dict(epsilons=[0.05, 0.1, 0.15, 0.2], eval_epsilon=0.15, n_cp=2)
#: Each strategy with the book's settings, and ACTIVE-ε with the other options.
CONFIGS: list[tuple[str, dict]] = ([(strategy, {}) for strategy in STRATEGIES]
                                   + [("active", dict(noise="ou", actor_grad="mean"))])
#: The batch-wide options the book's runs leave at their defaults, in a second batch.
OTHER_OPTIONS = dict(test_arms="shared", last_step_success=True, fixed_test_targets=True)
#: The networks in bfloat16, which committed sensitivity runs use, in a third batch (in
#: the full block only: its rounding differs between CPUs with and without bfloat16
#: instructions from the first update).
BF16 = dict(precision="bf16")


def _trained(steps: int, log_every: int, configs=CONFIGS, options=None,
             prefix="") -> dict[str, np.ndarray]:
    sizes = AbclSizes(runs=SEEDS, steps=steps, log_every=log_every, warmup=WARMUP)
    profile = PROFILES["smoke"].with_sizes("abcl", sizes, name="fingerprint")
    specs = [(make_config(strategy, profile, **SETTINGS, **variant, **(options or {})), run)
             for strategy, variant in configs for run in range(SEEDS)]
    return batch_numbers(AbclBatch(specs, "cpu"), prefix)


def compute() -> dict[str, dict[str, np.ndarray]]:
    full = _trained(STEPS, LOG_EVERY)
    full.update(_trained(STEPS, LOG_EVERY, [("active", {})], OTHER_OPTIONS, "options/"))
    full.update(_trained(STEPS, LOG_EVERY, [("active", {})], BF16, "bf16/"))
    return {"early": _trained(EARLY_STEPS, EARLY_STEPS), "full": full}
