"""The runs a figure's claims use after ``decide`` added seeds.

They are recorded in the result store's ``decided.json`` and read back by each chapter
(:func:`decided_results`); ``python -m devrl decide`` (:mod:`devrl.commands.decide`)
plans and computes them.
"""

from __future__ import annotations

import json
from pathlib import Path

from devrl import chapters
from devrl.runs.files import atomic_write
from devrl.runs.profiles import Profile
from devrl.runs.store import ResultStore
from devrl.runs.validation import ParameterError

#: The file, in the result store's directory, of the runs each decided figure uses.
DECIDED = "decided.json"


def claim_configs(chapter: int, figure: str) -> list[str]:
    """The configurations ``figure``'s claims compare (the experiment's ``claim_configs``)."""
    figures = chapters.chapter(chapter).experiment.claim_configs
    if figure not in figures:
        raise ParameterError(f"figure {figure} has no configurations in chapter {chapter} "
                             f"({', '.join(figures)})")
    return list(figures[figure])


def _read(root: Path) -> dict:
    path = Path(root) / DECIDED
    return json.loads(path.read_text()) if path.exists() else {}


def record(root: Path, chapter: int, profile: str, figure: str, runs: int) -> None:
    """Record that ``figure``'s claims use ``runs`` runs per configuration."""
    decided = _read(root)
    figures = decided.setdefault(str(chapter), {}).setdefault(profile, {})
    figures[figure] = max(runs, figures.get(figure, 0))
    text = (json.dumps(decided, indent=1, sort_keys=True) + "\n").encode()
    atomic_write(Path(root) / DECIDED, lambda handle: handle.write(text))


def decided_runs(root: Path, chapter: int, profile: str, figures) -> int | None:
    """The runs a decide recorded for any of ``figures`` (the most), or None."""
    recorded = _read(root).get(str(chapter), {}).get(profile, {})
    found = [recorded[f] for f in figures if f in recorded]
    return max(found) if found else None


def decided_results(results: dict, chapter: int, profile: Profile, store: ResultStore,
                    *figures: str) -> dict:
    """``results`` with the configurations of ``figures`` extended to the runs decided for them.

    Those are the runs a decide recorded for them (:func:`record`); ``results`` itself when
    none did."""
    runs = decided_runs(store.root, chapter, profile.name, figures)
    if runs is None:
        return results
    names = list(dict.fromkeys(n for f in figures for n in claim_configs(chapter, f)))
    experiment = chapters.chapter(chapter).experiment
    return {**results, **experiment.results(profile, store, names=names, runs=runs)}
