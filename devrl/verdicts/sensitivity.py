"""A chapter's sensitivity table: the runs behind it, its rows, and what they give the claims.

The runs are the chapter's configurations with one deviation set to its other value, on the
first few seeds of the book's runs; the rows are :class:`SensitivityRow`; they give the
claims' alternatives and settings (:func:`with_analyses`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from devrl.runs.experiment import Computation
from devrl.runs.store import ResultStore
from devrl.verdicts.claims import Alternative, Claim
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE
from devrl.verdicts.estimates import Analysis


def deviation_runs(experiment: Computation, profile, configs: list[tuple[str, dict]],
                   runs: Callable[[str], int], label: str,
                   store: ResultStore | None = None) -> dict[str, dict[str, list]]:
    """``{deviation: {config[label]: runs}}`` for the (deviation, config) pairs ``configs``.

    Runs 0 to ``runs(deviation)`` − 1 of each, so run r shares its seed with the book's run r,
    computed if missing (through the store, which batches the runs sharing a number of runs and
    a schedule)."""
    store = store or ResultStore()
    out: dict[str, dict[str, list]] = {}
    for n in dict.fromkeys(runs(d) for d, _ in configs):
        group = [(d, c) for d, c in configs if runs(d) == n]
        loaded = store.runs(experiment, profile.name, [c for _, c in group], range(n))
        for (deviation, config), found in zip(group, loaded):
            out.setdefault(deviation, {})[config[label]] = found
    return {d: out[d] for d in dict.fromkeys(d for d, _ in configs)}


#: A row's kind: another reading of the same runs, or another setting of the agent.
READING, SETTING = "reading", "setting"


@dataclass(frozen=True)
class SensitivityRow:
    """One row of a chapter's sensitivity table: a claim's verdict under the page's choice and one other.

    The verdict under the page's choice is ``default``, under one other ``other_value``: another
    reading of the thesis' sentence on the same runs (``kind`` :data:`READING`), or another
    setting of the agent on that row's runs (:data:`SETTING`), with ``n`` runs behind the
    default's statistic. A reading keeps its claim (``other``), so that it enters the claim's
    alternatives with its numbers (:func:`with_analyses`)."""

    kind: str
    label: str  # what changes, e.g. "planner: value iteration → UCT"
    claim: str  # the claim's thesis sentence
    default: str
    other_value: str
    n: int
    other: Claim | None = field(default=None, compare=False)

    @property
    def deviation(self) -> str:
        """The table's name for the row ("analysis: …" for another reading)."""
        return f"analysis: {self.label}" if self.kind == READING else self.label

    def shown(self) -> dict:
        """The row as the page's full sensitivity table shows it."""
        return {"deviation": self.deviation, "claim": self.claim, "default": self.default,
                "other value": self.other_value, "n": self.n}


def reading_rows(label: str, pairs) -> list[SensitivityRow]:
    """The rows of another reading of the same runs, one per pair of ``pairs``.

    Each pair is (this page's claim, the claim under the reading)."""
    return [SensitivityRow(READING, label, a.thesis, a.verdict, b.verdict, a.n, b)
            for a, b in pairs]


def setting_rows(label: str, pairs) -> list[SensitivityRow]:
    """The rows of another setting of the agent, one per pair of ``pairs``.

    Each pair is (the claim on the row's runs at the page's setting, the same claim at the other)."""
    return [SensitivityRow(SETTING, label, a.thesis, a.verdict, b.verdict, a.n)
            for a, b in pairs]


def _conclusion(row: SensitivityRow, page: str) -> str:
    """What a reader should conclude from one row whose verdict moves.

    ``page`` is the claim's verdict on all of the page's runs."""
    default, other, n = row.default, row.other_value, row.n
    if row.kind == READING:
        return "fragile: the verdict depends on this reading of the thesis' sentence"
    if {default, other} == {HOLDS, FAILS}:
        return "the deviation reverses the verdict: it matters"
    if default != page:
        return (f"on these {n} runs the page's own setting already reads “{default}”: too few "
                f"runs to judge the deviation")
    if other == INCONCLUSIVE:
        return f"the deviation undecides it on these {n} runs: it may matter; more runs would say"
    return f"the deviation decides it (“{other}”) on these {n} runs: it may matter"


def condensed(rows: list[SensitivityRow], claims) -> list[dict]:
    """A sensitivity table a reader can take in: one row per claim and deviation that moves its verdict.

    A deviation may be a reading. The rows are grouped by claim in the page's order, with the
    claim's verdict on the page, the verdicts on the deviation's runs under the page's setting
    ("default") and under the other value, and what to conclude. Rows that move nothing are left
    out (the full table follows it)."""
    order = {c.thesis: (i, c) for i, c in enumerate(claims)}
    moved = sorted((r for r in rows if r.default != r.other_value),
                   key=lambda r: order.get(r.claim, (len(order), None))[0])
    out = []
    for r in moved:
        claim = order.get(r.claim, (None, None))[1]
        page = claim.verdict if claim is not None else r.default
        out.append({"figure": claim.figure if claim is not None else "", "claim": r.claim,
                    "on the page": page, "deviation or reading": r.deviation,
                    "default": r.default, "other value": r.other_value, "n": r.n,
                    "conclude": _conclusion(r, page)})
    return out


def with_analyses(claims: list[Claim], rows: list[SensitivityRow]) -> list[Claim]:
    """``claims`` with the sensitivity rows that concern them among their alternatives and settings.

    Among their alternatives, the reading rows that concern them (another reading of the
    same runs, not another agent), each crossed with the interval methods of its own claim
    ("reading, interval: method", so that every combination of a reading and an interval
    method is judged), and among their :attr:`Claim.settings` the setting rows (another
    setting of the agent)."""
    out = []
    for c in claims:
        known = {a.analysis for a in c.alternatives}
        extra = []
        for r in (r for r in rows if r.kind == READING and r.claim == c.thesis
                  and r.default == c.verdict):
            reading = Analysis(r.label)
            found = [Alternative(reading, r.other_value)] if r.other is None else [
                Alternative(reading, r.other.verdict, r.other.value, r.other.ci_low,
                            r.other.ci_high),
                *(replace(a, analysis=replace(a.analysis, reading=r.label))
                  for a in r.other.alternatives if a.analysis.interval and not a.analysis.reading)]
            extra += [a for a in found if a.analysis not in known]
            known |= {a.analysis for a in found}
        settings = tuple({"setting": r.label, "n": r.n, "default": r.default,
                          "other": r.other_value} for r in rows
                         if r.kind == SETTING and r.claim == c.thesis)
        out.append(replace(c, alternatives=c.alternatives + tuple(extra),
                           settings=(c.settings or ()) + settings if settings else c.settings))
    return out
