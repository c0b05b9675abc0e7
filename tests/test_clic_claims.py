"""Chapter 4's claims on hand-built runs: the seeds that entered each statistic
are counted, the thesis' time points are judged at their steps (not testable
before them), and both verdicts are reachable."""

import numpy as np
import pytest

from devrl.clic.claims import claims_4_2, claims_4_3, claims_4_5, claims_4_7
from devrl.runs.store import RunResult
from devrl.verdicts.decision import FAILS, HOLDS, NOT_TESTABLE

SEEDS = 6


def _run(competence, environment="E6", log_every=2000, **curves):
    logs = len(competence)
    config = {"steps": logs * log_every, "log_every": log_every, "environment": environment}
    zeros = np.zeros((logs, 6))
    return RunResult({"competence": competence, **{k: curves.get(k, zeros) for k in
                      ("imitation", "progress", "pursuit", "q_start", "bob_object")}},
                     {"config": config})


def _staircase(order, logs=30, every=4, jitter=0):
    """Competence 1 on the objects of ``order`` from log every·(i + 1) + jitter on."""
    competence = np.zeros((logs, 6))
    for i, obj in enumerate(order):
        competence[every * (i + 1) + jitter:, obj] = 1.0
    return competence


@pytest.mark.parametrize("order, expected", [((0, 1, 2, 3), HOLDS), ((3, 2, 1, 0), FAILS)])
def test_clic_follows_the_teaching_order_or_not(order, expected):
    results = {"E6/CLIC/teaching": [_run(_staircase(order, jitter=s % 2)) for s in range(SEEDS)],
               "E6/CLIC-RND/teaching": [_run(np.zeros((30, 6))) for _ in range(SEEDS)]}
    follows = claims_4_3(results, "paper")[0]
    assert follows.verdict == expected and follows.n == SEEDS


def test_the_order_claim_counts_only_the_seeds_that_master_an_object():
    runs = [_run(_staircase((0, 1))) for _ in range(4)] + [_run(np.zeros((30, 6)))] * 2
    results = {"E6/CLIC/teaching": runs, "E6/CLIC-RND/teaching": runs}
    follows = claims_4_3(results, "paper")[0]
    assert follows.n == 4 and "4 seeds that master an object" in follows.note


def _one_at_a_time(claims):
    return next(c for c in claims if c.thesis == "CLIC learns almost always one object at a time")


def _ramps(starts, logs=30, length=6):
    """Competence rising linearly from 0 to 1 over ``length`` logs from each start."""
    competence = np.zeros((logs, 6))
    for obj, start in enumerate(starts):
        competence[:, obj] = np.clip((np.arange(logs) - start) / length, 0, 1)
    return competence


@pytest.mark.parametrize("starts, expected", [((0, 6, 12, 18, 24, 30), HOLDS),
                                              ((0, 1, 2, 3, 4, 5), FAILS)])
def test_one_object_at_a_time_or_several(starts, expected):
    """Ten seeds: nine as ``starts``, one with its ramps two logs closer together
    (each ramp then meets the next on one log: a share of 0.8 of the logs with
    one object in progress, where ``starts`` never overlap)."""
    closer = tuple(max(0, s - 2 * i) for i, s in enumerate(starts))
    clic = [_run(_ramps(starts)) for _ in range(9)] + [_run(_ramps(closer))]
    results = {"E6/CLIC/teaching": clic, "E6/CLIC-RND/teaching": clic}
    one_at_a_time = _one_at_a_time(claims_4_3(results, "paper"))
    assert one_at_a_time.verdict == expected


def test_one_object_at_a_time_depends_on_what_counts_as_in_progress():
    """Ramps of 10 logs, 7 logs apart: inside 0.1–0.9 (logs 2-8 of a ramp) they never
    overlap (share 1, holds); inside 0.05–0.95 (logs 1-9) each meets the next on 2
    logs: 34 of the 44 logs with one in progress or more have one (0.77 < 0.8)."""
    clic = [_run(_ramps((0, 7, 14, 21, 28, 35), logs=60, length=10)) for _ in range(SEEDS)]
    results = {"E6/CLIC/teaching": clic, "E6/CLIC-RND/teaching": clic}
    # every seed's share is 1: six 0/1 values, whose Clopper–Pearson interval [0.54, 1]
    # cannot exclude 0.8
    narrow = _one_at_a_time(claims_4_3(results, "paper"))
    assert narrow.value == 1.0 and narrow.ci_low == pytest.approx(0.5407, abs=1e-4)
    wide = _one_at_a_time(claims_4_3(results, "paper", band=(0.05, 0.95)))
    assert wide.verdict == FAILS and wide.value == pytest.approx(34 / 44)
    assert "(0.05 < C_k < 0.95)" in wide.statistic


def _e1(peak_log, logs, seeds=SEEDS):
    runs = []
    for s in range(seeds):
        progress = np.zeros((logs, 6))
        progress[min(peak_log + s % 2, logs - 1), 0] = 1.0
        runs.append(_run(np.zeros((logs, 6)), "E1", progress=progress,
                         imitation=np.ones((logs, 6))))
    return {"E1/CLIC/all": runs, "E1/CLIC-RND/all": runs}


@pytest.mark.parametrize("peak_log, expected", [(24, HOLDS), (44, FAILS)])
def test_the_lp_bump_is_judged_at_50k_steps(peak_log, expected):
    # logs every 2000 steps: log 24 is step 50,000 (log 44: step 90,000)
    bump = claims_4_5(_e1(peak_log, logs=75), "paper")[0]
    assert bump.verdict == expected and bump.n == SEEDS
    # read as LP over 40K-60K above both flanks: the spike at 50K (or 52K) lifts the
    # window's mean by 1/11 (11 logs), that at 90K the later flank's by 1/11
    window = claims_4_5(_e1(peak_log, logs=75), "paper", bump="window")[0]
    assert window.verdict == expected and abs(window.value) == pytest.approx(1 / 11)


def test_time_points_beyond_the_runs_are_not_testable():
    bump = claims_4_5(_e1(10, logs=40), "small")[0]  # 80,000 steps
    assert bump.verdict == NOT_TESTABLE and "needs runs of 100,000 steps" in bump.note
    teaching = [_run(_staircase((0, 1)), "Eh", imitation=np.ones((30, 6))) for _ in range(SEEDS)]
    late = claims_4_7({"Eh/CLIC/teaching": teaching, "Eh/CLIC-RND/teaching": teaching}, "small")[1]
    assert late.verdict == NOT_TESTABLE and "needs runs of 420,000 steps" in late.note


@pytest.mark.parametrize("rest_at_plateau, expected", [(0.0, HOLDS), (0.5, FAILS)])
def test_the_plateau_is_reached_by_mastering_the_shown_objects_only(rest_at_plateau, expected):
    def run(seed):
        competence = np.zeros((30, 6))
        competence[5:, :3] = 1.0
        competence[5:, 3:] = rest_at_plateau + 0.01 * seed
        competence[25:, 3:] = 1.0
        return _run(competence)
    e6 = {f"E6/CLIC/{bob}": [run(s) for s in range(SEEDS)] for bob in ("none", "123", "all")}
    eh = {f"Eh/CLIC/{bob}": [_run(np.zeros((30, 6)), "Eh") for _ in range(SEEDS)]
          for bob in ("none", "4", "56")}
    plateau, autonomous = claims_4_2({**e6, **eh}, "paper")[2:4]
    assert plateau.verdict == expected and plateau.n == SEEDS
    assert autonomous.verdict == HOLDS


def test_once_o1_is_mastered_is_read_from_mastery_or_over_the_last_100k_steps():
    """O1 mastered at log 5 of 100 (2,000 steps each): CLIC imitates O1 three times as
    much as O6 until log 49, then both equally. After mastery the share is ≈ 0.64
    (does not hold); over the last 100K steps (logs 50-99) it is 0.5 (holds)."""
    competence = np.zeros((100, 6))
    competence[5:, 0] = 1.0
    imitation = np.zeros((100, 6))
    imitation[:50, 0], imitation[:50, 5] = 3.0, 1.0
    imitation[50:, 0], imitation[50:, 5] = 1.0, 1.0
    runs = []
    for s in range(SEEDS):
        jitter = np.zeros((100, 6))
        jitter[50:, 0] = 0.01 * (s - SEEDS / 2)  # a spread for the interval
        runs.append(_run(competence, "E1", imitation=imitation + jitter))
    results = {"E1/CLIC/all": runs, "E1/CLIC-RND/all": runs}
    mastery = claims_4_5(results, "paper")[-1]
    late = claims_4_5(results, "paper", after="last 100K")[-1]
    assert mastery.verdict == FAILS and mastery.value == pytest.approx((132 + 50) / (176 + 100), abs=0.01)
    assert late.verdict == HOLDS and late.value == pytest.approx(0.5, abs=0.01)


@pytest.mark.parametrize("o1_weight, expected", [(1.0, HOLDS), (2.0, FAILS)])
def test_clic_rnd_imitates_o1_as_often_as_o6_or_not(o1_weight, expected):
    """CLIC-RND imitating every object alike gives I(O1) / (I(O1) + I(O6)) = 0.5
    (within 0.5 ± 0.1); twice as often on O1 gives 2/3 (outside)."""
    results = _e1(24, logs=75)
    imitation = np.ones((75, 6))
    imitation[:, 0] = o1_weight
    results["E1/CLIC-RND/all"] = [_run(np.zeros((75, 6)), "E1", imitation=imitation)
                                  for _ in range(SEEDS)]
    same = [c for c in claims_4_5(results, "paper") if c.thesis.startswith("CLIC-RND imitates")]
    assert same[0].verdict == expected
    assert same[0].value == pytest.approx(o1_weight / (o1_weight + 1))


def _eh(start, logs=250):
    """Eh runs whose competence rises from ``start + seed`` over 5 logs on every object."""
    return [_run(_ramps([start + s] * 6, logs=logs, length=5), "Eh") for s in range(SEEDS)]


@pytest.mark.parametrize("rnd_start, early_expected", [(60, HOLDS), (5, FAILS)])
def test_the_early_benefit_is_judged_over_the_first_100k_steps(rnd_start, early_expected):
    """CLIC masters everything by log 15 (30K steps); CLIC-RND from log 60 (120K
    steps, after the early window: CLIC is ahead early) or as CLIC but one log
    earlier (behind early)."""
    clic = _eh(10) if rnd_start == 60 else _eh(rnd_start + 1)
    results = {"Eh/CLIC/all": clic, "Eh/CLIC-RND/all": _eh(rnd_start),
               "Eh/CLIC/teaching": clic, "Eh/CLIC-RND/teaching": clic}
    from devrl.clic.claims import claims_4_6
    early = claims_4_6(results, "paper")[0]
    assert early.thesis.endswith("at least early in learning") and early.verdict == early_expected
    assert "first 100,000 steps" in early.statistic
    # a run shorter than the window: not testable
    short = {k: [_run(r.curves["competence"][:40], "Eh") for r in v] for k, v in results.items()}
    assert claims_4_6(short, "paper")[0].verdict == NOT_TESTABLE


@pytest.mark.parametrize("rnd_order, expected", [((5, 3, 1, 0, 2, 4), HOLDS), ((0, 1, 2, 3, 4, 5), FAILS)])
def test_clic_follows_the_order_more_strictly_than_clic_rnd_or_not(rnd_order, expected):
    """CLIC masters the objects nearly in Bob's order (one pair swapped in half the
    seeds); CLIC-RND in a scrambled order (CLIC ahead) or exactly in it (behind)."""
    clic = [_run(_staircase((0, 1, 2, 3, 5, 4) if s % 2 else (0, 1, 2, 3, 4, 5), logs=40,
                            every=5)) for s in range(SEEDS)]
    rnd = [_run(_staircase(rnd_order, logs=40, every=5)) for _ in range(SEEDS)]
    results = {"E6/CLIC/teaching": clic, "E6/CLIC-RND/teaching": rnd}
    strictly = claims_4_3(results, "paper")[1]
    assert strictly.thesis.startswith("by contrast with CLIC-RND") and strictly.verdict == expected


@pytest.mark.parametrize("order, expected", [((0, 1, 2, 5, 4, 3), HOLDS),
                                              ((2, 1, 0, 3, 4, 5), FAILS)])
def test_clic_rnd_starts_to_follow_the_order_but_not_to_the_end_or_not(order, expected):
    """CLIC-RND masters O1–O3 in Bob's order and O4–O6 reversed (it starts following
    and stops: holds), or the reverse (it follows only at the end: does not hold)."""
    rnd = [_run(_staircase(order, logs=40, every=5)) for _ in range(SEEDS)]
    results = {"E6/CLIC/teaching": rnd, "E6/CLIC-RND/teaching": rnd}
    starts = next(c for c in claims_4_3(results, "paper") if c.thesis.startswith("CLIC-RND starts"))
    assert starts.verdict == expected
