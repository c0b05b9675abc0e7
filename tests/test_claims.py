import numpy as np
import pytest

from devrl.claims import (FAILS, HOLDS, INCONCLUSIVE, Claim, claims_table, read_claims,
                          verdict, write_claims)


@pytest.mark.parametrize("low, high, expected", [
    (0.1, 0.5, HOLDS), (-0.1, 0.5, INCONCLUSIVE), (-0.5, -0.1, FAILS), (-0.5, 0.0, FAILS)])
def test_verdict_greater(low, high, expected):
    assert verdict(low, high, "greater") == expected


@pytest.mark.parametrize("low, high, expected", [
    (-0.5, -0.1, HOLDS), (-0.1, 0.5, INCONCLUSIVE), (0.0, 0.5, FAILS)])
def test_verdict_less(low, high, expected):
    assert verdict(low, high, "less") == expected


@pytest.mark.parametrize("low, high, expected", [
    (-0.05, 0.05, HOLDS), (-0.05, 0.2, INCONCLUSIVE), (0.1, 0.3, FAILS), (-0.3, -0.1, FAILS)])
def test_verdict_equivalent(low, high, expected):
    assert verdict(low, high, "equivalent", threshold=0.0, margin=0.1) == expected


def test_verdict_threshold_shifts_boundary():
    assert verdict(0.6, 0.9, "greater", threshold=0.5) == HOLDS
    assert verdict(0.6, 0.9, "greater", threshold=0.7) == INCONCLUSIVE


def test_verdict_rejects_bad_input():
    with pytest.raises(ValueError, match="direction"):
        verdict(0, 1, "bigger")
    with pytest.raises(ValueError, match="low > high"):
        verdict(1, 0, "greater")


def test_claim_roundtrip_and_table(tmp_path):
    claim = Claim.test(chapter=4, figure="4.4", thesis="CLIC beats CLIC-RND in E1",
                       statistic="AUC difference", value=0.2, ci=(0.1, 0.3),
                       direction="greater", profile="smoke", n=10)
    assert claim.verdict == HOLDS
    write_claims(tmp_path / "c.json", [claim])
    assert read_claims(tmp_path / "c.json") == [claim]
    table = claims_table([claim])
    assert table.loc[0, "95% CI"] == "[0.100, 0.300]" and table.loc[0, "verdict"] == HOLDS


def test_nan_statistic_is_inconclusive():
    assert verdict(float("nan"), float("nan"), "greater") == INCONCLUSIVE


def test_float_rounding_never_decides_a_verdict():
    assert verdict(1.11e-16, 0.1, "greater") == INCONCLUSIVE
    assert verdict(-0.1, -1e-17, "less") == INCONCLUSIVE
    assert verdict(2e-9, 0.1, "greater") == HOLDS


def test_an_interval_not_verified_at_its_n_gives_no_verdict():
    from devrl.claims import interval
    (value, low, high), note = interval("t", "binary", [0.0, 1.0, 1.0, 0.0, 1.0])
    assert value == 0.6 and np.isnan(low) and np.isnan(high)
    assert note == "t not verified for binary values at n = 5: no verdict"
    (value, low, high), note = interval("paired_t", "continuous", [2.0, 3.0, 5.0, 4.0],
                                        [1.0, 1.0, 2.0, 2.0])
    assert value == 2.0 and low < 2.0 < high and note == "paired t over 4 seeds"


def test_numbers_are_shown_for_readers():
    from devrl.claims import readable
    assert [readable(x) for x in (48213.3, -0.0769, 12.345, 999.9, 2.0, float("nan"))] == \
        ["48,213", "-0.077", "12.3", "1,000", "2", "—"]
    # a statistic and its interval share their decimals, chosen by the largest
    assert [readable(x, 1.53, 0.95, 2.1) for x in (1.53, 0.95, 2.1)] == ["1.53", "0.95", "2.10"]
    assert [readable(x, 0.001, -0.012, 0.015) for x in (0.001, -0.012, 0.015)] == \
        ["0.001", "-0.012", "0.015"]
    assert readable(62_000.0, 46_919.4, 77_080.6) == "62,000"
    assert readable(3.0, float("nan"), float("nan")) == "3"


def test_the_interpretation_follows_the_claims():
    from devrl.claims import interpretation
    nan = float("nan")
    holds = Claim(2, "2.3", "the tutor helps", "Δ", 1.5, 0.5, 2.5, HOLDS, "paper", 30)
    fails = Claim(2, "2.3", "ν = 10 is best", "Δ reward", -1234.5, -2000.0, -500.0, FAILS,
                  "paper", 30, "paired t over 30 trials")
    summary, details = interpretation([holds, fails])
    assert summary == ("Of the thesis' 2 statements about Figure 2.3 tested at profile paper, "
                       "1 holds and 1 does not hold.")
    assert details == ["“ν = 10 is best”: does not hold; Δ reward = -1,234, 95% CI [-2,000, "
                       "-500] (n = 30; paired t over 30 trials)."]
    untestable = Claim(2, "2.3", "ν = 10 is best", "Δ", nan, nan, nan, "not testable at this profile",
                       "smoke", 0, "needs runs of 800 steps")
    summary, details = interpretation([holds, untestable])
    assert "1 holds and 1 is not testable at this profile" in summary
    assert details == ["“ν = 10 is best”: not testable (needs runs of 800 steps)."]


def test_the_reproduction_paragraph_gives_each_unreproduced_claim_its_reason_from_the_data():
    from devrl.claims import reproduction
    nan = float("nan")
    holds = Claim(4, "4.4", "CLIC beats CLIC-RND", "Δ AUC", 0.2, 0.1, 0.3, HOLDS, "paper", 10)
    fails = Claim(4, "4.5", "O1 and O6 equally", "share", 0.85, 0.8, 0.9, FAILS, "paper", 10)
    undecided = Claim(4, "4.2A", "all > O1–O3", "Δ C", 0.001, -0.012, 0.015, INCONCLUSIVE,
                      "paper", 10)
    few = Claim(4, "4.2A", "then explores", "Δ", 0.4, nan, nan, INCONCLUSIVE, "paper", 1)
    later = Claim(4, "4.7", "at 400K", "Δ", nan, nan, nan, "not testable at this profile",
                  "small", 0, "needs runs of 420,000 steps")
    flips = [{"deviation": "early_lp = 'zero'", "claim": "CLIC beats CLIC-RND", "default": HOLDS,
              "other value": FAILS, "n": 5},
             {"deviation": "reward = 'code'", "claim": "O1 and O6 equally", "default": FAILS,
              "other value": FAILS, "n": 5}]
    text = reproduction([holds, fails, undecided, few, later], flips)
    lines = text.splitlines()
    assert lines[0].endswith("1 holds, 1 does not hold, 2 are inconclusive and 1 is not "
                             "testable at this profile.")
    assert ("- Not reproduced: Figure 4.5, “O1 and O6 equally”: share = 0.850; no deviation of "
            "the sensitivity table changes this verdict.") in lines
    assert ("- Undecided: Figure 4.2A, “all > O1–O3”: Δ C = 0.001, 95% CI [-0.012, 0.015] on "
            "n = 10 crosses the claim's boundary.") in lines
    assert "- Undecided: Figure 4.2A, “then explores”: no calibrated interval at n = 1." in lines
    assert "- Not testable: Figure 4.7, “at 400K”: needs runs of 420,000 steps." in lines
    assert ("- Holds only under this page's choices: Figure 4.4, “CLIC beats CLIC-RND”: its "
            "verdict is “does not hold” under early_lp = 'zero'.") in lines
    assert lines[-1] == ("Likely reasons, from the data: of these claims, 1 undecided have "
                         "intervals that more runs would narrow; 1 need runs longer than this "
                         "profile's; 1 that hold depend on a deviation's default.")
    # the same failure, moved by a deviation, is explained by it
    moved = [dict(flips[1], **{"other value": HOLDS})]
    assert ("- Not reproduced: Figure 4.5, “O1 and O6 equally”: share = 0.850; its verdict is "
            "“holds” under reward = 'code' (sensitivity table): a deviation is the likely "
            "reason.") in reproduction([fails], moved).splitlines()
    # left undecided on the sensitivity runs: reported, not taken as the reason
    weakened = [dict(flips[1], **{"other value": INCONCLUSIVE})]
    lines = reproduction([fails], weakened).splitlines()
    assert ("- Not reproduced: Figure 4.5, “O1 and O6 equally”: share = 0.850; it is "
            "“inconclusive” under reward = 'code' on n = 5 (sensitivity table), which neither "
            "confirms nor reverses it.") in lines
    assert lines[-1] == ("Likely reasons, from the data: of these claims, 1 decided are "
                         "undecided under a deviation's other value, on the sensitivity "
                         "table's runs.")
    lines = reproduction([holds], [dict(flips[0], **{"other value": INCONCLUSIVE})]).splitlines()
    assert ("- Holds, not confirmed under every deviation: Figure 4.4, “CLIC beats CLIC-RND”: "
            "it is “inconclusive” under early_lp = 'zero' on n = 5.") in lines
    assert not any("only under this page's choices" in line for line in lines)


def _gap_claim(results):
    """A claim on the paired gap a − b: holds above 1, with the interval mean ± 0.5
    (none below 3 runs)."""
    gap = np.asarray(results["a"], float) - np.asarray(results["b"], float)
    ci = (gap.mean() - 0.5, gap.mean() + 0.5) if len(gap) >= 3 else (np.nan, np.nan)
    return [Claim.test(chapter=3, figure="3.3", thesis="a beats b", statistic="a − b",
                       value=gap.mean(), ci=ci, direction="greater", threshold=1.0,
                       profile="paper", n=len(gap))]


def test_single_run_influence_finds_the_one_run_that_turns_a_verdict():
    from devrl.claims import single_run_influence
    # gaps 1, 1, 1, −5: mean −0.5, [−1, 0], does not hold; without run 3 the mean
    # is 1, [0.5, 1.5], inconclusive; without run 0 it is −1, still does not hold
    runs = {"a": [1, 1, 1, -3], "b": [0, 0, 0, 2]}
    assert _gap_claim(runs)[0].verdict == FAILS
    assert single_run_influence(_gap_claim, runs) == [
        {"figure": "3.3", "claim": "a beats b", "verdict": FAILS, "unit": "run", "run": 3,
         "without": INCONCLUSIVE}]
    # three runs: without one, no interval is computed at n = 2, so nothing is said
    assert single_run_influence(_gap_claim, {"a": [1, 1, -5], "b": [0, 0, 0]}) == []


def test_the_reproduction_paragraph_says_which_verdicts_one_run_turns():
    from devrl.claims import reproduction
    fails = Claim(3, "3.3", "a beats b", "a − b", -0.5, -1.0, 0.0, FAILS, "paper", 4)
    holds = Claim(4, "4.3", "CLIC-RND first", "Δ", 0.7, 0.02, 1.38, HOLDS, "paper", 10)
    influence = [{"figure": "3.3", "claim": "a beats b", "verdict": FAILS, "unit": "run",
                  "run": 3, "without": INCONCLUSIVE}]
    influence += [{"figure": "4.3", "claim": "CLIC-RND first", "verdict": HOLDS, "unit": "seed",
                   "run": i, "without": INCONCLUSIVE} for i in (0, 1, 4, 9)]
    lines = reproduction([fails, holds], [], influence).splitlines()
    assert ("- Not reproduced: Figure 3.3, “a beats b”: a − b = -0.50; no deviation of the "
            "sensitivity table changes this verdict; one run turns it: without run 3 it is "
            "“inconclusive”.") in lines
    assert ("- Holds narrowly: Figure 4.3, “CLIC-RND first”: without any one of 4 of its 10 "
            "seeds it is “inconclusive”.") in lines
    assert lines[-1] == ("Likely reasons, from the data: of these claims, 2 decided turn on a "
                         "single run.")
    # a verdict of another figure's claim of the same sentence is not this one's
    assert "one run turns it" not in reproduction([fails], [], [dict(influence[0], figure="3.4")])
