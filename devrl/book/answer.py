"""The book's answer on its first page (``book/answer.md``, included by ``book/intro.md``).

Written by ``python -m devrl regenerate`` from ``claims.json``, beside the scorecard: what the
thesis' claims come to, then per chapter its main findings (:attr:`devrl.chapters.ChapterSpec.findings`)
with their verdicts, the claims that do not reproduce and why the undecided ones cannot be
decided at the thesis' protocol, each claim linked to its row on its chapter's page.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from devrl.book.confirmation_text import book_confirmation_sentence
from devrl.book.numbers import quoted
from devrl.book.reporting import (
    claim_anchors,
    finding_claims,
    findings_by_verdict,
    math_markdown,
    variant,
)
from devrl.book.terms import badge
from devrl.chapters import CHAPTERS
from devrl.runs.files import atomic_write
from devrl.verdicts.claims import NOT_CONFIRMED, Claim, confirmation
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE
from devrl.verdicts.power import runs_to_decide
from devrl.verdicts.records import read_claims


def _link(text: str, page: str, anchor: str) -> str:
    return f'<a href="../notebooks/{page}.html#{anchor}">{text}</a>'


def _finding_row(finding: str, claims: list[Claim], anchors: dict[int, str], page: str) -> str:
    """A finding's row of a chapter's answer table (Markdown).

    Its sentence, linked to its first claim, and each verdict with the variants that get it, each
    linked to its claim."""
    mine = finding_claims(claims, finding)
    first = anchors[id(mine[0])]
    verdicts = []
    for verdict, group in findings_by_verdict(claims, finding):
        links = ", ".join(_link(variant(c, finding), page, anchors[id(c)]) for c in group)
        verdicts.append(badge(verdict) + (f" {links}" if len(mine) > 1 else ""))
    return f"| {_link(finding, page, first)} | {' · '.join(verdicts)} |"


def _undecided(claims: list[Claim]) -> str:
    """Why a chapter's undecided claims are undecided at the thesis' protocol, as a sentence."""
    open_ = [c for c in claims if c.verdict == INCONCLUSIVE]
    none = [c for c in claims if c.verdict == NO_VERDICT]
    later = [c for c in claims if c.verdict == NOT_TESTABLE]
    if not open_ + none + later:
        return "Every claim is decided at the thesis' protocol."
    parts = []
    if open_:
        decidable = sum(np.isfinite(runs_to_decide(c)) for c in open_)
        parts.append((len(open_), "whose 95% interval straddles the claim's boundary "
                      f"({decidable} of them decidable with more runs at the observed effect)"))
    if none:
        parts.append((len(none), "with no interval whose coverage is verified for their values "
                      "at this number of runs (no verdict)"))
    if later:
        parts.append((len(later), "whose runs end before the thesis' time point"))
    total = len(open_ + none + later)
    said = (f"{total} {'claim' if total == 1 else 'claims'} {parts[0][1]}" if len(parts) == 1
            else f"{total} claims: " + "; ".join(f"{n} {text}" for n, text in parts))
    return f"**Cannot be decided at the thesis' protocol:** {said}."


def chapter_answer(claims: list[Claim], page: str) -> list[str]:
    """A chapter's part of the answer (Markdown lines).

    ``claims``: all the chapter's, in its page's order (their anchors there,
    :func:`devrl.book.reporting.claim_anchors`)."""
    spec = CHAPTERS[claims[0].chapter]
    anchors = {id(c): a for c, a in zip(claims, claim_anchors(claims))}
    counts = Counter(c.verdict for c in claims)
    lines = [f"### Chapter {spec.number}: {spec.title}", "",
             f"{counts[HOLDS]} of {len(claims)} claims hold, {counts[FAILS]} "
             f"{'does' if counts[FAILS] == 1 else 'do'} not, "
             f"{len(claims) - counts[HOLDS] - counts[FAILS]} cannot be decided.", "",
             "| the thesis' main findings | verdict |", "|---|---|"]
    lines += [_finding_row(f, claims, anchors, page) for f in spec.findings
              if finding_claims(claims, f)]
    refuted = [c for c in claims if c.verdict == FAILS]
    lines += ["", "**Does not reproduce:** " + ("none." if not refuted else "; ".join(
        _link(math_markdown(quoted(c)), page, anchors[id(c)]) for c in refuted) + "."), "",
        _undecided(claims), ""]
    if any(c.seeds for c in claims):
        unconfirmed = [c for c in claims if confirmation(c) == NOT_CONFIRMED]
        lines += ["**Not confirmed on fresh seeds:** " + ("none." if not unconfirmed else "; ".join(
            f"{_link(math_markdown(quoted(c)), page, anchors[id(c)])} ({c.verdict} → "
            f"{c.fresh['fresh']})" for c in unconfirmed) + "."), ""]
    return lines


def answer_text(claims: list[Claim], notebooks: dict[int, Path]) -> str:
    """The answer (Markdown): the book's counts and confirmation, then each chapter's.

    The confirmation on fresh seeds once a chapter is judged
    (:func:`devrl.book.confirmation_text.book_confirmation_sentence`); each chapter's part is
    :func:`chapter_answer`."""
    counts = Counter(c.verdict for c in claims)
    undecided = len(claims) - counts[HOLDS] - counts[FAILS]
    chapters = [n for n in CHAPTERS if any(c.chapter == n for c in claims)]
    lines = ["## The answer", "",
             f"Of the thesis' {len(claims)} claims about its figures, each judged on the "
             f"regenerated runs at the thesis' protocol, **{counts[HOLDS]} hold, "
             f"{counts[FAILS]} do not and {undecided} cannot be decided** there (their "
             "intervals straddle the claim's boundary, or no calibrated interval exists for "
             "their values). The main findings of each chapter's conclusion, what does not "
             "reproduce and why the rest stays open, each linked to its claim ("
             "{doc}`every claim on the scorecard <scorecard>`):", ""]
    seeds = book_confirmation_sentence(claims)
    lines += [f"**On fresh seeds.** {seeds}", ""] if seeds else []
    for chapter in chapters:
        mine = [c for c in claims if c.chapter == chapter]
        lines += chapter_answer(mine, notebooks[chapter].stem)
    return "\n".join(lines).rstrip() + "\n"


def write_answer(claims_path: Path, notebooks: dict[int, Path], path: Path) -> None:
    """Write the answer of the claims in ``claims_path`` to ``path`` (:func:`answer_text`)."""
    text = answer_text(read_claims(claims_path), notebooks).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: handle.write(text))
