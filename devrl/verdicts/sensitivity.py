"""The runs behind a chapter's sensitivity table (Chapters 3 and 4): the
chapter's configurations with one deviation set to its other value, on the
first few seeds of the book's runs."""

from __future__ import annotations

from collections.abc import Callable

from devrl.runs.experiment import Experiment
from devrl.runs.store import ResultStore
from devrl.verdicts.claims import FAILS, HOLDS, INCONCLUSIVE


def deviation_runs(experiment: Experiment, profile, configs: list[tuple[str, dict]],
                   runs: Callable[[str], int], label: str,
                   store: ResultStore | None = None) -> dict[str, dict[str, list]]:
    """``{deviation: {config[label]: runs}}`` for the (deviation, config) pairs
    ``configs``: runs 0 to ``runs(deviation)`` − 1 of each, so run r shares its
    seed with the book's run r, computed if missing (through the store, which
    batches the runs sharing a number of runs and a schedule)."""
    store = store or ResultStore()
    out: dict[str, dict[str, list]] = {}
    for n in dict.fromkeys(runs(d) for d, _ in configs):
        group = [(d, c) for d, c in configs if runs(d) == n]
        loaded = store.runs(experiment, profile.name, [c for _, c in group], range(n))
        for (deviation, config), found in zip(group, loaded):
            out.setdefault(deviation, {})[config[label]] = found
    return {d: out[d] for d in dict.fromkeys(d for d, _ in configs)}


def deviation_label(override: dict) -> str:
    """A deviation's other value as the table names it, e.g. ``noise = 'ou'``."""
    return ", ".join(f"{k} = {v!r}" for k, v in override.items())


def table_rows(label: str, pairs) -> list[dict]:
    """The table's rows of one deviation: each (default, other value) pair of
    claims' verdicts, with the number of runs behind the default's statistic.
    Each row keeps the other value's claim itself under the hidden column
    ``_other`` (a page's table does not show it), so that another reading of the
    same runs enters the claim's alternatives with its numbers and is crossed with
    that reading's own interval methods (:func:`devrl.verdicts.claims.with_analyses`)."""
    return [{"deviation": label, "claim": a.thesis, "default": a.verdict,
             "other value": b.verdict, "n": a.n, "_other": b} for a, b in pairs]


def _conclusion(row: dict, page: str) -> str:
    """What a reader should conclude from one row whose verdict moves, ``page``
    being the claim's verdict on all of the page's runs."""
    default, other, n = row["default"], row["other value"], row["n"]
    if row["deviation"].startswith("analysis:"):
        return "fragile: the verdict depends on this reading of the thesis' sentence"
    if {default, other} == {HOLDS, FAILS}:
        return "the deviation reverses the verdict: it matters"
    if default != page:
        return (f"on these {n} runs the page's own setting already reads “{default}”: too few "
                f"runs to judge the deviation")
    if other == INCONCLUSIVE:
        return f"the deviation undecides it on these {n} runs: it may matter; more runs would say"
    return f"the deviation decides it (“{other}”) on these {n} runs: it may matter"


def condensed(rows: list[dict], claims) -> list[dict]:
    """A sensitivity table a reader can take in: one row per claim and deviation
    (or reading) that moves its verdict, grouped by claim in the page's order, with
    the claim's verdict on the page, the verdicts on the deviation's runs under
    the page's setting ("default") and under the other value, and what to
    conclude. Rows that move nothing are left out (the full table follows it)."""
    order = {c.thesis: (i, c) for i, c in enumerate(claims)}
    moved = sorted((r for r in rows if r["default"] != r["other value"]),
                   key=lambda r: order.get(r["claim"], (len(order), None))[0])
    out = []
    for r in moved:
        claim = order.get(r["claim"], (None, None))[1]
        page = claim.verdict if claim is not None else r["default"]
        out.append({"figure": claim.figure if claim is not None else "", "claim": r["claim"],
                    "on the page": page, "deviation or reading": r["deviation"],
                    "default": r["default"], "other value": r["other value"], "n": r["n"],
                    "conclude": _conclusion(r, page)})
    return out
