"""Chapter 4's fingerprint (:mod:`devrl.runs.fingerprint`): four configurations, two seeds each.

The four configurations span E6, E3 and Eh; CLIC and CLIC-RND; Bob absent, random,
restricted and teaching; the thesis' and the code's progress, reward, early LP,
demonstration set and target copy after imitation. Their two seeds each train 3,000
steps in one batch: three demonstration phases with their imitation, the warm-up,
2,744 updates and two target copies.

So short a run never brings a competence near the teaching threshold (0.9,
§4.5.2) that the paper runs cross once an object is mastered, so both blocks
also hold a teacher probe: the object a teaching Bob chooses for each row of a
fixed grid of competences (exact on any platform: comparisons only). Nor does it
take the original code's learning progress (``lp = "code"``) past its first
snapshots, or through its dead zone (a falling competence): the ``probes`` block
holds that progress on a fixed grid of snapshot histories, of the length the
trainer keeps (element-wise arithmetic only: the same bits on any platform).
"""

from __future__ import annotations

import numpy as np
import torch

from devrl.clic.bob import choose_objects
from devrl.clic.curriculum import code_progress
from devrl.clic.experiments import ClicSizes, make_config
from devrl.clic.training import CODE_SNAPSHOTS, ClicBatch
from devrl.runs.fingerprint import batch_numbers
from devrl.runs.profiles import PROFILES

SEEDS, STEPS, LOG_EVERY, WARMUP, DEMO_EVERY = 2, 3_000, 500, 256, 1_000
#: The ``early`` block: a demonstration phase, the warm-up, 44 updates and one log.
EARLY_STEPS = 300
CONFIGS = [("E6/CLIC/all", {}), ("E3/CLIC-RND/none", {}), ("Eh/CLIC/teaching", {}),
           ("Eh/CLIC-RND/56", dict(lp="code", early_lp="zero", reward="code", empty_demos=True,
                                   target_after_imitation=False))]


def _trained(steps: int, log_every: int) -> dict[str, np.ndarray]:
    sizes = ClicSizes(runs=SEEDS, steps=steps, log_every=log_every, warmup=WARMUP,
                      demo_every=DEMO_EVERY)
    profile = PROFILES["smoke"].with_sizes("clic", sizes, name="fingerprint")
    specs = [(make_config(name, profile, **settings), seed)
             for name, settings in CONFIGS for seed in range(SEEDS)]
    return batch_numbers(ClicBatch(specs, "cpu"))


#: The probe's competences: 101 rows over six objects, every hundredth in [0, 1]
#: in a different order per object, so that each row's first object at or below
#: a threshold depends on where the threshold lies.
PROBE_COMPETENCE = ((np.arange(101)[:, None] * 7 + np.arange(6)[None, :] * 13) % 101) / 100


def teacher_probe() -> np.ndarray:
    """The object a teaching Bob chooses at each row of :data:`PROBE_COMPETENCE`."""
    rows = len(PROBE_COMPETENCE)
    competence = torch.tensor(PROBE_COMPETENCE, dtype=torch.float32)
    chosen = choose_objects(torch.ones(rows, dtype=torch.long), torch.ones(rows, 6, dtype=torch.bool),
                            competence, (torch.arange(rows) + 0.5) / rows)
    return chosen.numpy()


def code_progress_probe() -> np.ndarray:
    """The code's progress (:func:`~devrl.clic.curriculum.code_progress`) of 101 snapshot histories.

    Each run and object of a history holds :data:`~devrl.clic.training.CODE_SNAPSHOTS`
    competences, every hundredth in [0, 1] in a different order, so that its
    changes over every lag are rising and falling, inside and outside the dead zone."""
    slots = np.arange(CODE_SNAPSHOTS)
    history = ((np.arange(101)[:, None, None] * 7 + np.arange(6)[None, :, None] * 13
                + slots[None, None, :] ** 2 * 29) % 101) / 100
    return code_progress(torch.tensor(history, dtype=torch.float32)).numpy()


def compute() -> dict[str, dict[str, np.ndarray]]:
    probe = {"teacher/choice": teacher_probe()}
    return {"early": {**_trained(EARLY_STEPS, EARLY_STEPS), **probe},
            "full": {**_trained(STEPS, LOG_EVERY), **probe},
            "probes": {"lp/code_progress": code_progress_probe()}}
