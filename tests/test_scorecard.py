"""The scorecard page: its counts are claims.json's and its rows link to the
section of the chapter page that holds each claim's figure and to the claim's row."""

import json

import numpy as np

from devrl.book.scorecard import figure_anchors, scorecard
from devrl.verdicts.claims import Alternative, Claim
from devrl.verdicts.estimates import Analysis


def _claim(chapter, figure, verdict, profile="small"):
    nan = float("nan")
    return Claim(chapter, figure, f"claim of {figure}", "s", nan, nan, nan, verdict, profile, 4)


def _thesis(claim: Claim, page: str) -> str:
    """A claim's cell: its sentence, linked to its row on its chapter's page."""
    anchor = "claim-" + claim.id.lower().replace(".", "-")  # 4.2A-claim-of-4.2A: claim-4-2a-…
    return f'<a href="../notebooks/{page}.html#{anchor}">{claim.thesis}</a>'


def _row(page: str, claim: Claim, chapter_page: str = "ch4") -> str:
    """The scorecard's row of ``claim``."""
    return next(line for line in page.splitlines() if _thesis(claim, chapter_page) in line)


def _notebook(tmp_path, name, headings):
    cells = [{"cell_type": "markdown", "source": [f"## {h}\n", "text\n"]} for h in headings]
    path = tmp_path / f"{name}.ipynb"
    path.write_text(json.dumps({"cells": cells + [{"cell_type": "code", "source": ["x = 1"]}]}))
    return path


def test_counts_and_links_follow_the_claims(tmp_path):
    notebooks = {2: _notebook(tmp_path, "ch2", ["Outcomes per trial (Figure 2.4)"]),
                 4: _notebook(tmp_path, "ch4", ["Imitating Bob (Figure 4.2)", "Deviations"])}
    claims = [_claim(2, "2.4", "holds"), _claim(2, "2.4", "inconclusive"),
              _claim(4, "4.2A", "holds"), _claim(4, "4.2B", "not testable at this profile")]
    page = scorecard(claims, notebooks)
    assert "| 2 | 1 | 0 | 1 | 0 | 0 | 2 |" in page and "| **all** | 2 | 0 | 1 | 0 | 1 | 4 |" in page
    assert '<a href="../notebooks/ch4.html#imitating-bob-figure-4-2">4.2B</a>' in page
    assert page.count("../notebooks/ch2.html#outcomes-per-trial-figure-2-4") == 2
    # each row's claim links to its own row there, a repeated id made unique
    assert f"4.2B</a> | {_thesis(claims[3], 'ch4')}<br>" in page
    assert page.count("ch2.html#claim-2-4-claim-of-2-4") == 2
    assert "ch2.html#claim-2-4-claim-of-2-4-2" in page
    flipped = scorecard([_claim(2, "2.4", "does not hold")] + claims[1:], notebooks)
    assert "| 2 | 0 | 1 | 1 | 0 | 0 | 2 |" in flipped


def test_figure_anchors_are_the_sections_html_ids(tmp_path):
    notebook = _notebook(tmp_path, "ch3", ["What ACTIVE-ε practises (Figure 3.5)"])
    assert figure_anchors(notebook) == {"3.5": "what-active-practises-figure-3-5"}


def test_a_comparison_shows_the_other_profiles_verdicts_and_counts_the_changes(tmp_path):
    notebooks = {4: _notebook(tmp_path, "ch4", ["Imitating Bob (Figure 4.2)"])}
    claims = [_claim(4, "4.2A", "holds", "paper"), _claim(4, "4.2B", "holds", "paper"),
              _claim(4, "4.2C", "inconclusive", "paper")]
    small = [_claim(4, "4.2A", "holds"), _claim(4, "4.2B", "not testable at this profile"),
             _claim(4, "4.2C", "does not hold")]
    page = scorecard(claims, notebooks, {4: small})
    assert "| 4 | 2 | 0 | 1 | 0 | 0 | 3 |" in page and "| 4 at small | 1 | 1 | 0 | 0 | 1 | 3 |" in page
    assert "| **all** | 2 | 0 | 1 | 0 | 0 | 3 |" in page  # the book's claims only
    assert "2 of 3 verdicts differ, 1 of them because the claim was not testable" in page
    holds = ('<a class="devrl-term" href="glossary.html#term-holds">'  # the glossary's entry
             '<span class="verdict verdict-holds">holds</span></a>')
    # the other profile's verdict on the claim's second line, in bold where it differs
    assert f"{holds} | — | one analysis |" in _row(page, claims[0])
    assert "p — · " in _row(page, claims[0]) and "at small: holds</small>" in _row(page, claims[0])
    assert "at small: <b>not testable at this profile</b>" in _row(page, claims[1])
    # a claim the other profile lacks is shown as such and not counted as a change
    page = scorecard(claims, notebooks, {4: small[:2]})
    row = _row(page, claims[2])
    assert row.endswith('<a class="devrl-term" href="glossary.html#term-inconclusive">'
                        '<span class="verdict verdict-inconclusive">inconclusive</span></a> '
                        "| — | one analysis |")
    assert ('<span class="devrl-adjusted">Holm inconclusive · BH inconclusive</span>' in row
            and "at small: —</small>" in row)
    assert "1 of 3 verdicts differ" in page
    assert "at small" not in scorecard(claims, notebooks)


def test_the_adjusted_verdicts_follow_holm_and_benjamini_hochberg_by_hand(tmp_path):
    """Holm multiplies the k-th smallest of m p-values by m − k + 1, Benjamini–
    Hochberg by m / k (each made monotone); a decided claim survives below 0.05."""
    from devrl.verdicts.power import adjusted_verdicts
    from devrl.verdicts.stats import benjamini_hochberg, holm

    def claim(verdict, p):
        return Claim(3, "3.3", f"c{p}", "s", 0.0, 0.0, 0.0, verdict, "paper", 10, "", p)

    np.testing.assert_allclose(holm([0.01, 0.02, 0.03, 0.04, 0.5]), [0.05, 0.08, 0.09, 0.09, 0.5])
    np.testing.assert_allclose(benjamini_hochberg([0.01, 0.02, 0.03, 0.04, 0.5]),
                               [0.05, 0.05, 0.05, 0.05, 0.5])
    claims = [claim("holds", 0.001), claim("does not hold", 0.012), claim("holds", 0.015),
              claim("holds", 0.04), claim("inconclusive", 0.5)]
    # Holm: 0.005, 0.048, 0.045 → 0.048 (non-decreasing), 0.08, 0.5
    assert adjusted_verdicts(claims, "Holm") == ["holds", "does not hold", "holds",
                                                 "inconclusive", "inconclusive"]
    # BH: 0.005, 0.025, 0.025, 0.05, 0.5
    assert adjusted_verdicts(claims, "BH") == ["holds", "does not hold", "holds",
                                               "inconclusive", "inconclusive"]
    # a decided claim without a p-value gets no adjusted verdict
    assert adjusted_verdicts([claim("holds", None)], "Holm") == [None]


def test_an_open_claim_says_the_runs_that_would_decide_it_and_their_cost(tmp_path):
    notebooks = {3: _notebook(tmp_path, "ch3", ["Success (Figure 3.3)"])}
    open_claim = Claim.test(chapter=3, figure="3.3", thesis="a > b", statistic="a − b",
                            value=0.05, ci=(-0.05, 0.15), direction="greater", profile="paper",
                            n=10)
    hopeless = Claim.test(chapter=3, figure="3.3", thesis="c > d", statistic="c − d",
                          value=0.0, ci=(-0.1, 0.1), direction="greater", profile="paper", n=10)
    page = scorecard([open_claim, hopeless], notebooks, cost_per_run={3: 3600.0})
    # 72 more of an hour
    assert "to decide: ≈ 82 runs (now 10), ≈ 72.0 h per configuration</small>" in page
    assert "to decide: no feasible number at the observed effect</small>" in page


def test_the_headline_says_what_holds_what_does_not_and_what_more_runs_could_decide(tmp_path):
    notebooks = {3: _notebook(tmp_path, "ch3", ["Success (Figure 3.3)"])}
    kwargs = dict(chapter=3, figure="3.3", statistic="a − b", direction="greater",
                  profile="paper", n=10)
    claims = [Claim.test(thesis="a > b", value=0.2, ci=(0.1, 0.3), **kwargs),
              Claim.test(thesis="c > d", value=-0.2, ci=(-0.3, -0.1), **kwargs),
              Claim.test(thesis="e > f", value=0.05, ci=(-0.05, 0.15), **kwargs),  # ≈ 82 runs
              Claim.test(thesis="g > h", value=0.0, ci=(-0.1, 0.1), **kwargs)]  # none feasible
    page = scorecard(claims, notebooks)
    assert ("- **Chapter 3** (Accuracy-based curriculum learning (ABCL), at `paper`): 1 of 4 "
            "claims hold, 1 does not (Figure 3.3, “c > d”) and 2 are inconclusive (2 of them "
            "with a bound ruled out, 1 decidable with more runs at the observed effect). Of the "
            "2 decided verdicts, 0 robust on every axis measured and 2 with no axis measured "
            "(column *robustness*).") in page
    assert "| 0.200 [0.100, 0.300] |" in page  # the value and its interval


def test_an_interval_with_thousands_is_written_unambiguously():
    from devrl.book.reporting import interval_text
    claim = Claim.test(chapter=2, figure="2.7", thesis="x", statistic="s", value=-470.0,
                       ci=(-1549.0, 609.0), direction="greater", profile="paper", n=30)
    # the comma only separates the bounds: thousands are set apart by a narrow space
    assert interval_text(claim) == "−470 [−1\u202f549, 609]"


def test_a_page_opens_with_its_headline_and_the_verdicts_that_do_not_stand():
    from dataclasses import replace

    from devrl.book.reporting import page_headline

    kwargs = dict(chapter=3, figure="3.3", statistic="a − b", direction="greater",
                  profile="paper", n=10)
    holds = Claim.test(thesis="a > b", value=0.2, ci=(0.1, 0.3), **kwargs)
    fragile = replace(holds, thesis="e > f", alternatives=(
        Alternative(Analysis(interval="sign test"), "inconclusive", 0.2, -0.1, 0.4),))
    refuted = Claim.test(thesis="c > d", value=-0.2, ci=(-0.3, -0.1), **kwargs)
    text = page_headline([holds, fragile, refuted])
    assert text.startswith("**In one minute.** **Chapter 3** (Accuracy-based curriculum "
                           "learning (ABCL), at `paper`): 2 of 3 claims hold")
    assert text.splitlines()[2:] == [
        "- Figure 3.3, “e > f”: holds, a − b = 0.200 [0.100, 0.300]; analysis: “inconclusive” "
        "under the sign test.",
        "- Figure 3.3, “c > d”: does not hold, a − b = −0.200 [−0.300, −0.100]."]
    assert "The headline is written once" in page_headline([])
