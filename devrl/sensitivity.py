"""The runs behind a chapter's sensitivity table (Chapters 3 and 4): the
chapter's configurations with one deviation set to its other value, on the
first few seeds of the book's runs."""

from __future__ import annotations

import json

from devrl.device import default_device
from devrl.store import ResultStore


def deviation_runs(experiment: str, numerics: int, train, profile, configs, runs,
                   label: str, store: ResultStore | None = None,
                   device=None, schedule: tuple = ()) -> dict[str, dict[str, list]]:
    """``{deviation: {config[label]: runs}}`` for the (deviation, config) pairs
    ``configs``: runs 0 to ``runs`` − 1 of each (``runs``: a number, or a function
    of the deviation giving its own), so run r shares its seed with the book's run
    r, computed if missing: in one batch per number of runs and per value of the
    settings a batch must share (``schedule``, the experiment's ``SCHEDULE``)."""
    store = store or ResultStore()
    count = runs if callable(runs) else (lambda deviation: runs)

    def group_of(deviation, config):
        return count(deviation), json.dumps([config.get(k) for k in schedule], default=str)
    out: dict[str, dict[str, list]] = {}
    for key in dict.fromkeys(group_of(d, c) for d, c in configs):
        n = key[0]
        group = [(d, c) for d, c in configs if group_of(d, c) == key]
        loaded = store.get_or_compute_many(experiment, profile.name, [c for _, c in group],
                                           range(n), train, numerics, default_device(device),
                                           checkpoints=True)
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
    that reading's own interval methods (:func:`devrl.claims.with_analyses`)."""
    return [{"deviation": label, "claim": a.thesis, "default": a.verdict,
             "other value": b.verdict, "n": a.n, "_other": b} for a, b in pairs]
