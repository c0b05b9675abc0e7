"""What a chapter notebook needs: its validated parameters, the result store,
where its figures and claims go.

A notebook's ``parameters`` cell holds ``profile``, ``results_dir``,
``figures_dir`` and ``claims_path``; :func:`open_chapter` checks them all
before anything is computed and returns a :class:`Chapter`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from devrl import plotting
from devrl.claims import Claim, claims_table, write_claims
from devrl.profiles import Profile, check_chapter, resolve_profile
from devrl.provenance import REPO_ROOT, stable_hash
from devrl.store import ResultStore
from devrl.validation import check_str

DEFAULT_FIGURES = REPO_ROOT / "figures"


@dataclass
class Chapter:
    """A chapter being regenerated at one profile."""

    number: int
    profile: Profile
    store: ResultStore
    figures_dir: Path
    claims_path: Path | None
    claims: list[Claim] = field(default_factory=list)

    def save_figure(self, fig, number) -> list[Path]:
        """Save a figure of this chapter as ``fig<chapter>_<number>``."""
        return plotting.save_figure(fig, self.figures_dir, self.number, number)

    def add_claims(self, claims: list[Claim]):
        """Record a figure's claims, write every claim so far, return their table
        for display under the figure."""
        self.claims.extend(claims)
        if self.claims_path is not None:
            write_claims(self.claims_path, self.claims)
        return Table(claims_table(claims))


def _optional_path(name: str, value) -> Path | None:
    if value is None or isinstance(value, Path):
        return value
    return Path(check_str(name, value))


def open_chapter(number: int, profile=None, results_dir=None, figures_dir=None,
                 claims_path=None) -> Chapter:
    """Validate a notebook's parameters and set up its chapter."""
    number = check_chapter(number)
    resolved = resolve_profile(profile, number)
    results = _optional_path("results_dir", results_dir)
    figures = _optional_path("figures_dir", figures_dir) or DEFAULT_FIGURES
    plotting.use_style()
    return Chapter(number, resolved, ResultStore(results), figures,
                   _optional_path("claims_path", claims_path))


def run_summary(results: dict[str, list]):
    """One row per configuration: seeds, steps, device, wall time and commit of its runs."""
    rows = []
    for name, runs in results.items():
        records = [r.record for r in runs]
        rows.append({"configuration": name, "seeds": len(runs),
                     "steps": records[0]["config"]["steps"],
                     "device": records[0]["device"]["type"],
                     "wall time per run (min)": round(
                         sum(r["wall_time_s"] for r in records) / len(records) / 60, 1),
                     "commit": (records[0]["git"]["commit"] or "?")[:10]
                     + ("+dirty" if records[0]["git"]["dirty"] else "")})
    return Table(pd.DataFrame(rows), precision=2)


def table(rows: list[dict]):
    """A list of rows (dicts) as a page's :class:`Table`."""
    return Table(pd.DataFrame(rows))


class Table:
    """A table as a page shows it: HTML in the book, plain text elsewhere, both the
    same at every execution (pandas' Styler gives each table a random id and its
    plain form is its memory address)."""

    def __init__(self, frame: pd.DataFrame, precision: int | None = None):
        self.frame, self.precision = frame, precision

    def _repr_html_(self) -> str:
        styler = self.frame.style.hide(axis="index").set_uuid(stable_hash(self.frame.to_json()))
        if self.precision is not None:
            styler = styler.format(precision=self.precision)
        return styler.to_html()

    def __repr__(self) -> str:
        return self.frame.to_string(index=False)

