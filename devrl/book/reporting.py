"""How the claims read on a page: their table, their numbers, and the paragraphs written from them.

The paragraphs say what a figure's data say (:func:`interpretation`), what reproduces and why not
(:func:`reproduction`) and which verdicts testing the book's many claims at once leaves undecided
(:func:`multiplicity`). The verdicts themselves are :mod:`devrl.verdicts.claims`'."""

from __future__ import annotations

import html
import re
from collections import Counter
from collections.abc import Iterable

import numpy as np
import pandas as pd

from devrl.book.folds import folded_markdown
from devrl.book.numbers import bracket, quoted, readable
from devrl.book.terms import badge
from devrl.chapters import CHAPTERS
from devrl.verdicts.claims import AXES, Claim
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE, VERDICTS
from devrl.verdicts.power import ADJUSTMENTS, adjusted_verdicts, runs_to_decide


def _numbers(c: Claim) -> tuple[str, str, str]:
    """A claim's value and interval bounds, formatted together."""
    both = (c.value, c.ci_low, c.ci_high)
    value, low, high = (readable(x, *both) for x in both)
    return value, low, high


#: How the "what reproduces" list says each kind of claim: the verdict, linked to its glossary
#: entry as every badge is, and for a claim that holds but may not stand, why in words.
_NOT_REPRODUCED, _UNDECIDED, _NO_VERDICT, _NOT_TESTABLE = (
    f"{{term}}`{v}`" for v in (FAILS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE))
_ONLY_HERE = "{term}`holds` ({term}`fragile`: only under this page's choices)"
_NOT_CONFIRMED = "{term}`holds` (not confirmed under every deviation)"
_NARROWLY = "{term}`holds` (narrowly: one run turns it)"


def _join(parts: list[str]) -> str:
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


#: Each verdict as a verb, plural and singular.
_VERB = {HOLDS: ("hold", "holds"), FAILS: ("do not hold", "does not hold"),
         INCONCLUSIVE: ("are inconclusive", "is inconclusive"),
         NO_VERDICT: ("have no verdict", "has no verdict"),
         NOT_TESTABLE: ("are not testable at this profile", "is not testable at this profile")}


def interpretation(claims: list[Claim]) -> tuple[str, list[str]]:
    """What the data say about a figure's claims, in words: a summary and the claims not holding.

    A summary sentence and one line per claim that does not hold as stated (its statistic, value
    and interval, or why it could not be judged). Written from the claims, so it changes with
    them."""
    claims = list(claims)
    if not claims:
        return "The thesis makes no claim about this figure that the book tests.", []
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    parts = [f"{counts[v]} {_VERB[v][counts[v] == 1]}" for v in VERDICTS if counts[v]]
    figures = sorted({c.figure for c in claims})
    summary = (f"Of the thesis' {len(claims)} statements about Figure {_join(figures)} tested "
               f"at profile {claims[0].profile}, {_join(parts)}.")
    details = []
    for c in claims:
        if c.verdict == HOLDS:
            continue
        if c.verdict == NOT_TESTABLE:
            details.append(f"“{c.thesis}”: not testable ({c.note}).")
            continue
        value, low, high = _numbers(c)
        interval = "" if np.isnan(c.ci_low) else f", 95% CI {bracket(low, high)}"
        details.append(f"“{c.thesis}”: {c.verdict}; {c.statistic} = {value}"
                       f"{interval} (n = {c.n}{'; ' + c.note if c.note else ''})."
                       + (AGAINST if c.verdict == INCONCLUSIVE and points_against(c) else "")
                       + "".join(f" {sentence}" for sentence in _bounds(c)))
    return summary, details


def ruled_out_text(c: Claim) -> str:
    """What an inconclusive claim's interval rules out, as a sentence.

    "" where it rules out nothing on the claimed side (:func:`devrl.verdicts.claims.ruled_out`)."""
    bound = c.ruled_out
    if bound is None:
        return ""
    ends = [readable(x, c.value, c.ci_low, c.ci_high) for x in (bound.below, bound.above)
            if x is not None]
    if bound.below is not None and bound.above is not None:
        return (f"Ruled out at 95%: {c.statistic} below {ends[0]} or above {ends[1]}.")
    side = "below" if bound.below is not None else "above"
    return f"Ruled out at 95%: {c.statistic} {side} {ends[0]}."


def tost_text(c: Claim) -> str:
    """The two one-sided tests' verdict against the claim's smallest effect of interest, as a sentence.

    "" without one."""
    if not c.tost or c.delta is None:
        return ""
    delta = readable(c.delta, c.value, c.ci_low, c.ci_high)
    declared = "its own margin" if c.direction == "equivalent" else (
        "the smallest effect of interest declared for it (devrl.verdicts.effects)")
    around = readable(c.threshold, c.value, c.ci_low, c.ci_high)
    said = (f"no verdict ({c.method}: the one-sided coverage of its 90% interval is not "
            f"verified for {c.kind.replace('_', ' ')} values at n = {c.n})"
            if c.tost == NO_VERDICT else c.tost.replace('±δ', f'± {delta}'))
    return f"Two one-sided tests at 5% against {around} ± {delta} ({declared}): {said}."


def _bounds(c: Claim) -> list[str]:
    return [text for text in (ruled_out_text(c), tost_text(c)) if text]


#: What an undecided claim whose estimate lies on the wrong side says to a reader.
AGAINST = (" The estimate points against the thesis: the data give its sentence no support,"
           " though the interval does not rule it out.")


def points_against(c: Claim) -> bool:
    """Whether a claim's estimate lies on the side its sentence denies.

    Below the threshold of a "greater" claim, above that of a "less" one, outside the margin of an
    "equivalent" one."""
    if np.isnan(c.value):
        return False
    if c.direction == "greater":
        return c.value < c.threshold
    if c.direction == "less":
        return c.value > c.threshold
    return c.margin > 0 and abs(c.value - c.threshold) >= c.margin


def interval_text(c: Claim) -> str:
    """A claim's value and 95% interval, written unambiguously ("0.12 [0.05, 0.19]", :func:`bracket`)."""
    value, low, high = _numbers(c)  # an undefined estimate reads "—", its interval still shown
    if np.isnan(c.ci_low):
        return value
    return f"{value} {bracket(low, high)}"


def _moves(claim: Claim) -> tuple[list[str], list[str], bool]:
    """What changes ``claim``'s verdict, from its record: (reversed, weakened, by analysis only).

    Reversed: another reading, interval method or setting decides it otherwise (holds ↔ does not
    hold, or an undecided claim decided); weakened: a decided claim that another one leaves
    undecided (a setting on its row's runs, often fewer than the page's, which neither confirms nor
    reverses it); by analysis only: whether only other analyses reverse it."""
    others = [(a.verdict, f"under {a.analysis.words}", claim.n, True)
              for a in claim.alternatives if a.verdict not in (NO_VERDICT, NOT_TESTABLE)]
    others += [(row["other"], f"under {row['setting']}", row["n"], False)
               for row in claim.settings or () if row["default"] == claim.verdict]
    reversed_, weakened, by_analysis = [], [], True
    for other, how, n, analysis in others:
        if other == claim.verdict:
            continue
        if other in (HOLDS, FAILS):
            reversed_.append(f"“{other}” {how}")
            by_analysis = by_analysis and analysis
        elif claim.verdict in (HOLDS, FAILS):
            weakened.append(f"“{other}” {how} on n = {n}")
    return reversed_, weakened, by_analysis


def _rests_on(claim: Claim) -> str:
    """Which single runs overturn ``claim``'s verdict, and into what, in words.

    Beyond three runs, a count: the verdict is then at its boundary, not on one outlier."""
    rows = list(claim.influence or ())
    parts = []
    for without in dict.fromkeys(r["without"] for r in rows):
        runs = [r for r in rows if r["without"] == without]
        unit = runs[0]["unit"]
        which = (_join([f"{unit} {r['run']}" for r in runs]) if len(runs) <= 3 else
                 f"any one of {len(runs)} of its {claim.n} {unit}s")
        parts.append(f"without {which} it is “{without}”")
    return _join(parts) if parts else ""


def _why_undecided(c: Claim) -> str:
    value, low, high = _numbers(c)
    return (f"{c.statistic} = {value}, 95% CI {bracket(low, high)} on n = {c.n} crosses the "
            "claim's boundary")


def reproduction(claims: list[Claim]) -> str:
    """What reproduces on a chapter page, in words (Markdown), from the claims' final records.

    The verdict counts, then every claim that is not reproduced, with the most likely reason the
    data give: a setting whose other value decides it otherwise
    (:attr:`devrl.verdicts.claims.Claim.settings`; one that only leaves a decided claim undecided on
    its row's runs is reported as such, not taken as the reason), a single run without which its
    verdict changes (:attr:`devrl.verdicts.claims.Claim.influence`), an interval on both sides
    (seeds, noise) and what it rules out, no calibrated interval, runs too short (not testable); and
    the claims that hold only under this page's choices or so narrowly that one run turns them."""
    claims = list(claims)
    if not claims:
        return "No claim of the thesis is tested on this page."
    summary, _ = interpretation(claims)
    lines = [summary.replace("Of the thesis'", "Over the whole page, of the thesis'", 1), ""]
    by = {v: [c for c in claims if c.verdict == v] for v in VERDICTS}
    reversed_, weakened, by_analysis = {}, {}, {}
    for c in claims:
        reversed_[id(c)], weakened[id(c)], by_analysis[id(c)] = _moves(c)
    one_run = {id(c): _rests_on(c) for c in claims}
    for c in by[FAILS]:
        if reversed_[id(c)] and by_analysis[id(c)]:
            reason = (f"it is fragile: its verdict is {_join(reversed_[id(c)])} (sensitivity "
                      "table), a reading as reasonable as the page's")
        elif reversed_[id(c)]:
            reason = (f"its verdict is {_join(reversed_[id(c)])} (sensitivity table): a "
                      "deviation is the likely reason")
        elif weakened[id(c)]:
            reason = (f"it is {_join(weakened[id(c)])} (sensitivity table), which neither "
                      "confirms nor reverses it")
        else:
            reason = "no deviation of the sensitivity table changes this verdict"
        if one_run[id(c)]:
            reason += f"; one run turns it: {one_run[id(c)]}"
        lines.append(f"- {_NOT_REPRODUCED}: {quoted(c)}: {c.statistic} = {_numbers(c)[0]}; "
                     f"{reason}.")
    for c in by[INCONCLUSIVE]:
        extra = f"; its verdict is {_join(reversed_[id(c)])}" if reversed_[id(c)] else ""
        if one_run[id(c)]:
            extra += f"; one run keeps it undecided: {one_run[id(c)]}"
        bounds = "".join(f" {sentence}" for sentence in _bounds(c))
        lines.append(f"- {_UNDECIDED}: {quoted(c)}: {_why_undecided(c)}{extra}.{bounds}")
    for c in by[NO_VERDICT]:
        lines.append(f"- {_NO_VERDICT}: {quoted(c)}: {c.statistic} = {_numbers(c)[0]}; {c.note}.")
    for c in by[NOT_TESTABLE]:
        lines.append(f"- {_NOT_TESTABLE}: {quoted(c)}: {c.note}.")
    fragile = [c for c in by[HOLDS] if reversed_[id(c)]]
    for c in fragile:
        lines.append(f"- {_ONLY_HERE}: {quoted(c)}: its verdict is "
                     f"{_join(reversed_[id(c)])}.")
    unconfirmed = [c for c in by[HOLDS] + by[FAILS] if weakened[id(c)] and not reversed_[id(c)]]
    for c in unconfirmed:
        if c.verdict == HOLDS:
            lines.append(f"- {_NOT_CONFIRMED}: {quoted(c)}: it is "
                         f"{_join(weakened[id(c)])}.")
    for c in by[HOLDS]:
        if one_run[id(c)]:
            lines.append(f"- {_NARROWLY}: {quoted(c)}: {one_run[id(c)]}.")
    lines = [math_markdown(line) for line in lines]
    listed = len(lines) - 2
    if not listed:
        lines.append("- Every claim tested here holds.")
    reasons = [
        (sum(bool(reversed_[id(c)]) for c in by[FAILS] + by[INCONCLUSIVE]),
         "not reproduced or undecided change verdict under a deviation or another reading (see "
         "the sensitivity table)"),
        (len(by[INCONCLUSIVE]), "undecided have intervals that more runs would narrow"),
        (len(by[NO_VERDICT]), "have no calibrated interval for their values (no verdict)"),
        (len(by[NOT_TESTABLE]), "need runs longer than this profile's"),
        (len(fragile), "that hold depend on a deviation's default"),
        (len(unconfirmed), "decided are undecided under a deviation's other value, on the "
         "sensitivity table's runs"),
        (sum(bool(one_run[id(c)]) for c in by[HOLDS] + by[FAILS]),
         "decided turn on a single run"),
        (sum(bool(one_run[id(c)]) for c in by[INCONCLUSIVE]),
         "undecided are decided without a single run")]
    said = [f"{count} {text}" for count, text in reasons if count]
    reasons_text = [f"Likely reasons, from the data: of these claims, {'; '.join(said)}.", ""
                    ] if said else []
    if not listed:
        return "\n".join(lines[:2] + reasons_text + lines[2:])
    return "\n".join(lines[:2] + reasons_text + [folded_markdown(
        f"The {_counted(listed, 'claim', 'claims')} that do not hold, stay undecided or hold "
        "but may not stand, each with its likely reason", "\n".join(lines[2:]))])


def multiplicity(claims: list[Claim], others: list[Claim]) -> str:
    """Which of a page's decided verdicts an adjustment for the book's many tests leaves undecided.

    The text is Markdown; the family is ``claims`` and ``others`` (the other chapters' claims), as the
    scorecard adjusts them."""
    family = list(claims) + list(others)
    tested = sum(c.p_value is not None for c in family)
    changes: dict[str, int] = {}
    details = []
    for method, name in ADJUSTMENTS.items():
        verdicts = adjusted_verdicts(family, method)[:len(claims)]
        changed = [f"{quoted(c)} ({c.verdict} → {v})" for c, v in zip(claims, verdicts)
                   if v not in (None, c.verdict)]
        changes[method] = len(changed)
        details.append(f"- {name}: " + (f"{len(changed)} change: {'; '.join(changed)}."
                                         if changed else "no verdict of this page changes."))
    lines = [f"Each verdict on this page is judged at 95% on its own. Adjusted for testing the "
             f"book's {tested} claims with a p-value at once, {changes['Holm']} of this page's "
             f"verdicts change under Holm's adjustment and {changes['BH']} under "
             "Benjamini–Hochberg's (the "
             "scorecard gives the whole book's).", "",
             folded_markdown("Which, under each adjustment", "\n".join([
                 "From the p-value of each verdict (the confidence at which its interval stops "
                 "deciding it): Holm's adjustment bounds the chance of any false decision, "
                 "Benjamini–Hochberg's the expected share of false decisions. Adjusted over the "
                 f"book's {tested} claims with a p-value (this page's and the other chapters'):",
                 "", *details]))]
    return "\n".join(lines)


def claims_table(claims: Iterable[Claim]) -> pd.DataFrame:
    """The claims as a plain table (the page's text form, :meth:`ClaimsView.__repr__`)."""
    rows = []
    for c in claims:
        value, low, high = _numbers(c)
        rows.append({"figure": c.figure, "thesis claim": c.thesis, "statistic": c.statistic,
                     "value": value, "95% CI": "—" if np.isnan(c.ci_low) else bracket(low, high),
                     "n": c.n, "verdict": c.verdict, "robustness": robustness_text(c),
                     "interval": c.note})
    return pd.DataFrame(rows, columns=["figure", "thesis claim", "statistic", "value",
                                       "95% CI", "n", "verdict", "robustness", "interval"])


def robustness_label(c: Claim) -> str:
    """A claim's robustness in a word, then the axes that move it ("fragile (setting, analysis)").

    The whole of it is :func:`robustness_text`; "—" for a claim without a decided verdict to
    be robust or not (no verdict, not testable)."""
    moving = [name for name, axis in c.axes.items() if axis.moves] if c.robustness else []
    return f"{c.robustness} ({', '.join(moving)})" if moving else c.robustness or "—"


#: The columns of a claims table: what a reader looks for first, the rest folded under the claim.
CLAIM_COLUMNS = ("claim", "verdict", "value [95% CI]", "robustness")


def _claim_cell(c: Claim, anchor: str) -> str:
    """A claims table's first cell: the figure, the thesis' sentence, then folded how it is judged.

    The figure is the claim's anchor; folded under the sentence: the statistic the value
    measures (the first line), n and the interval's method, p, the whole robustness and what
    an undecided claim's interval rules out."""
    details = [f'<b>statistic</b>: <span class="devrl-statistic">{math_html(c.statistic)}</span>',
               f"<b>n</b> = {c.n}; <b>interval</b>: {math_html(c.note) or '—'}"]
    if c.p_value is not None:
        details.append(f"<b>p</b> = {c.p_value:.2g}")
    if c.robustness:
        details.append(f'<b>robustness</b>: <span class="devrl-robustness">'
                       f"{math_html(robustness_text(c))}</span>")
    details += [math_html(text) for text in _bounds(c)]
    return (f"{anchored(c.figure, anchor)} {math_html(c.thesis)}"
            '<details class="devrl-how"><summary>statistic and how it is judged</summary>'
            + "".join(f"<p>{d}</p>" for d in details) + "</details>")


def claims_html(claims: Iterable[Claim], anchors: Iterable[str], href_to_book: str) -> str:
    """The claims as a page's table (:data:`CLAIM_COLUMNS`), in HTML.

    Each row anchored (:func:`claim_anchors`), its verdict a badge, its cells labelled for a phone's
    screen, where ``_static/devrl.css`` shows each row as a card."""
    head = "".join(f"<th>{name}</th>" for name in CLAIM_COLUMNS)
    rows = []
    for c, anchor in zip(claims, anchors, strict=True):
        cells = (_claim_cell(c, anchor), badge(c.verdict, href_to_book),
                 html.escape(interval_text(c)), html.escape(robustness_label(c)))
        rows.append("<tr>" + "".join(
            f'<td data-label="{name}">{cell}</td>' for name, cell in zip(CLAIM_COLUMNS, cells))
            + "</tr>")
    return (f'<table class="devrl-claims devrl-cards"><thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(rows)}</tbody></table>")


def claim_anchors(claims: Iterable[Claim]) -> list[str]:
    """The HTML id of each claim's row on its page, which the scorecard links to.

    ``claim-`` and the claim's id lower-cased, every run of characters but a-z, 0-9 made one hyphen
    (as docutils makes Sphinx's ids: no dot or capital a CSS selector or a URL fragment must
    escape). ``claims``: all the page's, in its order (that of the chapter's claims file, which the
    scorecard reads): an id already given on the page gets ``-2``, ``-3``… so that each row's is
    unique there, a sanitised id coinciding with another's included."""
    anchors: list[str] = []
    for c in claims:
        base = "claim-" + re.sub(r"[^a-z0-9]+", "-", c.id.lower()).strip("-")
        anchor, k = base, 1
        while anchor in anchors:
            k += 1
            anchor = f"{base}-{k}"
        anchors.append(anchor)
    return anchors


def anchored(text: str, anchor: str) -> str:
    """``text`` as an HTML cell's content that is the anchor ``anchor`` and links to itself.

    A link a reader can copy, as a heading's."""
    return f'<a id="{anchor}" href="#{anchor}">{html.escape(text)}</a>'


#: The notation claims write in plain characters (their text is also the plain
#: page's and the claims file's): a symbol with a subscript, optionally of an
#: object (``C_k``, ``LP_k(O1)``, ``Σ_k I_k(O6)``), an imitation count ``I(O1)``
#: and an intersection of lists ``L_i ∩ L_j``.
NOTATION = re.compile(r"\bL_i ∩ L_j\b|(?:Σ_k )?(?:\b[A-Z]{1,2}_[a-z](?:\(O\d\))?|\bI\(O\d\))")


def _tex(plain: str) -> str:
    return re.sub(r"\(O(\d)\)", r"(O_\1)", plain.replace("Σ_k ", "\\sum_k ")
                  .replace("∩", "\\cap"))


def math_html(text: str) -> str:
    """``text`` as HTML with its notation (:data:`NOTATION`) typeset.

    Each formula is in the inline-math span Sphinx writes, which the book's MathJax processes."""
    parts, last = [], 0
    for match in NOTATION.finditer(text):
        parts += [html.escape(text[last:match.start()]),
                  f'<span class="math notranslate nohighlight">\\({_tex(match.group())}\\)</span>']
        last = match.end()
    return "".join(parts) + html.escape(text[last:])


def math_markdown(text: str) -> str:
    """``text`` as MyST Markdown with its notation (:data:`NOTATION`) typeset as ``$…$``.

    The thesis' own sentences, quoted between “ and ”, are left as they are written."""
    parts = re.split(r"(“[^”]*”)", text)
    return "".join(part if part.startswith("“") else
                   NOTATION.sub(lambda m: f"${_tex(m.group())}$", part) for part in parts)


#: The columns of a figure's per-run values (:func:`claim_values`).
VALUE_COLUMNS = ["claim", "statistic", "sample", "run", "value"]


def claim_values(claims: Iterable[Claim]) -> pd.DataFrame:
    """The per-run values behind ``claims``, one row per value.

    Each row: the claim's id, its statistic, the sample (:data:`devrl.verdicts.claims.SAMPLE_NAMES`),
    the run (its 0-based position in the sample as it entered the statistic: the pairing index of a
    pair, among the runs kept where some are left out) and the value. A claim without values (not
    testable at the profile) has no row."""
    rows = [{"claim": c.id, "statistic": c.statistic, "sample": name, "run": run,
             "value": value}
            for c in claims for name, values in c.values for run, value in enumerate(values)]
    return pd.DataFrame(rows, columns=VALUE_COLUMNS)


def values_name(chapter: int, claims: Iterable[Claim]) -> str:
    """The file of the per-run values of ``claims``: ``claims<chapter>_<figure>.csv``.

    ``claims4_2.csv`` for Figures 4.2A and 4.2B, beside ``fig4_2.*``: the figure's number without
    its panel letter, numbers joined by "-" where the claims are of several figures."""
    numbers = dict.fromkeys(re.sub(r"[A-Za-z]+$", "", c.figure.split(".", 1)[-1])
                            for c in claims)
    return f"claims{chapter}_{'-'.join(numbers)}.csv"


def _axis_status(name: str, axis) -> str:
    if not axis.measured:
        return f"{name}: {'not yet tested' if name == 'seeds' else 'not measured'}"
    return f"{name}: {'same' if not axis.moves else 'moves it'} ({axis.checked} checked)"


def robustness_text(c: Claim) -> str:
    """A claim's robustness as every page shows it: the word, then each axis and what moves it.

    The axes are :data:`devrl.verdicts.claims.AXES`; where one moves the verdict, it says what
    does."""
    if c.robustness in ("", "one analysis"):
        return c.robustness
    axes = c.axes
    if c.robustness == "robust":
        return "robust (" + "; ".join(_axis_status(n, a) for n, a in axes.items()) + ")"
    unmeasured = [n for n, a in axes.items() if not a.measured]
    rest = f" ({_join(unmeasured)}: not yet tested)" if unmeasured == ["seeds"] else (
        f" ({_join(unmeasured)}: not measured)" if unmeasured else "")
    return f"fragile: {'; '.join(c.flips)}{rest}"


def _counted(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def headline(claims: list[Claim]) -> str:
    """One chapter's answer in a few sentences.

    How many claims hold, which are refuted, how many stay open (and what their intervals rule out),
    how many have no verdict, and how many decided verdicts one axis of robustness moves, axis by
    axis."""
    counts = Counter(c.verdict for c in claims)
    chapter, profile = claims[0].chapter, claims[0].profile
    title = CHAPTERS[chapter].title if chapter in CHAPTERS else ""
    parts = [f"**Chapter {chapter}** ({title}, at `{profile}`): {counts[HOLDS]} of "
             f"{len(claims)} claims hold"]
    refuted = [c for c in claims if c.verdict == FAILS]
    parts.append("none is refuted" if not refuted else
                 f"{len(refuted)} {'does' if len(refuted) == 1 else 'do'} not "
                 f"({'; '.join(quoted(c) for c in refuted)})")
    open_ = [c for c in claims if c.verdict == INCONCLUSIVE]
    if open_:
        decidable = sum(np.isfinite(runs_to_decide(c)) for c in open_)
        bounded = sum(c.ruled_out is not None for c in open_)
        parts.append(f"{len(open_)} {'is' if len(open_) == 1 else 'are'} inconclusive ("
                     f"{bounded} of them with a bound ruled out, {decidable} decidable with "
                     "more runs at the observed effect)")
    if counts[NO_VERDICT]:
        parts.append(f"{_counted(counts[NO_VERDICT], 'has', 'have')} no verdict (no "
                     "calibrated interval for its values)")
    if counts[NOT_TESTABLE]:
        parts.append(f"{counts[NOT_TESTABLE]} not testable at this profile")
    text = ", ".join(parts[:-1]) + " and " + parts[-1] + "."
    decided = [c for c in claims if c.verdict in (HOLDS, FAILS)]
    if decided:
        text += " " + robustness_counts(decided)
    return text


def robustness_counts(decided: list[Claim]) -> str:
    """How many of ``decided`` verdicts are robust, how many an axis moves, as a sentence.

    How many are robust on every axis measured, how many an axis moves (axis by axis: one verdict
    may be moved by several) and how many had no axis measured."""
    counts = Counter(c.robustness for c in decided)
    moved = {name: sum(bool(c.axes[name].moves) for c in decided) for name in AXES}
    by_axis = [f"the {name} moves {moved[name]}" for name in AXES if moved[name]]
    parts = [f"{counts['robust']} robust on every axis measured"]
    if counts["fragile"]:
        parts.append(f"{counts['fragile']} fragile ({_join(by_axis)})")
    if counts["one analysis"]:
        parts.append(f"{counts['one analysis']} with no axis measured")
    return (f"Of the {len(decided)} decided verdicts, {_join(parts)} (column "
            "*robustness*).")


def finding_claims(claims: list[Claim], finding: str) -> list[Claim]:
    """The claims of one of a chapter's main findings (:attr:`devrl.chapters.ChapterSpec.findings`)."""
    return [c for c in claims if c.thesis.startswith(finding)]


def variant(c: Claim, finding: str) -> str:
    """What sets a finding's claim apart from its others ("" for a finding of one claim).

    The last parenthesis of the rest of its sentence ("ν = 5"), else that rest ("all > O1–O3")."""
    rest = c.thesis[len(finding):].strip(" :")
    groups = re.findall(r"\(([^()]*)\)", rest)
    return groups[-1] if groups else rest


def findings_by_verdict(claims: list[Claim], finding: str) -> list[tuple[str, list[Claim]]]:
    """The claims of ``finding`` grouped by verdict, in the verdicts' order."""
    mine = finding_claims(claims, finding)
    return [(v, [c for c in mine if c.verdict == v]) for v in VERDICTS
            if any(c.verdict == v for c in mine)]


def findings_text(claims: list[Claim]) -> str:
    """A chapter's main findings with their verdicts, as a sentence ("" without any).

    A finding of several claims gives each verdict with the variants that get it: “the task
    is discovered faster with the tutor”: holds at ν = 5 and ν = 10, inconclusive at ν = 0…"""
    chapter = claims[0].chapter if claims else None
    said = []
    for finding in CHAPTERS[chapter].findings if chapter in CHAPTERS else ():
        groups = findings_by_verdict(claims, finding)
        if not groups:
            continue
        single = sum(len(mine) for _, mine in groups) == 1
        verdicts = [verdict if single else
                    f"{verdict} at {_join([variant(c, finding) for c in mine])}"
                    for verdict, mine in groups]
        said.append(f"“{finding}”: {', '.join(verdicts)}")
    return f"Its main findings: {'; '.join(said)}." if said else ""


def one_minute(claims: list[Claim]) -> str:
    """A chapter's answer in a few sentences.

    Once its claims are judged on fresh seeds, how many decided verdicts those confirm comes
    first, then its :func:`headline` and its main findings (:func:`findings_text`); before,
    the sentence saying they are not yet judged comes last."""
    from devrl.book.confirmation_text import confirmation_sentence

    seeds = confirmation_sentence(claims)
    findings = findings_text(claims)
    findings = f" {findings}" if findings else ""
    if any(c.seeds for c in claims):
        return f"{seeds} {headline(claims)}{findings}"
    return f"{headline(claims)}{findings} {seeds}"


#: The most claims a page's headline lists open; more are folded behind their count.
HEADLINE_OPEN = 4


def page_headline(claims: list[Claim]) -> str:
    """A chapter page's answer before its figures (Markdown).

    How many of its decided verdicts fresh seeds confirm (once they are in), the chapter's
    :func:`headline`, then each claim that does not hold and each decided verdict one axis moves,
    with its value and what moves it."""
    if not claims:
        return "*The headline is written once this chapter's claims are (a regeneration).*"
    lines = [f"**In one minute.** {math_markdown(one_minute(claims))}", ""]
    listed = []
    for c in claims:
        if c.verdict == FAILS or (c.robustness == "fragile" and c.verdict == HOLDS):
            flips = f"; {'; '.join(c.flips)}" if c.flips else ""
            listed.append(math_markdown(
                f"- {quoted(c)}: {c.verdict}, {c.statistic} = {interval_text(c)}{flips}."))
    if len(listed) > HEADLINE_OPEN:
        refuted = sum(c.verdict == FAILS for c in claims)
        listed = [folded_markdown(
            f"The {_counted(len(listed), 'verdict', 'verdicts')} that may not stand: "
            f"{refuted} not holding, {len(listed) - refuted} fragile", "\n".join(listed))]
    return "\n".join(lines + listed).rstrip() + "\n"
