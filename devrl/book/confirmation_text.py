"""The fresh-seed confirmation in words (:mod:`devrl.verdicts.confirmation` computes it).

It gives the sentence a page's and the book's one-minute answers start from, and the
section of a chapter page that reports it claim by claim."""

from __future__ import annotations

import numpy as np

from devrl.book.folds import folded_markdown
from devrl.book.numbers import bracket, quoted, readable
from devrl.book.terms import badge
from devrl.verdicts.claims import NOT_CONFIRMED, Claim, confirmation
from devrl.verdicts.confirmation import FROZEN_AT, POWER_PROMISED, Confirmation, FrozenChange, Share
from devrl.verdicts.decision import DECIDED, NO_VERDICT, NOT_TESTABLE

#: The path from a chapter page (in ``notebooks/``) to the book's folder, for its glossary links.
BOOK = "../book/"


def _share(s: Share) -> str:
    low, high = s.interval
    return f"{s.k} of {s.n}" + ("" if s.n == 0 else f" ({s.k / s.n:.0%}, 95% CI "
                                                   f"[{low:.0%}, {high:.0%}])")


def _confirmed(summary: Confirmation) -> str:
    """"N decided verdicts, k of N (…) are confirmed on fresh seeds", and the book's prediction."""
    text = (f"{summary.confirmed.n} decided verdicts, {_share(summary.confirmed)} are "
            "confirmed on fresh seeds")
    if summary.predicted is not None:
        text += (f"; the book predicted {summary.predicted * summary.confirmed.n:.1f} "
                 f"({summary.predicted:.0%}, at the observed effects: an optimistic reading)")
    return text


def confirmation_sentence(claims: list[Claim]) -> str:
    """How many of the claims' decided verdicts the fresh seeds confirm, in a sentence.

    The sentence gives that share with its interval, what the book predicted, and the
    claims not confirmed, named."""
    summary = Confirmation.of(claims)
    if not summary.judged:
        return ("Not yet judged on fresh seeds: the fresh runs of these claims are not all "
                "in the store (`python -m devrl confirm`).")
    text = f"Of {_confirmed(summary)}."
    if summary.not_confirmed:
        text += " Not confirmed: " + "; ".join(
            f"{quoted(c)} ({c.verdict} → {c.fresh['fresh']} on the fresh runs)"
            for c in summary.not_confirmed) + "."
    return text


def book_confirmation_sentence(claims: list[Claim]) -> str:
    """How many of the book's decided verdicts the fresh seeds confirm, in a sentence.

    Over every chapter whose claims are judged on fresh seeds, those not yet judged named;
    the claims not confirmed are counted (each chapter's answer names them). Empty before
    any chapter is judged."""
    chapters = sorted({c.chapter for c in claims})
    judged = [n for n in chapters if any(c.seeds for c in claims if c.chapter == n)]
    if not judged:
        return ""
    summary = Confirmation.of([c for c in claims if c.chapter in judged])
    text = f"Of the book's {_confirmed(summary)}"
    missing = [n for n in chapters if n not in judged]
    if missing:
        text += (f" (Chapter{'s' if len(missing) > 1 else ''} "
                 f"{' and '.join(map(str, missing))} not yet judged)")
    count = len(summary.not_confirmed)
    if count:
        text += (f"; {count} {'is' if count == 1 else 'are'} not confirmed, named under "
                 f"{'its' if count == 1 else 'their'} chapter")
    return text + "."


def _verdict_and_value(verdict: str, value: float, low: float, high: float) -> str:
    if np.isnan(value):
        return badge(verdict, BOOK)
    shown = [readable(x, value, low, high) for x in (value, low, high)]
    interval = "" if not (np.isfinite(low) and np.isfinite(high)) else f" {bracket(*shown[1:])}"
    return f"{badge(verdict, BOOK)} {shown[0]}{interval}"


def _outcome(c: Claim) -> str:
    found = confirmation(c)
    if found == NOT_CONFIRMED:
        return f"not confirmed ({c.verdict} → {c.fresh['fresh']})"
    return found or ("no verdict on the book's runs" if c.verdict == NO_VERDICT else
                     "not testable" if c.verdict == NOT_TESTABLE else "")


def confirmation_section(claims: list[Claim], aa: Share | None,
                         changes: list[FrozenChange] | None) -> str:
    """A chapter page's "Fresh seeds" section (Markdown).

    It says what was run and which analysis judges it, and gives the confirmation, the open
    claims the pooled runs were expected to decide, the A/A comparison, every change to the
    analysis since it was frozen with both verdicts, and a table of each claim on the book's,
    the fresh and the pooled runs."""
    judged = [c for c in claims if c.seeds]
    if not judged:
        return (f"{confirmation_sentence(claims)} Each claim's robustness on the *seeds* axis "
                "reads *not yet tested* until they are; the analysis that will judge them is "
                f"frozen at commit `{FROZEN_AT}`.")
    n, pooled = judged[0].fresh["n_fresh"], judged[0].fresh["n_pooled"]
    summary = Confirmation.of(claims)
    lines = [f"Every configuration this page's claims read was run again on {n} new seeds "
             f"(runs {pooled - n}–{pooled - 1}: indices the book never used), and each claim "
             f"was judged on them alone and pooled with the book's by the analysis frozen at "
             f"commit `{FROZEN_AT}` (each claim's statistic, window, threshold, margin and "
             "interval method as they stood when the fresh runs started, and the smallest "
             "effects of interest declared before any was judged). The sensitivity table's "
             "deviations and other settings were not run again.", "",
             confirmation_sentence(claims), ""]
    decidable = summary.decidable
    opened = [c for c in judged if c.seeds and c.verdict not in DECIDED
              and c.verdict not in (NO_VERDICT, NOT_TESTABLE)]
    decided_now = sum(c.fresh["pooled"] in DECIDED for c in opened)
    if decidable.n:
        lines += [f"Of the open claims whose runs-to-decide was at most the pooled {pooled}, "
                  f"the pooled runs decide {decidable.k} of {decidable.n} (the book promised "
                  f"{POWER_PROMISED:.0%} at the observed effect).", ""]
    elif opened:
        lines += [f"No open claim's runs-to-decide was at most the pooled {pooled}; the pooled "
                  f"runs decide {decided_now} of the {len(opened)} open claims all the same.", ""]
    if aa is not None and aa.n:
        lines += [f"A/A: each comparison's statistic between the book's runs of one "
                  f"configuration and its own fresh runs (two samples of the same thing), "
                  f"through the same gate, decides {_share(aa)}; the machinery's false-decision "
                  f"rate on this chapter's data is at most {aa.interval[1]:.0%} at 95% (goal: "
                  "5%).", ""]
    if changes is None:
        lines += ["The fresh runs' judgment by the frozen commit's own code is not recorded yet "
                  "(`python -m devrl confirm --frozen`).", ""]
    elif not changes:
        lines += [f"No claim's analysis changed since `{FROZEN_AT}`: the frozen commit's own "
                  "code, run on the fresh runs, gives every claim the verdict shown here.", ""]
    else:
        lines += ["Changes to the analysis since it was frozen, with each claim's verdict on "
                  "the fresh runs under both:", ""]
        for change in changes:
            moved = "; ".join(f"{k}: {old!r} → {new!r}" for k, old, new in change.fields) or (
                "the verdict's rule")
            lines.append(f"- {change.claim}: {moved}; frozen analysis: {change.frozen}, "
                         f"today's: {change.now}.")
        lines.append("")
    table = ["| figure | thesis claim | book | fresh | pooled | outcome |",
             "|---|---|---|---|---|---|"]
    for c in judged:
        low, high = c.fresh["fresh_ci"]
        table.append(f"| {c.figure} | {c.thesis} | {badge(c.verdict, BOOK)} | "
                     f"{_verdict_and_value(c.fresh['fresh'], c.fresh['fresh_value'], low, high)}"
                     f" | {badge(c.fresh['pooled'], BOOK)} | {_outcome(c)} |")
    fold = (f"Each of the {len(judged)} claims on the book's, the fresh and the pooled runs, "
            "with its outcome (table)")
    return "\n".join(lines + [folded_markdown(fold, "\n".join(table))]) + "\n"

