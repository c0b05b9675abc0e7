"""Fresh seeds: the runs that confirm the claims are the next indices of the same
configurations, added without touching the book's; each claim is confirmed, not
confirmed (which way) or, open, decided by the pooled runs; the book's predicted
confirmation on a hand-worked effect; the A/A comparison's false decisions; a
change to the analysis after the fresh runs listed with both verdicts."""

import numpy as np
import pytest
from scipy import stats as scipy_stats

from devrl.book.confirmation_text import confirmation_section, confirmation_sentence
from devrl.verdicts.claims import (
    CONFIRMED,
    NOT_CONFIRMED,
    POOLED_DECIDES,
    POOLED_OPEN,
    Claim,
    confirmation,
    with_seeds,
)
from devrl.verdicts.confirmation import (
    Confirmation,
    Share,
    aa_decisions,
    frozen_changes,
    predicted_confirmation,
    with_fresh_runs,
)
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE
from devrl.verdicts.estimates import named_samples


def _claim(thesis, low, high, value=None, **kwargs):
    value = (low + high) / 2 if value is None else value
    chapter = kwargs.pop("chapter", 4)
    return Claim.test(chapter=chapter, figure=kwargs.pop("figure", f"{chapter}.4"),
                      thesis=thesis, statistic="a − b", value=value,
                      ci=(low, high), direction=kwargs.pop("direction", "greater"),
                      profile="paper", n=kwargs.pop("n", 10), **kwargs)


def test_fresh_runs_are_the_next_indices_and_leave_the_book_runs_untouched(tmp_path):
    """Chapter 3 at smoke (2 runs per strategy): its fresh runs are runs 2 and 3 of
    the same configurations, computed through the store; the book's runs 0 and 1
    keep their bytes; ``status`` counts the fresh runs stored."""
    from devrl.abcl import experiments
    from devrl.runs.fresh import fresh_runs
    from devrl.runs.profiles import get_profile
    from devrl.runs.status import survey
    from devrl.runs.store import ResultStore
    from devrl.verdicts.confirmation import fresh_stored, pooled_results

    smoke, store = get_profile("smoke"), ResultStore(tmp_path)
    experiments.results(smoke, store)
    book = {p: p.read_bytes() for p in sorted(tmp_path.rglob("run_*"))}
    assert {p.stem for p in book} == {"run_0", "run_1"}
    (fresh,) = fresh_runs(3, smoke)
    assert list(fresh.indices) == [2, 3] and not fresh_stored(3, smoke, store)
    assert survey(3, smoke, store).fresh == (0, 6)
    assert pooled_results(3, smoke, store) is None  # nothing is computed to judge them
    fresh.compute(smoke, store)
    assert all(p.read_bytes() == data for p, data in book.items())
    stored = sorted(p.stem for p in tmp_path.rglob("run_*.json"))
    assert stored == sorted(["run_0", "run_1", "run_2", "run_3"] * 3)
    assert survey(3, smoke, store).fresh == (6, 6)
    assert "fresh runs 6 of 6 stored" in survey(3, smoke, store).summary()
    runs, n = pooled_results(3, smoke, store)
    assert n == 2 and all(len(found) == 4 for found in runs.values())
    again = experiments.results(smoke, store, runs=4)
    assert all([r.record["run"] for r in again[s]] == [0, 1, 2, 3] for s in again)


def test_each_claim_is_confirmed_not_confirmed_or_decided_by_the_pooled_runs():
    book = [_claim("both", 0.1, 0.5), _claim("book only", 0.1, 0.5),
            _claim("open", -0.1, 0.5), _claim("still open", -0.1, 0.5)]
    fresh = [_claim("both", 0.2, 0.6), _claim("book only", -0.2, 0.3),
             _claim("open", 0.0, 0.4), _claim("still open", -0.3, 0.2)]
    pooled = [_claim("both", 0.2, 0.4), _claim("book only", 0.05, 0.3),
              _claim("open", 0.05, 0.4), _claim("still open", -0.1, 0.3)]
    judged = with_seeds(book, fresh, pooled)
    assert [confirmation(c) for c in judged] == [CONFIRMED, NOT_CONFIRMED, POOLED_DECIDES,
                                                 POOLED_OPEN]
    assert judged[1].seeds["fresh"] == INCONCLUSIVE and judged[1].seeds["pooled"] == HOLDS
    # the seeds axis: the claim not confirmed is fragile, named by its fresh runs
    assert judged[0].robustness == "robust" and judged[1].robustness == "fragile"
    assert judged[1].flips == ["seeds: “inconclusive” on the 10 fresh runs"]
    summary = Confirmation.of(judged)
    assert (summary.confirmed.k, summary.confirmed.n) == (1, 2)
    assert [c.thesis for c in summary.not_confirmed] == ["book only"]
    sentence = confirmation_sentence(judged)
    assert sentence.startswith("Of 2 decided verdicts, 1 of 2 (50%, 95% CI [1%, 99%]) are "
                               "confirmed on fresh seeds")
    assert "Figure 4.4, “book only” (holds → inconclusive on the fresh runs)" in sentence
    with pytest.raises(ValueError, match="fresh runs gave"):
        with_seeds(book, list(reversed(fresh)), pooled)


def test_with_fresh_runs_evaluates_the_fresh_runs_alone_and_pooled():
    """The page's evaluation on runs n … 2n − 1 alone, then on all 2n."""
    seen = []

    def evaluate(results):
        seen.append(results["A"])
        values = np.array(results["A"], dtype=float)
        return [_claim("mean above 0", values.min(), values.max(), float(values.mean()))]

    book = [_claim("mean above 0", 1.0, 4.0)]
    judged, fresh = with_fresh_runs(book, evaluate, ({"A": [1, 2, 3, -1, 5, 6]}, 3))
    assert seen == [[-1, 5, 6], [1, 2, 3, -1, 5, 6]]
    assert [c.value for c in fresh] == [pytest.approx(10 / 3)]
    assert judged[0].seeds["fresh"] == INCONCLUSIVE and judged[0].seeds["pooled"] == INCONCLUSIVE
    assert with_fresh_runs(book, evaluate, None) == (book, [])


def test_the_predicted_confirmation_on_a_hand_worked_effect_and_spread():
    """0.3 [0.1, 0.5] above 0: se = 0.2 / 1.96, and a fresh set of the same size
    decides it again when its estimate is above 1.96 se: Φ(0.3 / se − 1.96) =
    Φ(0.98) = 0.836. A refuted claim, mirrored; an undecided one, none."""
    c = _claim("x", 0.1, 0.5, 0.3)
    assert predicted_confirmation(c) == pytest.approx(scipy_stats.norm.cdf(0.98), abs=1e-3)
    assert predicted_confirmation(c) == pytest.approx(0.836, abs=1e-3)
    refuted = _claim("y", -0.5, -0.1, -0.3)
    assert refuted.verdict == FAILS
    assert predicted_confirmation(refuted) == pytest.approx(0.836, abs=1e-3)
    assert predicted_confirmation(_claim("z", -0.1, 0.5)) is None


def _comparison(rng, n, shift):
    """A paired comparison claim whose two samples' values ride along."""
    a, b = rng.normal(shift, 1, n), rng.normal(0, 1, n)
    c = _claim("a beats b", -1.0, 1.0, method="paired t", values=named_samples(a, b))
    return c


def test_the_aa_comparison_decides_about_5_percent_of_same_distribution_pairs():
    """Book and fresh samples drawn from one distribution: the gate decides ≈ 5% of
    the A/A comparisons; with the fresh runs shifted by one sd, far more."""
    rng = np.random.default_rng(0)
    book = [_comparison(rng, 10, 0.0) for _ in range(400)]
    fresh = [_comparison(rng, 10, 0.0) for _ in range(400)]
    same = aa_decisions(book, fresh)
    assert same.n == 800 and 0.025 <= same.k / same.n <= 0.075
    shifted = [_comparison(rng, 10, 1.0) for _ in range(400)]
    moved = aa_decisions(book, shifted)
    assert moved.k / moved.n > 0.25  # sample a moved, sample b did not
    low, high = Share(same.k, same.n).interval
    assert low < same.k / same.n < high


def _event_comparison(rng, n, scale, method):
    """A claim comparing two samples of times to an event, censored (∞) after 100 steps,
    or of counts that are mostly 0 (the sign test's ties)."""
    if method == "sign test":
        a, b = rng.poisson(scale * 0.5, n).astype(float), rng.poisson(0.5, n).astype(float)
    else:
        a, b = rng.exponential(60 * scale, n), rng.exponential(60, n)
        a[a >= 100], b[b >= 100] = np.inf, np.inf
    return _claim("a first", 0.0, 1.0, method=method, values=named_samples(a, b))


@pytest.mark.parametrize("method", ["Clopper–Pearson of the paired first event", "sign test"])
def test_the_aa_comparison_of_first_events_and_signs_decides_at_most_5_percent(method):
    """Censored times to an event and mostly tied counts, book and fresh from one
    distribution: the paired first-event and sign tests decide at most ≈ 5% of the A/A
    comparisons (they are exact, so conservative); with the fresh runs' events four
    times slower (or their counts four times higher), many more."""
    rng = np.random.default_rng(1)
    book = [_event_comparison(rng, 30, 1.0, method) for _ in range(300)]
    same = aa_decisions(book, [_event_comparison(rng, 30, 1.0, method) for _ in range(300)])
    assert same.n >= 550 and same.k / same.n <= 0.06
    moved = aa_decisions(book, [_event_comparison(rng, 30, 4.0, method) for _ in range(300)])
    assert moved.k / moved.n > 0.25


def test_a_change_to_the_analysis_after_the_fresh_runs_is_listed_with_both_verdicts():
    """A threshold raised from 0.5 to 0.6 after the fresh runs: the claim is listed
    with its verdict on them under the frozen analysis and today's."""
    now = [_claim("share above the bar", 0.55, 0.7, threshold=0.6),
           _claim("unchanged", 0.1, 0.5)]
    frozen = [{**{k: getattr(now[0], k) for k in ("figure", "thesis", "statistic", "direction",
                                                   "margin", "method", "kind", "note")},
               "threshold": 0.5, "verdict": HOLDS},
              {**{k: getattr(now[1], k) for k in ("figure", "thesis", "statistic", "direction",
                                                   "threshold", "margin", "method", "kind",
                                                   "note")}, "verdict": HOLDS}]
    (change,) = frozen_changes(frozen, now)
    assert change.fields == (("threshold", 0.5, 0.6),)
    assert (change.frozen, change.now) == (HOLDS, INCONCLUSIVE)
    judged = with_seeds(now, now, now)
    section = confirmation_section(judged, Share(1, 40), [change])
    assert ("- 4.4-share-above-the-bar: threshold: 0.5 → 0.6; frozen analysis: holds, "
            "today's: inconclusive.") in section
    assert "decides 1 of 40 (2%, 95% CI [0%, 13%])" in section


def test_the_books_answer_starts_from_its_confirmation_over_every_judged_chapter():
    """Chapter 4: 2 decided, 1 confirmed; Chapter 2: 1 decided, confirmed; Chapter 3 not yet
    judged. The book: 2 of 3 confirmed, Chapter 3 named as not judged; the answer names the
    claim not confirmed under its chapter, linked to its row."""
    from pathlib import Path

    from devrl.book.answer import answer_text
    from devrl.book.confirmation_text import book_confirmation_sentence

    def chapter(number, *theses):
        book = [_claim(t, 0.1, 0.5, chapter=number) for t in theses]
        fresh = [_claim(t, *((-0.2, 0.3) if t == "book only" else (0.2, 0.6)), chapter=number)
                 for t in theses]
        return with_seeds(book, fresh, book)

    judged = chapter(4, "both", "book only") + chapter(2, "alike")
    unjudged = [_claim("later", 0.1, 0.5, chapter=3)]
    sentence = book_confirmation_sentence(judged + unjudged)
    assert sentence.startswith("Of the book's 3 decided verdicts, 2 of 3 (67%, 95% CI [9%, 99%]) "
                               "are confirmed on fresh seeds; the book predicted ")
    assert sentence.endswith(" (Chapter 3 not yet judged); 1 is not confirmed, named under "
                             "its chapter.")
    assert book_confirmation_sentence(unjudged) == ""
    notebooks = {n: Path(f"ch{n}_page.ipynb") for n in (2, 3, 4)}
    answer = answer_text(judged + unjudged, notebooks)
    assert f"**On fresh seeds.** {sentence}" in answer
    chapter_4 = answer[answer.index("### Chapter 4"):]
    assert ("**Not confirmed on fresh seeds:** <a href=\"../notebooks/ch4_page.html#claim-4-4-"
            "book-only\">Figure 4.4, “book only”</a> (holds → inconclusive)." in chapter_4)
    chapter_2 = answer[answer.index("### Chapter 2"):answer.index("### Chapter 3")]
    assert "**Not confirmed on fresh seeds:** none." in chapter_2
    assert "fresh seeds" not in answer[answer.index("### Chapter 3"):answer.index("### Chapter 4")]
