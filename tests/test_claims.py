from dataclasses import replace

import numpy as np
import pytest
from rows import as_rows

from devrl.book.reporting import claims_table
from devrl.verdicts.claims import Claim
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE, NO_VERDICT, verdict
from devrl.verdicts.estimates import Analysis
from devrl.verdicts.records import claim_record, read_claims, write_claims

#: The "what reproduces" labels: the verdict as a MyST link to its glossary entry, then why.
NOT_REPRODUCED, UNDECIDED, NO_VERDICT_LABEL = (
    f"{{term}}`{v}`" for v in ("does not hold", "inconclusive", "no verdict"))
ONLY_HERE = "{term}`holds` ({term}`fragile`: only under this page's choices)"
NARROWLY = "{term}`holds` (narrowly: one run turns it)"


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



def _reproduce(claims, rows=(), influence=()):
    """The "what reproduces" paragraph of ``claims`` once a page has recorded its
    sensitivity ``rows`` and single-run ``influence`` in their records."""
    from devrl.book.reporting import reproduction
    from devrl.verdicts.claims import with_influence
    from devrl.verdicts.sensitivity import with_analyses
    return reproduction(with_influence(with_analyses(claims, as_rows(rows)), list(influence)))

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


def test_a_sensitivity_tables_other_reading_makes_a_claim_fragile_and_is_stored(tmp_path):
    import json

    from devrl.book.reporting import multiplicity
    from devrl.verdicts.records import collect_claims
    from devrl.verdicts.sensitivity import with_analyses
    holds = Claim.test(chapter=2, figure="2.5", thesis="the guidance is continuous",
                       statistic="s", value=0.2, ci=(0.1, 0.3), direction="greater",
                       profile="paper", n=30, at=lambda c: (0.2, 0.1, 0.3))
    other = Claim.test(chapter=2, figure="2.6", thesis="far less uncertainty", statistic="s",
                       value=0.2, ci=(0.1, 0.3), direction="greater", profile="paper", n=30)
    rows = [{"deviation": "analysis: above 0.05 → above 0.1", "claim": holds.thesis,
             "default": HOLDS, "other value": INCONCLUSIVE, "n": 30},
            {"deviation": "reward = 'code'", "claim": other.thesis, "default": HOLDS,
             "other value": FAILS, "n": 4},  # another agent, not another reading
            {"deviation": "analysis: ν = 5 → ν = 1", "claim": other.thesis, "default": HOLDS,
             "other value": HOLDS, "n": 30}]
    fragile, by_setting = with_analyses([holds, other], as_rows(rows))
    assert fragile.robustness == "fragile"
    assert fragile.flips == ["analysis: “inconclusive” under another reading (above 0.05 → "
                             "above 0.1)"]
    assert fragile.axes["setting"].status == "not measured"
    # the other agent's row is no other reading (alternatives: the reading that agrees
    # only), but the setting axis: the original code's reward reverses the verdict, so
    # the claim is not robust though every analysis agrees
    assert len(by_setting.alternatives) == 1 and not by_setting.axes["analysis"].moves
    assert by_setting.settings == ({"setting": "reward = 'code'", "n": 4, "default": HOLDS,
                                    "other": FAILS},)
    assert by_setting.robustness == "fragile"
    assert by_setting.flips == ["setting: reverses it (“holds” → “does not hold”) under "
                                "reward = 'code', on 4 runs"]
    write_claims(tmp_path / "claims" / "ch2.json", [fragile, by_setting])
    assert read_claims(tmp_path / "claims" / "ch2.json") == [fragile, by_setting]
    collect_claims(tmp_path / "claims", tmp_path / "claims.json")
    first, second = json.loads((tmp_path / "claims.json").read_text())
    assert first["id"] == "2.5-the-guidance-is-continuous" and first["robustness"] == "fragile"
    assert first["alternatives"][0]["verdict"] == INCONCLUSIVE
    assert second["axes"]["setting"] == {"status": "moves it", "checked": 1,
                                         "moves": list(by_setting.axes["setting"].moves)}
    assert second["axes"]["seeds"]["status"] == "not measured"
    # one p-value in the family (the other claim has none): Holm and BH keep it decided
    assert first["adjusted"] == {"Holm": HOLDS, "BH": HOLDS} and first["runs_to_decide"] is None
    assert second["adjusted"] == {"Holm": None, "BH": None}
    assert "no verdict of this page changes" in multiplicity([fragile], [by_setting])


def test_another_reading_is_crossed_with_its_interval_methods():
    from devrl.book.page import table
    from devrl.verdicts.sensitivity import reading_rows, with_analyses
    kwargs = dict(chapter=3, figure="3.4", statistic="s", direction="greater", profile="paper",
                  n=10)
    holds = Claim.test(thesis="ε = 0.02 keeps progressing", value=0.2, ci=(0.1, 0.3),
                       alternatives={Analysis(interval="median"): (0.2, 0.05, 0.35)}, **kwargs)
    # the other reading holds under its t interval, not under its median's
    other = Claim.test(thesis=holds.thesis, value=0.1, ci=(0.02, 0.2),
                       alternatives={Analysis(interval="median"): (0.1, -0.01, 0.2)}, **kwargs)
    rows = reading_rows("raw cp", [(holds, other)])
    assert list(table(rows).frame.columns) == ["deviation", "claim", "default", "other value", "n"]
    (combined,) = with_analyses([holds], rows)
    assert [a.analysis.name for a in combined.alternatives] == [
        "interval: median", "analysis: raw cp", "analysis: raw cp, interval: median"]
    assert combined.alternatives[1].ci_low == 0.02  # the reading enters with its numbers
    assert combined.flips == ["analysis: “inconclusive” under another reading (raw cp) with the "
                              "median interval"]
    # without its claim (a table written by hand), the row's verdict alone enters
    (alone,) = with_analyses([holds], [replace(rows[0], other=None)])
    assert alone.robustness == "robust" and alone.alternatives[1].value is None


def test_a_time_to_event_claim_is_also_read_as_a_restricted_mean_time():
    from devrl.verdicts.estimates import first_event
    kwargs = dict(chapter=2, figure="2.7", thesis="a reacts faster", statistic="s",
                  direction="greater", profile="paper", n=12, threshold=0.5)
    # a is 60, 70, ..., 150 steps faster in 10 pairs, slower by 10 and 20 in 2: 10 of
    # 12 first, restricted mean (1050 − 30) / 12 = 85 steps earlier, paired t above 0
    b = np.array([300.0, 400, 500, 600, 700, 800, 900, 1000, 1100, 1200, 500, 600])
    a = b - np.array([60.0, 70, 80, 90, 100, 110, 120, 130, 140, 150, -10, -20])
    estimate, _ = first_event(a, b, 2000.0)
    claim = Claim.from_estimate(found=(estimate, ""), **kwargs)
    (mean,) = claim.alternatives
    assert mean.analysis == Analysis("restricted mean time to 2,000 steps", "paired t")
    assert mean.value == 85 and mean.verdict == HOLDS  # judged against 0, not ½
    assert claim.verdict == HOLDS  # 10 of 12 first: Clopper–Pearson [0.516, 0.979]
    # a pair where neither sees the event within the horizon adds a 0 difference, and
    # an event after the horizon counts as the horizon (2000 − 1900 in the sixth pair):
    # (100 + 120 + 130 + 140 + 150 − 10 − 20) / 12
    a[:5] = b[:5] = 2000.0
    a[5], b[5] = 1900.0, 2500.0
    estimate, _ = first_event(a, b, 2000.0)
    assert Claim.from_estimate(found=(estimate, ""), **kwargs).alternatives[0].value == 610 / 12


def test_a_statistic_without_an_interval_has_no_verdict_never_inconclusive():
    assert verdict(float("nan"), float("nan"), "greater") == NO_VERDICT
    assert verdict(0.1, 0.3, "greater", threshold=0.2) == INCONCLUSIVE
    # the ratio of spreads of values piled near a bound (3.3's “varies less”): the
    # estimate stands, no calibrated interval, so no verdict and no robustness
    c = Claim.test(chapter=3, figure="3.3", thesis="a varies less", statistic="sd ratio",
                   value=4.52, ci=(float("nan"), float("nan")), direction="less",
                   threshold=1.0, profile="paper", n=10)
    assert c.verdict == NO_VERDICT and c.robustness == "" and c.ruled_out is None


def test_an_inconclusive_comparison_states_the_bound_it_rules_out():
    """Paired differences 1, 2, 2, 3: mean 2, sd √(2/3), 95% interval
    2 ± t(0.975, 3) · √(2/3) / 2 = [0.7008, 3.2992]. "a exceeds b by more than 3"
    is undecided, and an advantage above 3.2992 is ruled out; "a exceeds b by
    less than 1" is undecided, and one below 0.7008 is ruled out; a share's
    interval reaching 1 rules nothing out above."""
    from devrl.book.reporting import ruled_out_text
    from devrl.verdicts import stats

    d = np.array([1.0, 2.0, 2.0, 3.0])
    half = 3.182446 * np.sqrt(2 / 3) / 2
    common = dict(chapter=3, figure="3.3", statistic="a − b", value=2.0, profile="paper",
                  n=4, at=lambda c: stats.t_interval(d, c))
    more = Claim.test(thesis="a beats b by more than 3", ci=stats.t_interval(d)[1:],
                      direction="greater", threshold=3.0, **common)
    assert more.verdict == INCONCLUSIVE and more.ruled_out.below is None
    assert more.ruled_out.above == pytest.approx(2 + half, rel=1e-6)
    assert ruled_out_text(more) == "Ruled out at 95%: a − b above 3.30."
    less = Claim.test(thesis="a beats b by less than 1", ci=stats.t_interval(d)[1:],
                      direction="less", threshold=1.0, **common)
    assert less.ruled_out.above is None
    assert less.ruled_out.below == pytest.approx(2 - half, rel=1e-6)
    assert claim_record(less)["ruled_out"] == {"below": pytest.approx(less.ci_low, rel=1e-10),
                                               "above": None}
    share = Claim.test(thesis="most trials succeed", ci=(0.4, 1.0), direction="greater",
                       threshold=0.5, **{**common, "value": 0.8})
    assert share.verdict == INCONCLUSIVE and share.ruled_out is None
    holding = Claim.test(thesis="a beats b", ci=(0.7, 3.3), direction="greater", **common)
    assert holding.verdict == HOLDS and holding.ruled_out is None


def test_float_rounding_never_decides_a_verdict():
    assert verdict(1.11e-16, 0.1, "greater") == INCONCLUSIVE
    assert verdict(-0.1, -1e-17, "less") == INCONCLUSIVE
    assert verdict(2e-9, 0.1, "greater") == HOLDS


def test_an_interval_not_verified_at_its_n_gives_no_verdict():
    from devrl.verdicts.estimates import interval
    # counts mostly 0: neither the t interval nor, at n = 4, the sign-test median covers
    (value, low, high), note = interval("t", [0.0, 0.0, 0.0, 2.0])
    assert value == 0.5 and np.isnan(low) and np.isnan(high)
    assert note == "t not verified for tied values at n = 4 seeds: no verdict"
    # 0/1 values: their mean is a share, with its exact interval (3 of 5: [0.147, 0.947])
    (value, low, high), note = interval("t", [0.0, 1.0, 1.0, 0.0, 1.0])
    assert (value, round(low, 3), round(high, 3)) == (0.6, 0.147, 0.947)
    assert note.startswith("Clopper–Pearson over 5 seeds (binary values")
    # 30 of 30 at 1: not the t interval's [1, 1] but [0.884, 1]
    (value, low, high), _ = interval("t", np.ones(30))
    assert (value, round(low, 3), high) == (1.0, 0.884, 1.0)
    (value, low, high), note = interval("paired_t", [2.0, 3.0, 5.5, 4.5], [1.0, 1.0, 2.0, 2.0])
    assert value == 2.25 and low < 2.0 < high and note == "paired t over 4 seeds (continuous values)"


def test_the_kind_of_values_is_measured_from_them():
    from devrl.verdicts.stats import measured_kind
    assert measured_kind([0.0, 1.0, 1.0, 0.0]) == "binary"
    assert measured_kind([0.0, 0.0, 0.0, 2.0, 0.0, 5.0]) == "tied"  # 4 of 6 are one value
    assert measured_kind([0.3, 0.5, 0.4, 0.6]) == "rate"
    # mean 0.03, sd 0.041: closer to 0 than one sd
    assert measured_kind([0.0, 0.01, 0.02, 0.09]) == "near_bound"
    assert measured_kind([1.5, -0.5, 2.0, 0.1]) == "continuous"
    # paired: the differences 1, 1, 1, 3 are tied though neither sample is
    assert measured_kind([2.0, 3.0, 4.0, 8.0], [1.0, 2.0, 3.0, 5.0]) == "tied"
    assert measured_kind([0.2, np.nan, 0.4, 0.3]) == "rate"  # NaN (a seed without) left out


def test_a_t_interval_on_values_it_does_not_cover_gives_the_median_verdict():
    from devrl.verdicts.estimates import interval
    counts = np.array([0.0, 0.0, 3.0, 0.0, 0.0, 5.0, 0.0, 4.0, 0.0, 0.0])  # tied at 0
    (value, low, high), note = interval("t", counts)
    assert (value, low, high) == (0.0, 0.0, 4.0)  # the 2nd and 9th order statistics
    assert note == ("sign-test interval of the median over 10 seeds: the t interval is not "
                    "verified for tied values at n = 10")


def test_a_claim_records_its_verdict_under_the_other_interval_method():
    from devrl.verdicts.estimates import interval

    def claim(x):
        estimate, note = interval("t", x)
        return Claim.from_estimate(found=(estimate, note), chapter=3, figure="3.3", thesis="x > 0",
                                   statistic="x", direction="greater", profile="paper", n=10)
    # half the values near 0, half near 1: the mean 0.492 has the t interval
    # [0.11, 0.87]; the median 0.425 has the sign-test interval [x(2), x(9)] = [−0.05, 1.1]
    x = np.array([-0.1, -0.05, 0.0, 0.02, 0.05, 0.8, 0.9, 1.0, 1.1, 1.2])
    fragile = claim(x)
    assert fragile.kind == "continuous" and fragile.method == "t"
    (other,) = fragile.alternatives
    assert other.analysis.name == "interval: sign-test interval of the median"
    assert (other.value, other.ci_low, other.ci_high) == (pytest.approx(0.425), -0.05, 1.1)
    assert fragile.verdict == HOLDS and other.verdict == INCONCLUSIVE
    assert fragile.robustness == "fragile"
    assert fragile.flips == ["analysis: “inconclusive” under the sign-test interval of the "
                             "median"]
    # shifted by +0.5 both intervals clear 0, by −0.3 neither does: robust either way
    assert claim(x + 0.5).verdict == HOLDS and claim(x + 0.5).robustness == "robust"
    assert claim(x - 0.3).verdict == INCONCLUSIVE and claim(x - 0.3).robustness == "robust"


def test_numbers_are_shown_for_readers():
    from devrl.book.numbers import readable
    # thousands set apart by a narrow no-break space, a true minus sign
    assert [readable(x) for x in (48213.3, -0.0769, 12.345, 999.9, 2.0, float("nan"))] == \
        ["48\u202f213", "−0.077", "12.3", "1\u202f000", "2", "—"]
    # a statistic and its interval share their decimals, chosen by the largest
    assert [readable(x, 1.53, 0.95, 2.1) for x in (1.53, 0.95, 2.1)] == ["1.53", "0.95", "2.10"]
    assert [readable(x, 0.001, -0.012, 0.015) for x in (0.001, -0.012, 0.015)] == \
        ["0.001", "−0.012", "0.015"]
    assert readable(62_000.0, 46_919.4, 77_080.6) == "62\u202f000"
    assert readable(3.0, float("nan"), float("nan")) == "3"


def test_the_interpretation_follows_the_claims():
    from devrl.book.reporting import interpretation
    nan = float("nan")
    holds = Claim(2, "2.3", "the tutor helps", "Δ", 1.5, 0.5, 2.5, HOLDS, "paper", 30)
    fails = Claim(2, "2.3", "ν = 10 is best", "Δ reward", -1234.5, -2000.0, -500.0, FAILS,
                  "paper", 30, "paired t over 30 trials")
    summary, details = interpretation([holds, fails])
    assert summary == ("Of the thesis' 2 statements about Figure 2.3 tested at profile paper, "
                       "1 holds and 1 does not hold.")
    # one interval notation: the comma separates the bounds, never thousands
    assert details == ["“ν = 10 is best”: does not hold; Δ reward = −1\u202f234, 95% CI "
                       "[−2\u202f000, −500] (n = 30; paired t over 30 trials)."]
    untestable = Claim(2, "2.3", "ν = 10 is best", "Δ", nan, nan, nan, "not testable at this profile",
                       "smoke", 0, "needs runs of 800 steps")
    summary, details = interpretation([holds, untestable])
    assert "1 holds and 1 is not testable at this profile" in summary
    assert details == ["“ν = 10 is best”: not testable (needs runs of 800 steps)."]



def test_an_undecided_claim_whose_estimate_points_against_the_thesis_is_said_so():
    from devrl.book.reporting import AGAINST, interpretation
    against = Claim.test(chapter=2, figure="2.3", thesis="the tutor helps", statistic="Δ",
                         value=-470.0, ci=(-1548.5, 608.5), direction="greater",
                         profile="paper", n=30)
    along = Claim.test(chapter=2, figure="2.3", thesis="the tutor helps more", statistic="Δ",
                       value=470.0, ci=(-608.5, 1548.5), direction="greater", profile="paper",
                       n=30)
    less = Claim.test(chapter=2, figure="2.3", thesis="it varies less", statistic="ratio",
                      value=1.2, ci=(0.8, 1.6), direction="less", threshold=1.0,
                      profile="paper", n=30)
    _, details = interpretation([against, along, less])
    assert [AGAINST in d for d in details] == [True, False, True]


def _reasons(lines: list[str]) -> str:
    """The "Likely reasons" sentence of a "What reproduces" text's lines."""
    return next(line for line in lines if line.startswith("Likely reasons"))


def test_the_reproduction_paragraph_gives_each_unreproduced_claim_its_reason_from_the_data():
    nan = float("nan")
    holds = Claim(4, "4.4", "CLIC beats CLIC-RND", "Δ AUC", 0.2, 0.1, 0.3, HOLDS, "paper", 10)
    fails = Claim(4, "4.5", "O1 and O6 equally", "share", 0.85, 0.8, 0.9, FAILS, "paper", 10)
    undecided = Claim(4, "4.2A", "all > O1–O3", "Δ C", 0.001, -0.012, 0.015, INCONCLUSIVE,
                      "paper", 10)
    few = Claim(4, "4.2A", "then explores", "Δ", 0.4, nan, nan, NO_VERDICT, "paper", 1,
                "t not verified for rate values at n = 1 seeds: no verdict")
    later = Claim(4, "4.7", "at 400K", "Δ", nan, nan, nan, "not testable at this profile",
                  "small", 0, "needs runs of 420,000 steps")
    flips = [{"deviation": "early_lp = 'zero'", "claim": "CLIC beats CLIC-RND", "default": HOLDS,
              "other value": FAILS, "n": 5},
             {"deviation": "reward = 'code'", "claim": "O1 and O6 equally", "default": FAILS,
              "other value": FAILS, "n": 5}]
    text = _reproduce([holds, fails, undecided, few, later], flips)
    lines = text.splitlines()
    assert lines[0].endswith("1 holds, 1 does not hold, 1 is inconclusive, 1 has no verdict "
                             "and 1 is not testable at this profile.")
    assert (f"- {NOT_REPRODUCED}: Figure 4.5, “O1 and O6 equally”: share = 0.850; no deviation of "
            "the sensitivity table changes this verdict.") in lines
    assert (f"- {UNDECIDED}: Figure 4.2A, “all > O1–O3”: Δ C = 0.001, 95% CI [−0.012, 0.015] on "
            "n = 10 crosses the claim's boundary.") in lines
    assert (f"- {NO_VERDICT_LABEL}: Figure 4.2A, “then explores”: Δ = 0.400; t not verified for "
            "rate values at n = 1 seeds: no verdict.") in lines
    assert ("- {term}`not testable at this profile`: Figure 4.7, “at 400K”: needs runs of "
            "420,000 steps.") in lines
    assert (f"- {ONLY_HERE}: Figure 4.4, “CLIC beats CLIC-RND”: its "
            "verdict is “does not hold” under early_lp = 'zero'.") in lines
    assert _reasons(lines) == ("Likely reasons, from the data: of these claims, 1 undecided have "
                         "intervals that more runs would narrow; 1 have no calibrated interval "
                         "for their values (no verdict); 1 need runs longer than this "
                         "profile's; 1 that hold depend on a deviation's default.")
    # the same failure, moved by a deviation, is explained by it
    moved = [dict(flips[1], **{"other value": HOLDS})]
    assert (f"- {NOT_REPRODUCED}: Figure 4.5, “O1 and O6 equally”: share = 0.850; its verdict is "
            "“holds” under reward = 'code' (sensitivity table): a deviation is the likely "
            "reason.") in _reproduce([fails], moved).splitlines()
    # left undecided on the sensitivity runs: reported, not taken as the reason
    weakened = [dict(flips[1], **{"other value": INCONCLUSIVE})]
    lines = _reproduce([fails], weakened).splitlines()
    assert (f"- {NOT_REPRODUCED}: Figure 4.5, “O1 and O6 equally”: share = 0.850; it is "
            "“inconclusive” under reward = 'code' on n = 5 (sensitivity table), which neither "
            "confirms nor reverses it.") in lines
    assert _reasons(lines) == ("Likely reasons, from the data: of these claims, 1 decided are "
                         "undecided under a deviation's other value, on the sensitivity "
                         "table's runs.")
    lines = _reproduce([holds], [dict(flips[0], **{"other value": INCONCLUSIVE})]).splitlines()
    assert ("- {term}`holds` (not confirmed under every deviation): Figure 4.4, “CLIC beats CLIC-RND”: "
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
    from devrl.verdicts.claims import single_run_influence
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
    fails = Claim(3, "3.3", "a beats b", "a − b", -0.5, -1.0, 0.0, FAILS, "paper", 4)
    holds = Claim(4, "4.3", "CLIC-RND first", "Δ", 0.7, 0.02, 1.38, HOLDS, "paper", 10)
    influence = [{"figure": "3.3", "claim": "a beats b", "verdict": FAILS, "unit": "run",
                  "run": 3, "without": INCONCLUSIVE}]
    influence += [{"figure": "4.3", "claim": "CLIC-RND first", "verdict": HOLDS, "unit": "seed",
                   "run": i, "without": INCONCLUSIVE} for i in (0, 1, 4, 9)]
    lines = _reproduce([fails, holds], [], influence).splitlines()
    assert (f"- {NOT_REPRODUCED}: Figure 3.3, “a beats b”: a − b = −0.50; no deviation of the "
            "sensitivity table changes this verdict; one run turns it: without run 3 it is "
            "“inconclusive”.") in lines
    assert (f"- {NARROWLY}: Figure 4.3, “CLIC-RND first”: without any one of 4 of its 10 "
            "seeds it is “inconclusive”.") in lines
    assert _reasons(lines) == ("Likely reasons, from the data: of these claims, 2 decided turn on a "
                         "single run.")
    # a verdict of another figure's claim of the same sentence is not this one's
    assert "one run turns it" not in _reproduce([fails], [], [dict(influence[0], figure="3.4")])


def test_single_run_influence_also_finds_the_run_that_keeps_a_verdict_undecided():
    from devrl.verdicts.claims import single_run_influence
    # gaps 2, 2, 2, 0: mean 1.5, [1, 2], inconclusive above 1; without run 3 the mean
    # is 2, [1.5, 2.5]: holds; without any other run it stays inconclusive
    runs = {"a": [2, 2, 2, 0], "b": [0, 0, 0, 0]}
    [claim] = _gap_claim(runs)
    assert claim.verdict == INCONCLUSIVE
    influence = single_run_influence(_gap_claim, runs)
    assert influence == [{"figure": "3.3", "claim": "a beats b", "verdict": INCONCLUSIVE,
                          "unit": "run", "run": 3, "without": HOLDS}]
    lines = _reproduce([claim], [], influence).splitlines()
    assert any(line.startswith(f"- {UNDECIDED}: Figure 3.3, “a beats b”") and
               "; one run keeps it undecided: without run 3 it is “holds”." in line
               for line in lines), lines
    assert "1 undecided are decided without a single run" in _reasons(lines)


def _reaction_claim(a, b, horizon):
    from devrl.verdicts.estimates import first_event
    estimate, note = first_event(np.array(a, float), np.array(b, float), horizon)
    return Claim.from_estimate(found=(estimate, note), chapter=2, figure="2.7", thesis="a reacts faster",
                               statistic="share a first", direction="greater", threshold=0.5,
                               profile="paper", n=len(a))


def test_a_reaction_time_that_most_pairs_never_reach_is_undecided_not_refuted():
    # 30 pairs, horizon 2000: in 26 neither reacts (censored at 2000); the 4 that do
    # all favour a. A median paired difference would be 0, [0, 0]: "does not hold".
    a = [2000.0] * 26 + [300.0, 500.0, 700.0, 900.0]
    b = [2000.0] * 26 + [1500.0, 2000.0, 2000.0, 1800.0]
    claim = _reaction_claim(a, b, 2000)
    assert claim.verdict == INCONCLUSIVE
    assert (claim.value, claim.ci_high) == (1.0, 1.0)
    assert claim.ci_low == pytest.approx(0.025 ** 0.25)  # Clopper–Pearson for 4 of 4
    assert "the 4 of 30 trials whose order is known" in claim.note
    assert "in 26 neither event happens" in claim.note and "cannot decide" in claim.note


def test_a_reaction_time_with_many_one_sided_informative_pairs_holds():
    # 20 pairs where a reacts and b never does, 2 where b is first, 8 where neither does
    a = [400.0] * 20 + [900.0, 950.0] + [2000.0] * 8
    b = [2000.0] * 20 + [800.0, 100.0] + [2000.0] * 8
    claim = _reaction_claim(a, b, 2000)
    assert claim.verdict == HOLDS and claim.value == pytest.approx(20 / 22)
    # the same pairs the other way round: b reacts faster does not hold
    assert _reaction_claim(b, a, 2000).verdict == FAILS
    # equal steps are a tie, not informative
    assert _reaction_claim([100.0] * 10, [100.0] * 10, 2000).verdict == INCONCLUSIVE


def test_a_sign_test_on_mostly_tied_counts_does_not_decide_on_four_seeds():
    from devrl.verdicts.estimates import sign
    a, b = np.array([1, 2, 1, 3, 0, 0, 0, 0, 0, 0.0]), np.zeros(10)
    (share, low, high), note = sign(a, b)
    assert (share, high) == (1.0, 1.0) and low == pytest.approx(0.025 ** 0.25)
    assert verdict(low, high, "greater", 0.5) == INCONCLUSIVE and "fewer than 6" in note
    (share, low, high), _ = sign(np.ones(10), np.zeros(10))
    assert verdict(low, high, "greater", 0.5) == HOLDS


def test_a_share_near_1_gets_an_interval_inside_its_support():
    from devrl.verdicts.estimates import interval
    # mean 0.9, sd 0.077 (a rate, not within one sd of 1): t at n = 4 reaches 1.02
    shares = np.array([0.8, 0.88, 0.95, 0.97])
    (_, low, high), _ = interval("t", shares)
    assert high > 1.0  # the t interval leaves [0, 1] ...
    (mean, low_cut, high_cut), note = interval("t", shares, support=(0.0, 1.0))
    assert (mean, low_cut, high_cut) == (pytest.approx(shares.mean()), low, 1.0)  # ... not here
    assert note == "t over 4 seeds (rate values)"


def test_float32_values_exactly_at_a_threshold_reach_it_in_any_precision():
    from devrl.clic.analysis import first_reach
    from devrl.verdicts.stats import above, at_least, below
    stored = np.array([[0.5, 0.89, 0.9, 0.95]], dtype=np.float32)  # 0.9f = 0.8999999762
    widened = stored.astype(np.float64)  # as a reader's recomputation may hold them
    assert not (widened[0, 2] >= 0.9)  # the comparison float rounding would decide
    assert first_reach(stored, 0.9).tolist() == first_reach(widened, 0.9).tolist() == [2]
    assert at_least(widened[0, 2], 0.9) and not above(widened[0, 2], 0.9)
    assert not below(widened[0, 2], 0.9) and below(widened[0, 1], 0.9)
    assert not above(np.float64(np.float32(0.1)), 0.1)  # 0.1f = 0.100000001 is not above 0.1


def test_a_verdicts_p_value_is_the_test_its_interval_inverts():
    from scipy import stats as scipy_stats

    from devrl.verdicts.decision import decision_p
    from devrl.verdicts.estimates import interval
    x = np.array([0.3, 0.1, 0.5, 0.2, -0.1, 0.4])
    estimate, _ = interval("t", x)
    # a t interval decides "mean > 0" at confidence c until it reaches 0: p is the t test's
    p = decision_p(estimate.at, "greater")
    assert p == pytest.approx(scipy_stats.ttest_1samp(x, 0.0).pvalue, rel=1e-6)
    claim = Claim.from_estimate(found=(estimate, ""), chapter=3, figure="3.3", thesis="x > 0", statistic="x",
                                direction="greater", profile="paper", n=6)
    assert claim.p_value == pytest.approx(p) and (claim.verdict == HOLDS) == (p < 0.05)
    # against a threshold above the mean it does not hold, with the same test at that value
    p_fails = decision_p(estimate.at, "greater", threshold=0.6)
    assert p_fails == pytest.approx(scipy_stats.ttest_1samp(x, 0.6).pvalue, rel=1e-6)
    # an interval never decided, and no interval at all
    assert decision_p(lambda c: (0.0, -1.0, 1.0), "greater") == 1.0
    assert decision_p(None, "greater") is None


def test_a_refutation_that_another_reading_reverses_is_called_fragile_not_a_deviation():
    fails = Claim(2, "2.5", "guidance is continuous", "min share", 0.03, 0.026, 0.033, FAILS,
                  "paper", 30)
    row = {"claim": fails.thesis, "default": FAILS, "other value": HOLDS, "n": 30,
           "deviation": "analysis: “continuous” above 0.05 → above 0.02"}
    text = _reproduce([fails], [row])
    assert "it is fragile: its verdict is “holds” under another reading (“continuous” above " \
           "0.05 → above 0.02) (sensitivity table), a reading as reasonable as the page's" in text
    assert "a deviation is the likely reason" not in text
    deviation = dict(row, deviation="noise = 'ou'")
    assert "a deviation is the likely reason" in _reproduce([fails], [deviation])


def test_the_runs_an_undecided_claim_needs_grow_as_its_effect_shrinks():
    from scipy.stats import norm

    from devrl.verdicts.power import runs_to_decide

    def claim(value, low, high, n=10, **kwargs):
        return Claim.test(chapter=3, figure="3.3", thesis="a > b", statistic="a − b",
                          value=value, ci=(low, high), direction="greater", profile="paper",
                          n=n, **kwargs)

    # estimate 0.05, half-width 0.1 toward the boundary 0: n' = 10 (0.1·2.80 / (1.96·0.05))²
    z = norm.ppf(0.975)
    expected = np.ceil(10 * (0.1 * (z + norm.ppf(0.8)) / (z * 0.05)) ** 2)
    assert runs_to_decide(claim(0.05, -0.05, 0.15)) == expected == 82
    # an effect on the boundary, or one too small to resolve in 20× the runs: infeasible
    assert runs_to_decide(claim(0.0, -0.1, 0.1)) == np.inf
    assert runs_to_decide(claim(0.002, -0.1, 0.104)) == np.inf
    # decided claims need nothing; an equivalence claim is sized to its nearer margin
    assert np.isnan(runs_to_decide(claim(0.5, 0.2, 0.8)))
    near = Claim.test(chapter=4, figure="4.4", thesis="a ≈ b", statistic="a − b", value=0.03,
                      ci=(0.01, 0.07), direction="equivalent", margin=0.05, profile="paper", n=10)
    assert runs_to_decide(near) == np.ceil(10 * (0.04 * (z + norm.ppf(0.8)) / (z * 0.02)) ** 2)


def test_every_claim_has_a_stable_id_from_its_figure_and_sentence(tmp_path):
    claim = Claim(3, "3.3", "ACTIVE-ε beats RANDOM-ε", "Δ", 0.0, -1.0, 1.0, INCONCLUSIVE,
                  "paper", 10)
    assert claim.id == "3.3-active-eps-beats-random-eps"
    write_claims(tmp_path / "c.json", [claim])
    import json
    assert json.loads((tmp_path / "c.json").read_text())[0]["id"] == claim.id
    assert read_claims(tmp_path / "c.json") == [claim]


def test_the_books_committed_claims_have_distinct_ids():
    from pathlib import Path
    claims = read_claims(Path(__file__).resolve().parent.parent / "claims.json")
    assert len({c.id for c in claims}) == len(claims)


def test_no_committed_claim_has_an_interval_outside_its_statistics_support():
    """The book's claims.json: every interval of a share (Clopper–Pearson: of trials,
    of pairs, of untied pairs) lies in [0, 1], and so does every interval of a mean
    of values in [0, 1]; every claim names its measured kind and method."""
    import json

    from devrl.runs.provenance import REPO_ROOT
    claims = json.loads((REPO_ROOT / "claims.json").read_text())
    judged = [c for c in claims if c["verdict"] != "not testable at this profile"]
    assert judged and all(c["kind"] and c["method"] for c in judged)
    for c in judged:
        one_sample_rate = c["method"] in ("t", "sign-test interval of the median") and c[
            "kind"] in ("rate", "near_bound", "binary")
        if "Clopper" in c["method"] or c["method"] == "sign test" or one_sample_rate:
            assert 0.0 <= c["ci_low"] <= c["ci_high"] <= 1.0, c["id"]
        decided = c["verdict"] != "no verdict"
        assert c["robustness"] in (("robust", "fragile", "one analysis") if decided else ("",)), c["id"]
        assert set(c["adjusted"]) == {"Holm", "BH"}, c["id"]


def test_a_claims_notation_is_typeset_and_the_rest_escaped():
    from devrl.book.reporting import math_html
    span = '<span class="math notranslate nohighlight">\\({}\\)</span>'
    assert math_html("Σ_k I_k(O1): CLIC < CLIC-RND") == span.format("\\sum_k I_k(O_1)") + \
        ": CLIC &lt; CLIC-RND"
    both = span.format("L_i \\cap L_j")
    assert math_html("after C_k(O1) ≥ 0.9: I(O1) / L_i ∩ L_j") == (
        f"after {span.format('C_k(O_1)')} ≥ 0.9: {span.format('I(O_1)')} / {both}")
    assert math_html("I think O1 is easy") == "I think O1 is easy"


def test_the_committed_claims_name_their_other_analyses_in_words():
    """What moves a verdict reads as prose on every page ("under another reading
    (…)", "under the t interval"), never as a label inside a label ("analysis: …
    under analysis: …", "under interval: …")."""
    import json

    from devrl.runs.provenance import REPO_ROOT

    moves = [m for c in json.loads((REPO_ROOT / "claims.json").read_text())
             for axis in c["axes"].values() for m in axis["moves"]]
    assert moves and not [m for m in moves if "under analysis:" in m or "under interval:" in m]


def test_values_a_few_ulps_apart_are_written_as_the_same_bytes(tmp_path):
    """Two machines' reductions of the same runs (here 0.005068006674234102 and …099, as
    Chapter 3's sign-test interval came out on two CPUs) give one claims file."""
    from devrl.verdicts.claims import alternative
    texts = []
    for value in (0.005068006674234102, 0.005068006674234099):
        claim = Claim.test(chapter=3, figure="3.5", thesis="large ε sampled most",
                           statistic="median difference", value=value,
                           ci=(-0.021092064257655124, value * 12.1), direction="greater",
                           profile="smoke", n=10)
        claim = replace(claim, alternatives=(alternative(
            Analysis.named("interval: sign-test interval of the median"),
            (value, -0.021092064257655124, value * 12.1), "greater"),))
        write_claims(tmp_path / "c.json", [claim])
        texts.append((tmp_path / "c.json").read_bytes())
    assert texts[0] == texts[1]
    (record,) = __import__("json").loads(texts[0])
    assert record["value"] == 0.005068006674 == record["alternatives"][0]["value"]
    assert read_claims(tmp_path / "c.json")[0].value == 0.005068006674
