"""Chapter 4's claims count the seeds that entered their statistic."""

import numpy as np

from devrl.clic.claims import claims_4_3
from devrl.store import RunResult

CONFIG = {"steps": 20_000, "log_every": 2000, "environment": "E6"}


def _runs(masters):
    """One run per seed; ``masters[s]``: whether seed s masters O1 then O2 (in order)."""
    runs = []
    for mastered in masters:
        competence = np.zeros((10, 6))
        if mastered:
            competence[3:, 0] = 1.0
            competence[6:, 1] = 1.0
        zeros = np.zeros((10, 6))
        runs.append(RunResult({"competence": competence, "imitation": zeros, "progress": zeros,
                               "pursuit": zeros, "q_start": zeros, "bob_object": zeros},
                              {"config": CONFIG}))
    return runs


def test_the_order_claim_counts_only_the_seeds_that_master_objects_at_different_times():
    results = {"E6/CLIC/teaching": _runs([True] * 4),
               "E6/CLIC-RND/teaching": _runs([True, True, False, False])}
    order = claims_4_3(results, "smoke")[0]
    assert order.n == 6 and "4 CLIC, 2 CLIC-RND" in order.note
