"""Chapter 3's claims on hand-built runs: judged at the thesis' steps, not
testable before them, and both verdicts reachable."""

import numpy as np
import pytest

from devrl.abcl.claims import claims_3_3, claims_3_4, claims_3_5, sensitivity
from devrl.abcl.noise import noise_cp, noise_share
from devrl.runs.store import RunResult
from devrl.verdicts.decision import FAILS, HOLDS, NOT_TESTABLE

EPSILONS = [0.02, 0.03, 0.04, 0.05]


def _runs(steps, competence_at_002, seeds=4, cp=None, episodes=None):
    """``seeds`` runs logged every 1000 steps; ``competence_at_002(seed, steps)``
    gives each run's test score at ε = 0.02."""
    config = {"steps": steps, "log_every": 1000, "epsilons": EPSILONS, "eval_epsilon": 0.02,
              "n_cp": 3, "test_targets": 10, "beta": 4.0}
    logs = np.arange(1, steps // 1000 + 1) * 1000
    runs = []
    for seed in range(seeds):
        competence = np.full((len(logs), 4), 0.5)
        competence[:, 0] = competence_at_002(seed, logs)
        runs.append(RunResult({"competence": competence, "success": competence[:, 0],
                               "cp": np.full((len(logs), 4), 0.1) if cp is None else cp,
                               "episodes": np.full((len(logs), 4), 5.0) if episodes is None
                               else episodes}, {"config": config}))
    return runs


def _results(steps, random_minus_baseline, seeds=4):
    luck = [0.0, 0.2, -0.1, 0.1, 0.05]  # each seed's own level, shared by the strategies
    jitter = [0.01, -0.02, 0.015, -0.005, 0.0]

    def level(base):
        return lambda seed, logs: np.clip(base + luck[seed] + jitter[seed] * (logs % 3), 0, 1)

    return {"baseline": _runs(steps, level(0.4), seeds),
            "random": _runs(steps, level(0.4 + random_minus_baseline), seeds),
            "active": _runs(steps, level(0.4 + random_minus_baseline), seeds)}


def test_at_100k_steps_every_claim_is_not_testable_and_names_the_steps_it_needs():
    results = _results(100_000, 0.2)
    claims = claims_3_3(results, "small") + claims_3_4(results, "small") + claims_3_5(results, "small")
    assert {c.verdict for c in claims} == {NOT_TESTABLE} and {c.n for c in claims} == {0}
    assert "needs runs of 150,000 steps" in claims[3].note
    assert "needs runs of 500,000 steps; this profile's end at 100,000" in claims[0].note


@pytest.mark.parametrize("gap, expected", [(0.2, HOLDS), (-0.2, FAILS)])
def test_random_beats_the_baseline_holds_or_fails_with_the_data(gap, expected):
    [beats, *_] = claims_3_3(_results(500_000, gap), "paper")
    assert beats.verdict == expected and beats.n == 4 and "paired t over 4 seeds" in beats.note
    assert beats.value == pytest.approx(gap, abs=0.01)


def test_paired_comparison_sees_a_small_effect_the_seeds_luck_would_hide():
    """The seeds' levels differ by up to 0.3; the strategies by 0.05 on every seed."""
    [beats, *_] = claims_3_3(_results(500_000, 0.05), "paper")
    assert beats.verdict == HOLDS


def test_noise_cp_by_hand():
    # one test of one target per window: S1, S2 ~ Bernoulli(1/2), E|S1 − S2| = 1/2, over 2
    assert noise_cp(0.5, 1, 1) == pytest.approx(0.25)
    assert noise_cp(np.array([0.0, 1.0]), 3, 10).tolist() == [0.0, 0.0]
    assert noise_cp(0.5, 3, 10) > noise_cp(0.1, 3, 10) > 0


def test_eq_3_6_on_noise_alone_favours_the_accuracies_nearest_half_competence():
    p = np.array([0.05, 0.2, 0.4, 0.5])  # harder ε first
    share = noise_share(p, 4.0, 3, 10, np.random.default_rng(0), draws=2000)
    assert share > 0.5  # ε ≥ 0.04 drawn most without any progress


def _early_cp_claim(cp_005, quantity="beyond noise"):
    cp = np.zeros((500, 4))
    runs = _runs(500_000, lambda seed, logs: np.zeros(len(logs)))
    for r, wobble in zip(runs, (0.0, 0.01, -0.01, 0.005)):
        r.curves["cp"] = cp.copy()
        r.curves["cp"][:, 3] = cp_005 + wobble
    return claims_3_4({"active": runs}, "paper", quantity)[0]


def test_cp_claims_count_only_progress_beyond_the_tests_noise():
    """ε = 0.05 at competence 0.5 gets a noise cp of ≈ 0.07, ε = 0.02 at 0 none: a
    logged cp of 0.07 against 0 is noise, and the early claim does not hold; a cp
    of 0.2 is progress beyond it, and holds."""
    noise = noise_cp(0.5, 3, 10)
    at_noise = _early_cp_claim(noise)
    assert abs(at_noise.value) < 0.01 and at_noise.verdict != HOLDS
    beyond = _early_cp_claim(0.2)
    assert beyond.verdict == HOLDS and beyond.value == pytest.approx(0.2 - noise, abs=0.01)
    # the cp as Figure 3.4 plots it counts the noise as progress: the claim then holds,
    # and the sensitivity table's analysis row shows the flip
    raw = _early_cp_claim(noise, "raw")
    assert raw.verdict == HOLDS and raw.value == pytest.approx(noise, abs=0.01)


def test_the_sensitivity_rows_give_each_measure_its_own_verdict():
    """The evaluation (online actor) shows the gap reversed: the rows say so per claim."""
    results = _results(500_000, 0.2)
    for runs in results.values():
        for run in runs:
            run.curves["success"] = 1.0 - run.curves["success"]
    [beats, *_] = sensitivity(results, {}, "paper")
    assert beats.claim == claims_3_3(results, "paper")[0].thesis
    assert (beats.default, beats.other_value, beats.n) == (HOLDS, FAILS, 4)
    assert beats.deviation == ("analysis: Figure 3.3's success by the competence test "
                                  "(target actor) → evaluation (online actor)")


def test_a_deviation_that_reverses_a_gap_flips_its_verdict_on_the_variants_seeds():
    """Runs with the code's noise where RANDOM-ε trails the baseline: the noise rows
    judge the default on the book's runs of the variant's 4 seeds (of 5), and every
    claim of the chapter gets a row."""
    results = _results(500_000, 0.2, seeds=5)
    variant = {s: runs[:4] for s, runs in _results(500_000, -0.2).items()}
    rows = [r for r in sensitivity(results, {"noise": variant}, "paper")
            if r.deviation.endswith("(noise = 'ou')")]
    first = rows[0]
    assert first.claim == claims_3_3(results, "paper")[0].thesis
    assert (first.default, first.other_value, first.n) == (HOLDS, FAILS, 4)
    every = claims_3_3(results, "paper") + claims_3_4(results, "paper") + claims_3_5(results, "paper")
    assert [r.claim for r in rows] == [c.thesis for c in every]
