"""The reproduction scorecard: every claim of the book with its verdict, one page.

Written by ``python -m devrl regenerate`` from ``claims.json`` (the claims the
chapters' notebooks computed), so it cannot disagree with them: counts per
chapter and overall, then one static table per chapter whose rows link to
the section of the chapter page that holds the claim's figure (the figure) and
to the claim's row in the table under it (the claim), with each claim's
p-value and its verdict after a Holm or Benjamini–Hochberg adjustment over all
the book's claims. Where the same
claims were also computed on a chapter's runs at another profile (``claims/small/``,
see :func:`devrl.book.build.compare_claims`), its table shows those verdicts beside the
book's and says how many differ: what the longer runs changed.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
from docutils.nodes import make_id

from devrl.book.confirmation_text import book_confirmation_sentence
from devrl.book.reporting import (
    claim_anchors,
    interval_text,
    math_html,
    one_minute,
    robustness_label,
    robustness_text,
)
from devrl.book.terms import badge
from devrl.chapters import CHAPTERS
from devrl.runs.files import atomic_write
from devrl.runs.progress import duration
from devrl.verdicts.claims import AXES, Claim
from devrl.verdicts.confirmation import Confirmation, Share, stored_aa
from devrl.verdicts.decision import NOT_TESTABLE, VERDICTS
from devrl.verdicts.power import ADJUSTMENTS, adjusted_verdicts, runs_to_decide
from devrl.verdicts.records import read_claims

_FIGURE_HEADING = re.compile(r"^#{2,3} (.+\(Figures? (\d\.\d)[^)]*\))\s*$", re.MULTILINE)


def figure_anchors(notebook: Path) -> dict[str, str]:
    """The HTML id of the section whose heading names each figure, in a chapter notebook.

    By figure: ``{"2.3": "curiosity-and-guidance-...-figure-2-3"}``."""
    cells = json.loads(notebook.read_text())["cells"]
    text = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    anchors: dict[str, str] = {}
    for heading, figure in _FIGURE_HEADING.findall(text):
        anchors.setdefault(figure, make_id(heading))
    return anchors


def _counts_row(label: str, claims: list[Claim], verdicts: list[str | None] | None = None) -> str:
    counts = Counter(verdicts if verdicts is not None else [c.verdict for c in claims])
    return f"| {label} | " + " | ".join(str(counts[v]) for v in VERDICTS) + f" | {len(claims)} |"


def _multiplicity(claims: list[Claim], adjusted: dict[str, list[str | None]]) -> list[str]:
    """The paragraph on the book's many tests (Markdown lines).

    It says which decided verdicts an adjustment over all the claims leaves undecided."""
    tested = sum(c.p_value is not None for c in claims)
    lines = [f"**Many claims at once.** Each verdict above is judged at 95% on its own. Over "
             f"the book's {tested} claims with a p-value (the p-value of the verdict, from its "
             "interval: decided at 95% exactly when p < 0.05), the rows *Holm* and *BH* count "
             "the verdicts that survive an adjustment for testing them all: Holm's controls "
             "the chance of any false decision, Benjamini–Hochberg's the expected share of "
             "false decisions among them. A decided claim whose adjusted p-value is 0.05 or "
             "more is counted inconclusive there.", ""]
    for method, verdicts in adjusted.items():
        changed = [c for c, v in zip(claims, verdicts) if v not in (None, c.verdict)]
        names = "; ".join(f"{c.figure} “{_cell(c.thesis)}” ({c.verdict})" for c in changed)
        lines.append(f"- {ADJUSTMENTS[method]}: {len(changed)} change"
                     + (f": {names}." if changed else "."))
    return lines + [""]


def _robust(claims: list[Claim]) -> list[str]:
    """The paragraph on how many verdicts survive each axis of robustness."""
    judged = [c for c in claims if c.robustness]
    counts = Counter(c.robustness for c in judged)
    moved = {name: sum(bool(c.axes[name].moves) for c in judged) for name in AXES}
    measured = {name: sum(c.axes[name].measured for c in judged) for name in AXES}
    axes = "; ".join(f"*{name}* ({text}): measured for {measured[name]}, moves {moved[name]}"
                     for name, text in AXES.items())
    return [f"**Robustness.** Each verdict is judged again along three axes: {axes}. A verdict "
            f"is *robust* only when every axis measured for it gives it again: {counts['robust']} "
            f"are, {counts['fragile']} are *fragile* (an axis moves it: the column *robustness* "
            f"names the axis and what moves it) and {counts['one analysis']} have no axis "
            "measured. Claims without a verdict (not testable, or no calibrated interval) have "
            "no robustness.", ""]


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _key(claim: Claim) -> tuple[str, str]:
    return claim.figure, claim.thesis


def _comparison(claims: list[Claim], other: list[Claim]) -> tuple[list[str], dict]:
    """The sentence introducing a chapter's comparison with ``other``, and each claim's other verdict.

    ``other``: the same claims at another profile; the other verdicts are by key."""
    verdicts = {_key(c): c.verdict for c in other}
    profile = other[0].profile
    changed = [verdicts[_key(c)] for c in claims if verdicts.get(_key(c), c.verdict) != c.verdict]
    text = (f"At `{profile}` (the same claims on its committed runs; *at "
            f"{profile}* under each claim, in bold where it differs): {len(changed)} of "
            f"{len(claims)} verdicts "
            f"differ, {changed.count(NOT_TESTABLE)} of them because the claim was not "
            f"testable at `{profile}`.")
    return [text, ""], verdicts


def _to_decide(c: Claim, cost_per_run: float | None) -> str:
    """What an undecided claim needs (:func:`devrl.verdicts.power.runs_to_decide`), with its cost.

    The cost is that of the extra runs of one configuration on the machine that made the stored
    ones."""
    needed = runs_to_decide(c)
    if np.isnan(needed):
        return ""
    if np.isinf(needed):
        return "no feasible number at the observed effect"
    cost = "" if cost_per_run is None else (
        f", ≈ {duration((needed - c.n) * cost_per_run)} per configuration")
    return f"≈ {int(needed):,} runs (now {c.n}){cost}"


def _table(claims: list[Claim], page: Path, other: list[Claim],
           adjusted: dict[str, list[str | None]], cost_per_run: float | None = None) -> list[str]:
    """A chapter's table (Markdown lines).

    ``claims``: all the chapter's, in its page's order, so that
    :func:`devrl.book.reporting.claim_anchors` gives each the id of its row there."""
    anchors = figure_anchors(page)
    html = f"../notebooks/{page.stem}.html"
    header, verdicts = _comparison(claims, other) if other else ([], {})
    lines = header + ["| figure | thesis claim | verdict | value [95% CI] | robustness |",
                      "|---|---|---|---|---|"]
    for c, row_id, holm, bh in zip(claims, claim_anchors(claims), adjusted["Holm"],
                                   adjusted["BH"]):
        anchor = anchors.get(c.figure[:3])
        target = f"{html}#{anchor}" if anchor else html
        more = [f"p {'—' if c.p_value is None else f'{c.p_value:.2g}'}",
                '<span class="devrl-adjusted">' + " · ".join(
                    f"{name} {'—' if v is None else f'<b>{v}</b>' if v != c.verdict else v}"
                    for name, v in (("Holm", holm), ("BH", bh))) + "</span>"]
        if c.robustness == "fragile":
            more.append(math_html(robustness_text(c)))
        to_decide = _to_decide(c, cost_per_run)
        if to_decide:
            more.append(f"to decide: {to_decide}")
        if other:
            then = verdicts.get(_key(c), "—")
            more.append(f"at {other[0].profile}: "
                        + (f"<b>{then}</b>" if then not in ("—", c.verdict) else then))
        lines.append(
            f'| <a href="{target}">{c.figure}</a> | <a href="{html}#{row_id}">{_cell(c.thesis)}</a>'
            f'<br><small class="devrl-more">{_cell(" · ".join(more))}</small> | '
            f"{badge(c.verdict)} | {_cell(interval_text(c))} | "
            f"{_cell(robustness_label(c))} |")
    return lines + [""]


def _fresh_seeds(claims: list[Claim], aa: dict[int, Share]) -> list[str]:
    """The fresh-seed confirmation per chapter and for the book (Markdown lines).

    Decided verdicts confirmed (Clopper–Pearson), the share predicted, the open claims the pooled
    runs were expected to decide and did, the A/A false-decision rate."""
    chapters = sorted({c.chapter for c in claims})
    rows = []
    for label, mine, found in [*((f"{ch}", [c for c in claims if c.chapter == ch], aa.get(ch))
                                 for ch in chapters),
                               ("**all**", claims, _pooled_share(list(aa.values())))]:
        summary = Confirmation.of(mine)
        if not summary.judged:
            rows.append(f"| {label} | not yet judged | | | |")
            continue
        predicted = "—" if summary.predicted is None else f"{summary.predicted:.0%}"
        decidable = f"{summary.decidable.k} of {summary.decidable.n}"
        rate = "—" if found is None or not found.n else (
            f"{found.k} of {found.n} (≤ {found.interval[1]:.0%})")
        rows.append(f"| {label} | {_share_text(summary.confirmed)} | {predicted} | {decidable} "
                    f"| {rate} |")
    return ["## Fresh seeds", "",
            "Each chapter's claims judged again on new seeds of every configuration they read "
            "(runs the analysis never saw), by the analysis frozen when those runs started "
            "(each chapter page's *Fresh seeds* section lists the claims and any change since). "
            "*Confirmed*: decided verdicts the fresh runs give again (95% Clopper–Pearson "
            "interval); *predicted*: the mean probability, at each claim's observed effect and "
            "spread, that a fresh set decides it the same way (normal theory; optimistic, the "
            "effects being those that were decided); *pooled decides*: the open claims whose "
            "runs-to-decide was at most the pooled runs, and how many the pooled runs decided "
            "(80% was promised); *A/A*: comparisons of a configuration's book runs with its own "
            "fresh runs that the gate decided (false decisions; at most 5% expected, the "
            "interval's upper end shown).", "",
            "| chapter | confirmed | predicted | pooled decides | A/A decided |",
            "|---|---|---|---|---|", *rows, ""]


def _share_text(share: Share) -> str:
    low, high = share.interval
    return f"{share.k} of {share.n} [{low:.0%}, {high:.0%}]" if share.n else "0 of 0"


def _pooled_share(shares: list) -> Share | None:
    shares = [s for s in shares if s is not None]
    return Share(sum(s.k for s in shares), sum(s.n for s in shares)) if shares else None


def scorecard(claims: list[Claim], notebooks: dict[int, Path],
              compared: dict[int, list[Claim]] | None = None,
              cost_per_run: dict[int, float] | None = None,
              aa: dict[int, Share] | None = None) -> str:
    """The scorecard page (MyST markdown) for ``claims``.

    ``notebooks`` maps each chapter to its notebook, whose page the figure links point at;
    ``compared`` maps a chapter to the same claims computed at another profile; ``cost_per_run``, a
    chapter's median wall time per stored run (seconds); ``aa``, a chapter's A/A comparison of its
    book and fresh runs."""
    compared = compared or {}
    cost_per_run = cost_per_run or {}
    chapters = sorted({c.chapter for c in claims})
    lines = ["# Which of the thesis' claims reproduce?", "",
             "Every claim the chapters test, with the verdict computed from the regenerated "
             "data at the profile shown (the chapter pages give the statistic, its interval "
             "and the data behind each). Generated from `claims.json` by "
             "`python -m devrl regenerate`; every claim as a table of numbers: "
             f"{{download}}`{TABLE.name} <{TABLE.name}>` (a row per claim), "
             "{download}`claims.json <../claims.json>` (every record).", "",
             "## In one minute", ""]
    book = book_confirmation_sentence(claims)
    lines += [f"- **The book.** {book}"] if book else []
    lines += [f"- {one_minute([c for c in claims if c.chapter == ch])}" for ch in chapters]
    lines += ["", "The verdicts: {term}`holds`, the claim's whole 95% interval lies on the side "
              "the thesis claims; {term}`does not hold`, on the other side; {term}`inconclusive`, "
              "it straddles the boundary (the page says what it rules out); {term}`no verdict`, "
              "no calibrated interval exists for these values; {term}`not testable at this "
              "profile`, the runs end before the thesis' time point. {term}`Robust <robust>`: "
              "the same verdict on every axis measured (analysis, setting, seeds); "
              "{term}`fragile`: one axis gives another verdict; {term}`one analysis`: no axis "
              "was measured; "
              "{term}`Holm` and {term}`BH`: the verdicts adjusted for the book's many tests; "
              "{term}`to decide`: the runs that would decide an open claim (all in the "
              "{doc}`glossary`).", "", "## Counts", "",
             "| chapter | " + " | ".join(VERDICTS) + " | claims |",
             "|---|" + "---|" * (len(VERDICTS) + 1)]
    for ch in chapters:
        lines.append(_counts_row(f"{ch}", [c for c in claims if c.chapter == ch]))
        if compared.get(ch):
            lines.append(_counts_row(f"{ch} at {compared[ch][0].profile}", compared[ch]))
    adjusted = {method: adjusted_verdicts(claims, method) for method in ADJUSTMENTS}
    lines += [_counts_row("**all**", claims)]
    lines += [_counts_row(f"all, {method}", claims, verdicts) for method, verdicts in adjusted.items()]
    lines += [""] + _robust(claims) + _multiplicity(claims, adjusted) + [
        "**What would decide the open claims.** For each inconclusive claim, *to decide* gives "
        "the runs (seeds or trials of each configuration it compares) its interval would need to "
        "decide it with 80% power if the effect and spread were what its data show (normal "
        "theory, from its interval's half-width: a guide, not a guarantee), and what the extra "
        "runs of one configuration would cost at the median wall time of the chapter's stored runs "
        "(a lower bound where runs were resumed); an estimate on its boundary, or one that would "
        "need more than 20 times the runs, has no feasible number.", ""]
    lines += _fresh_seeds(claims, aa or {})
    for chapter in chapters:
        title = CHAPTERS[chapter].title if chapter in CHAPTERS else ""
        profile = next(c.profile for c in claims if c.chapter == chapter)
        lines += [f"## Chapter {chapter}: {title}", "", f"At profile `{profile}`.", ""]
        mine = [i for i, c in enumerate(claims) if c.chapter == chapter]
        lines += _table([claims[i] for i in mine], notebooks[chapter], compared.get(chapter, []),
                        {m: [v[i] for i in mine] for m, v in adjusted.items()},
                        cost_per_run.get(chapter))
    return "\n".join(lines)


def write_scorecard(claims_path: Path, notebooks: dict[int, Path], path: Path,
                    compared_dirs: dict[str, Path] | None = None,
                    cost_per_run: dict[int, float] | None = None) -> None:
    """Write the scorecard of the claims in ``claims_path`` to ``path`` (:func:`scorecard_text`).

    Beside it, :data:`TABLE` holds its claims as numbers (:func:`scorecard_table`)."""
    text = scorecard_text(claims_path, notebooks, compared_dirs, cost_per_run).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: handle.write(text))
    table = scorecard_table(read_claims(claims_path)).to_csv(
        index=False, float_format="%.6g", lineterminator="\n").encode()
    atomic_write(path.parent / TABLE.name, lambda handle: handle.write(table))


#: The scorecard's claims as numbers, beside the page (``book/scorecard.csv``).
TABLE = Path("scorecard.csv")


def scorecard_table(claims: list[Claim]) -> pd.DataFrame:
    """The scorecard's claims as a table of numbers, a row per claim, in the scorecard's order.

    Its columns: the claim's id, chapter, figure, sentence and statistic, the verdict, value and
    95% interval, n, p, the verdicts after Holm's and Benjamini–Hochberg's adjustments, the
    robustness and the runs that would decide it (empty where none would)."""
    adjusted = {method: adjusted_verdicts(claims, method) for method in ADJUSTMENTS}
    needed = [runs_to_decide(c) for c in claims]
    rows = [{"id": c.id, "chapter": c.chapter, "figure": c.figure, "thesis": c.thesis,
             "statistic": c.statistic, "profile": c.profile, "verdict": c.verdict,
             "value": c.value, "ci_low": c.ci_low, "ci_high": c.ci_high, "n": c.n,
             "p": c.p_value, "Holm": adjusted["Holm"][i], "BH": adjusted["BH"][i],
             "robustness": c.robustness,
             "runs_to_decide": needed[i] if np.isfinite(needed[i]) else None}
            for i, c in enumerate(claims)]
    return pd.DataFrame(rows)


def scorecard_text(claims_path: Path, notebooks: dict[int, Path],
                   compared_dirs: dict[str, Path] | None = None,
                   cost_per_run: dict[int, float] | None = None) -> str:
    """The scorecard of the claims in ``claims_path``, beside those of other profiles.

    Beside the claims of each chapter found in ``compared_dirs`` (``{profile: dir}``, a
    ``ch<N>.json`` per chapter) at a profile other than the chapter's own."""
    claims = read_claims(claims_path)
    own = {c.chapter: c.profile for c in claims}
    compared = {}
    for profile, directory in (compared_dirs or {}).items():
        for chapter, profile_here in own.items():
            path_other = directory / f"ch{chapter}.json"
            if profile_here != profile and path_other.exists():
                compared[chapter] = read_claims(path_other)
    checks = {chapter: stored_aa(claims_path.parent / "claims", chapter) for chapter in own}
    return scorecard(claims, notebooks, compared, cost_per_run,
                     {chapter: aa for chapter, aa in checks.items() if aa is not None})
