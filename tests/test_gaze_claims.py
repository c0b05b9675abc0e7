"""Chapter 2's claims on hand-built trials: judged at the thesis' steps, not
testable before them, per ν where the thesis' caption reads so, and both
verdicts reachable."""

import numpy as np
import pytest

from devrl.gaze.agent import PLACEMENT_CORRECT, PLACEMENT_WRONG
from devrl.gaze.claims import claims_2_3, claims_2_4, claims_2_5, claims_2_6, claims_2_7, crossing_step
from devrl.gaze.experiments import FIGURES
from devrl.runs.store import RunResult
from devrl.verdicts.decision import FAILS, HOLDS, NOT_TESTABLE

TRIALS = 12


def _trial(steps=800, first=None, every=20, wrong=(), switch=None, q=(0.2, 0.3, 0.5)):
    """A trial rewarded (a correct placement) at ``first`` and every ``every``
    steps after it, wrong placements at the steps ``wrong``, Q split as ``q``."""
    reward, placement = np.zeros(steps, np.float32), np.zeros(steps, np.int8)
    if first is not None:
        reward[first - 1::every] = 100.0
        placement[first - 1::every] = PLACEMENT_CORRECT
    for k in wrong:
        placement[k - 1] = PLACEMENT_WRONG
        reward[k - 1] = 0.0
    q_terms = np.tile(np.asarray(q, np.float32), (steps, 1))
    config = {"steps": steps, "switch_step": switch}
    return RunResult({"reward": reward, "placement": placement, "q_terms": q_terms,
                      "action": np.zeros(steps, np.int8)}, {"config": config})


def _runs(first_of_trial, **kwargs):
    return [_trial(first=first_of_trial(t), **kwargs) for t in range(TRIALS)]


def _any_results(discovery, steps=800):
    """Every ANY configuration; ``discovery(name, trial)`` gives the first reward's step."""
    names = {n for f in ("2.3", "2.4", "2.5", "2.6") for n in FIGURES[f]} | {"ANY/R100/mu1/nu5"}
    return {n: _runs(lambda t, n=n: discovery(n, t), steps=steps) for n in names}


def test_short_trials_make_every_claim_not_testable():
    results = _any_results(lambda n, t: 5, steps=40)
    switch = {n: [_trial(80, first=45, switch=40) for _ in range(TRIALS)] for n in FIGURES["2.7"]}
    claims = (claims_2_3(results, "smoke") + claims_2_4(results, "smoke")
              + claims_2_5(results, "smoke") + claims_2_6(results, "smoke")
              + claims_2_7(switch, "smoke"))
    assert {c.verdict for c in claims} == {NOT_TESTABLE} and {c.n for c in claims} == {0}
    assert "needs runs of 800 steps; this profile's end at 40" in claims[0].note
    assert "needs runs of 2,800 steps" in claims[-1].note


def test_the_tutors_effect_is_judged_per_nu_and_can_reverse():
    """The tutor speeds discovery up for ν = 5 and 10 and slows it down for ν = 0
    and 1: pooled over ν the effects would cancel; per ν each is decided."""
    def discovery(name, t):
        nu, tutor = float(name.split("nu")[1]), "/mu1/" in name
        faster = nu >= 5
        return 100 + 3 * t if tutor == faster else 400 + 5 * t
    claims = claims_2_3(_any_results(discovery), "paper")
    verdicts = {c.thesis: c for c in claims}
    for nu, expected in ((0, FAILS), (1, FAILS), (5, HOLDS), (10, HOLDS)):
        claim = verdicts[f"the task is discovered faster with the tutor (μ = 1) than without (ν = {nu})"]
        assert claim.verdict == expected and claim.kind == "censored", claim
        assert claim.value == (1.0 if expected == HOLDS else 0.0)
    assert all(c.n == TRIALS for c in claims)


def test_trials_that_never_find_the_task_are_censored_not_tied():
    """With the tutor, 3 of 12 trials find the task (all early) and the rest never
    do; without it, none does: the 9 pairs where neither finds it say nothing
    about which is faster, and 3 informative pairs cannot decide."""
    def discovery(name, t):
        if "/mu1/" in name:
            return 50 if t < 3 else None
        return None
    claims = claims_2_3(_any_results(discovery), "paper")
    faster = [c for c in claims if c.thesis.startswith("the task is discovered faster")]
    assert {c.verdict for c in faster} == {"inconclusive"}
    assert all("over the 3 of 12 pairs of trials whose order is known" in c.note
               and "in 9 neither event happens" in c.note for c in faster)


@pytest.mark.parametrize("shape, expected", [
    ("bimodal", (HOLDS, HOLDS, HOLDS)), ("all zero", (HOLDS, "no verdict", HOLDS)),
    ("middle", (FAILS, FAILS, FAILS))])
def test_bimodality_needs_both_modes_and_few_between(shape, expected):
    def discovery(name, t):
        if shape == "bimodal":
            return 10 if t % 2 else None        # 40 placements (4000) or none
        if shape == "middle":
            return 300                           # 25 placements: 2500 for every trial
        return None
    results = _any_results(discovery)
    low, high, middle, *_ = claims_2_4(results, "paper")
    assert (low.verdict, high.verdict, middle.verdict) == expected
    assert low.n == 7 * TRIALS and middle.n == 5 * TRIALS


@pytest.mark.parametrize("q, expected", [((0.1, 0.1, 0.8), HOLDS), ((0.3, 0.4, 0.3), FAILS)])
def test_the_gaze_term_dominates_throughout_or_not(q, expected):
    results = {n: [_trial(first=50, q=np.array(q) + 0.01 * (t % 3)) for t in range(TRIALS)]
               for n in FIGURES["2.5"]}
    dominates, *_ = claims_2_5(results, "paper")
    assert dominates.verdict == expected and dominates.n == TRIALS


def _switch_trial(opposite_from, steps=2800, switch=800):
    """MATCHING placements every 20 steps; after the switch they stay MATCHING
    (wrong) until step ``opposite_from``, then OPPOSITE (correct)."""
    wrong = [k for k in range(switch + 20, min(opposite_from, steps + 1), 20)]
    trial = _trial(steps, first=20, every=20, wrong=wrong, switch=switch)
    return trial


def test_the_crossing_on_a_hand_built_trial_under_both_readings():
    # A placement every 20 steps: MATCHING (correct) up to step 800, still MATCHING
    # (now wrong) at steps 820-1280 (24), OPPOSITE (correct) from step 1300 on.
    # Last 200 steps: at step 1400 the window (1200, 1400] holds 1300-1400 (6 correct)
    # and 1220-1280 (4 wrong); at 1399 it holds 5 and 5. Since the switch: correct
    # outnumber the 24 wrong ones with the 25th, at step 1300 + 24·20 = 1780.
    trial = [_switch_trial(1300)]
    assert crossing_step(trial, "window")[0] == 1400 - 800
    assert crossing_step(trial, "cumulative")[0] == 1780 - 800
    assert crossing_step([_switch_trial(2900)], "window")[0] == 2000  # never: the phase's length


@pytest.mark.parametrize("r100_from, expected", [(1800, HOLDS), (2700, FAILS)])
def test_about_a_thousand_steps_holds_or_fails_with_the_data(r100_from, expected):
    results = {n: [_switch_trial((r100_from if "R100" in n else 900) + 20 * (t % 3))
                   for t in range(TRIALS)] for n in FIGURES["2.7"]}
    claims = claims_2_7(results, "paper")
    faster = [c for c in claims if c.thesis.startswith("R = 0 reacts faster")]
    assert {c.verdict for c in faster} == {HOLDS}
    about = next(c for c in claims if c.thesis.startswith("only about a thousand"))
    assert about.verdict == expected
    # every trial does MATCHING before the switch: 12 of 12 (Clopper–Pearson [0.735, 1])
    training = [c for c in claims if c.thesis.startswith("in the MATCHING training phase")]
    assert [c.verdict for c in training] == [HOLDS, HOLDS] and training[0].value == 1.0


def test_every_nu_of_the_chapter_has_its_own_colour():
    from devrl.gaze.experiments import CONFIG_NAMES, parse_name
    from devrl.gaze.figures import NU_COLORS
    nus = {parse_name(n)["nu"] for n in CONFIG_NAMES}
    assert nus <= set(NU_COLORS) and len(set(NU_COLORS.values())) == len(NU_COLORS)


@pytest.mark.parametrize("bimodal, expected", [("R100", HOLDS), ("R0", FAILS)])
def test_less_uncertainty_without_reward_compares_each_trials_distance_to_its_median(
        bimodal, expected):
    """The configuration whose trials either find the task early or never have
    every trial far from its median (≈ 1,900); the one whose trials all find it
    at 100 + t, within a placement of it: the sign test over the 12 pairs."""
    def discovery(name, t):
        if f"/{bimodal}/" in name:
            return 50 if t % 2 else None
        return 100 + t
    claims = claims_2_6(_any_results(discovery), "paper")
    spread = [c for c in claims if c.thesis.startswith("far less uncertainty")]
    assert [c.thesis.rsplit("(", 1)[1] for c in spread] == ["ν = 1)", "ν = 5)", "ν = 10)"]
    assert {c.verdict for c in spread} == {expected} and all(c.n == TRIALS for c in spread)


@pytest.mark.parametrize("growing, expected", [(10, HOLDS), (0, "inconclusive")])
def test_a_growing_interest_is_the_sign_test_over_the_trials_whose_share_moves(growing,
                                                                               expected):
    """ν = 0.1: the reward term's share rises from steps 0-200 to 600-800 in
    ``growing`` of the 12 trials and stays put in the others (tied pairs, no
    evidence): 10 of 10 untied rise (holds); none moves (no untied pair)."""
    def trial(t):
        run = _trial(first=50, q=(0.05, 0.05, 0.9))
        if t < growing:
            run.curves["q_terms"][600:] = (0.2, 0.05, 0.75)
        return run
    results = {n: [trial(t) for t in range(TRIALS)] for n in FIGURES["2.5"]}
    grows = next(c for c in claims_2_5(results, "paper") if c.thesis.endswith("grows"))
    assert grows.verdict == expected and grows.n == TRIALS
    weak = next(c for c in claims_2_5(results, "paper") if c.thesis.endswith("stays weak"))
    assert weak.verdict == HOLDS  # the reward term stays below the gaze term's share


@pytest.mark.parametrize("tutor_first, expected", [(True, HOLDS), (False, FAILS)])
def test_the_tutor_makes_the_unrewarded_agent_place_a_block_earlier_or_not(tutor_first,
                                                                           expected):
    def discovery(name, t):
        early = ("/mu1/" in name) == tutor_first
        return 50 + t if early else 300 + t
    claims = claims_2_6(_any_results(discovery), "paper")
    earlier = [c for c in claims if c.thesis.startswith("with a tutor, the task is discovered")]
    assert len(earlier) == 3 and {c.verdict for c in earlier} == {expected}
    assert all(c.kind == "censored" and c.n == TRIALS for c in earlier)
