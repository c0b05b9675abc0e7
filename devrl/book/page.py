"""What a chapter notebook needs: validated parameters, the result store, where figures and claims go.

A notebook's ``parameters`` cell holds ``profile``, ``results_dir``,
``figures_dir`` and ``claims_path``; :func:`open_chapter` checks them all
before anything is computed and returns a :class:`Chapter`.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from devrl import chapters
from devrl.book import animation, plotting
from devrl.book.folds import folded_html
from devrl.book.reporting import (
    claim_anchors,
    claim_values,
    claims_html,
    claims_table,
    interpretation,
    math_html,
    multiplicity,
    page_headline,
    reproduction,
    values_name,
)
from devrl.book.rerun import rerun_line, rerunnable
from devrl.book.terms import BADGES, badge
from devrl.chapters import check_chapter, resolve_profile
from devrl.runs.profiles import Profile, get_profile
from devrl.runs.progress import duration
from devrl.runs.provenance import REPO_ROOT, stable_hash
from devrl.runs.store import ResultStore
from devrl.runs.validation import check_str
from devrl.verdicts.claims import Claim, with_influence
from devrl.verdicts.records import read_claims, write_claims
from devrl.verdicts.sensitivity import SensitivityRow, with_analyses

DEFAULT_FIGURES = REPO_ROOT / "figures"
CAPTIONS = REPO_ROOT / "book" / "thesis_captions.json"


@dataclass
class Chapter:
    """A chapter being regenerated at one profile."""

    number: int
    profile: Profile
    store: ResultStore
    figures_dir: Path
    claims_path: Path | None
    claims: list[Claim] = field(default_factory=list)

    def save_figure(self, fig, number, alt: str | None = None) -> list[Path]:
        """Save a figure of this chapter and show it on the page; the paths of the files saved.

        It is saved as ``fig<chapter>_<number>`` (PNG, SVG and the CSV of what it plots) and shown
        on the page as those files, under its thesis caption, with alt text drawn from its data
        and links to its vector form, its data and its runs' folder. One not at the thesis'
        profile says which it is in its corner, so that a copy of it cannot pass for a thesis
        figure. ``alt``: the alt text, where the figure's data cannot say what it shows (a map
        rather than curves)."""
        import matplotlib.pyplot as plt
        from IPython.display import Markdown, display

        if self.profile.name != "paper":
            fig.text(0.995, 0.005, profile_label(self.profile, self.number), ha="right",
                     va="bottom", fontsize=7, color="0.4")
        paths = plotting.save_figure(fig, self.figures_dir, self.number, number)
        label = f"Figure {self.number}.{number}".replace("_", " ")
        alt = f"{label}. {alt}" if alt else plotting.alt_text(fig, label)
        smallest = plotting.smallest_text_px(fig)
        plt.close(fig)
        display(Markdown(figure_markdown(thesis_caption(f"{self.number}.{number}"), paths, alt,
                                         self.runs_folder(), smallest)))
        if rerunnable(chapters.chapter(self.number), f"{self.number}.{number}"):
            display(Markdown(rerun_line(f"{self.number}.{number}", self.profile.name, self.store)))
        return paths

    @property
    def sizes(self):
        """The chapter's run sizes at its profile (its runs, steps, ...)."""
        return chapters.chapter(self.number).sizes(self.profile)

    @property
    def thesis_sizes(self):
        """The chapter's run sizes at the thesis protocol (profile ``paper``)."""
        return chapters.chapter(self.number).sizes(get_profile("paper"))

    def runs_folder(self) -> str:
        """Where this chapter's runs are stored, as the repository names it."""
        folder = self.store.root / chapters.chapter(self.number).package / self.profile.name
        if folder.resolve().is_relative_to(REPO_ROOT):
            return f"{folder.resolve().relative_to(REPO_ROOT)}/"
        return f"{self.store.root.name}/{folder.relative_to(self.store.root)}/"

    def save_animation(self, draw, curves, fps: float, alt: str) -> list[Path]:
        """Draw, save and show the chapter's animation; the paths of the files saved.

        Draws the watched run's frames (``draw(curves)``), saves the chapter's animation
        (``anim<chapter>.gif`` and its poster PNG) and shows it on the page as that file; on a
        machine that cannot draw them, says so on the page instead (nothing saved)."""
        from IPython.display import Markdown, display

        try:
            frames = draw(curves)
        except animation.RenderingUnavailable as error:
            display(Markdown(f"*The animation cannot be drawn on this machine: {error}*"))
            return []
        paths = animation.save_animation(frames, self.figures_dir, self.number, fps)
        display(Markdown(image_directive(paths[0], alt, "devrl-animation")))
        return list(paths)

    def add_claims(self, claims: list[Claim]):
        """Record a figure's claims; what the page shows under the figure (a :class:`ClaimsView`).

        Writes every claim so far and these claims' per-run values (``claims<chapter>_<figure>.csv``
        beside the figure's files, :func:`devrl.book.reporting.claim_values`). What the page shows:
        their interpretation, their table, whose rows carry the ids the scorecard links to
        (:func:`devrl.book.reporting.claim_anchors` over the page's claims so far, so that they
        are unique on it), and the download of their values."""
        first = len(self.claims)
        self.claims.extend(claims)
        if self.claims_path is not None:
            write_claims(self.claims_path, self.claims)
        return ClaimsView(claims, claim_anchors(self.claims)[first:], self._write_values(claims))

    def _write_values(self, claims: list[Claim]) -> Path | None:
        """Write the per-run values of ``claims`` into the figures' folder; their path.

        None for no claim: no figure to name the file after."""
        if not claims:
            return None
        path = self.figures_dir / values_name(self.number, claims)
        path.parent.mkdir(parents=True, exist_ok=True)
        # as plotting.save_figure writes a figure's CSV: a rerun on the same results
        # rewrites it byte for byte
        claim_values(claims).to_csv(path, index=False, float_format="%.6g", lineterminator="\n")
        return path

    def decided(self, results: dict, *figures: str) -> dict:
        """``results`` with the configurations of ``figures`` extended to the runs decided for them.

        Those are the runs a ``python -m devrl decide`` recorded for them
        (:func:`devrl.verdicts.decided.decided_results`): the figures' claims are computed on all
        of them."""
        from devrl.verdicts.decided import decided_results

        return decided_results(results, self.number, self.profile, self.store, *figures)

    def multiplicity(self):
        """What an adjustment for the book's many tests changes on this page.

        :func:`devrl.book.reporting.multiplicity`, the other chapters' claims read from the files
        beside this chapter's."""
        from IPython.display import Markdown

        others = []
        if self.claims_path is not None:
            for path in sorted(self.claims_path.parent.glob("ch*.json")):
                if path.name == self.claims_path.name:
                    continue
                try:
                    others += read_claims(path)
                except FileNotFoundError:  # its chapter restarted beside this one
                    continue  # (the regeneration rewrites this cell from every final set)
        return Markdown(multiplicity(self.claims, others))

    def headline(self):
        """The page's answer before its figures (:func:`devrl.book.reporting.page_headline`).

        From this chapter's claims as its last regeneration wrote them: the regeneration rewrites it
        from the claims it has just computed."""
        from IPython.display import Markdown

        path = self.claims_path
        return Markdown(page_headline(read_claims(path) if path and path.exists() else []))

    def add_analyses(self, sensitivity: list[SensitivityRow]) -> None:
        """Record each claim's rows of the page's sensitivity table, and write the claims again.

        Among each claim's alternatives, the rows that read the same runs another way, and among its
        settings the others (:func:`devrl.verdicts.sensitivity.with_analyses`)."""
        self.claims = with_analyses(self.claims, sensitivity)
        if self.claims_path is not None:
            write_claims(self.claims_path, self.claims)

    def add_influence(self, influence: list[dict]) -> None:
        """Record each claim's single runs without which its verdict changes, and write the claims again.

        The rows of :func:`devrl.verdicts.claims.single_run_influence`, which evaluated every claim of
        the page."""
        self.claims = with_influence(self.claims, influence)
        if self.claims_path is not None:
            write_claims(self.claims_path, self.claims)

    def add_seeds(self, evaluate) -> None:
        """Judge the page's claims again on their fresh runs, alone and pooled with the book's.

        This is the seeds axis of each claim, judged once every fresh run is stored
        (:mod:`devrl.verdicts.confirmation`; ``evaluate(results)``: the page's claims from
        ``{name: runs}``). Beside the claims file, ``fresh/ch<N>.json`` keeps the claims on the
        fresh runs alone and the A/A comparison of the book's runs with the fresh ones
        (:func:`devrl.verdicts.confirmation.aa_decisions`)."""
        from devrl.verdicts.confirmation import aa_decisions, fresh_files, pooled_results, with_fresh_runs

        pooled = pooled_results(self.number, self.profile, self.store)
        if pooled is None:
            return
        self.claims, fresh = with_fresh_runs(self.claims, evaluate, pooled)
        if self.claims_path is None:
            return
        write_claims(self.claims_path, self.claims)
        aa = aa_decisions(self.claims, fresh)
        path, aa_path, _ = fresh_files(self.claims_path.parent, self.number)
        path.parent.mkdir(exist_ok=True)
        write_claims(path, fresh)
        aa_path.write_text(json.dumps({"decided": aa.k, "tested": aa.n}) + "\n")

    def confirmation(self):
        """The page's "Fresh seeds" section, from its claims as they now are.

        :func:`devrl.book.confirmation_text.confirmation_section`; the regeneration rewrites it from
        their final records."""
        from IPython.display import Markdown

        from devrl.book.confirmation_text import confirmation_section
        from devrl.verdicts.confirmation import stored_checks

        aa, changes = (None, None) if self.claims_path is None else stored_checks(
            self.claims_path.parent, self.number)
        return Markdown(confirmation_section(self.claims, aa, changes))

    def reproduction(self):
        """The page's "What reproduces", from its claims as they now are.

        :func:`devrl.book.reporting.reproduction`; the regeneration rewrites it from their final
        records."""
        from IPython.display import Markdown

        return Markdown(reproduction(self.claims))


@functools.cache
def _captions() -> dict:
    return json.loads(CAPTIONS.read_text())


def thesis_caption(figure: str) -> str | None:
    """The thesis' caption of ``figure`` ("2.3") as the page quotes it above the regenerated figure.

    From ``book/thesis_captions.json``, copied from the thesis by ``scripts/extract_captions.py``;
    None for a figure of the book's own."""
    found = _captions().get(figure)
    if found is None:
        return None
    return (f"```{{admonition}} Thesis, Figure {figure} ({found['section']})\n"
            f":class: thesis-caption\n\n*{found['caption']}*\n```")


#: The key of a claims table's output metadata: its claims' ids and row anchors, by
#: which the regeneration renders the table again from the claims' final records.
VIEW_KEY = "devrl_claims"


class ClaimsView:
    """A figure's claims as the page shows them: in words, their table, the download of their values.

    What they say in words, then their table, each row the anchor ``anchors`` gives it (its figure
    cell), then the download of their per-run values (``values``: the CSV's path as the notebook
    reaches it, as :func:`figure_markdown` writes a figure's; None: no file)."""

    def __init__(self, claims: list[Claim], anchors: list[str] | None = None,
                 values: Path | None = None):
        self.claims, self.values = claims, values
        self.anchors = claim_anchors(claims) if anchors is None else anchors
        self.frame = claims_table(claims)

    @property
    def markdown(self) -> str:
        """The download of the claims' per-run values, as MyST ("" without them)."""
        if self.values is None:
            return ""
        return f"{{download}}`Per-run values of these claims (CSV) <{self.values}>`"

    def _repr_html_(self) -> str:
        summary, details = interpretation(self.claims)
        items = "".join(f"<li>{math_html(d)}</li>" for d in details)
        folded = (f'<details class="devrl-fold"><summary>In words: the {len(details)} '
                  f"{'claim' if len(details) == 1 else 'claims'} not holding as stated"
                  f"</summary><ul>{items}</ul></details>") if items else ""
        # a page lies in notebooks/, the glossary in book/
        return (f"<p>{math_html(summary)}</p>{folded}"
                + claims_html(self.claims, self.anchors, href_to_book="../book/"))

    def _ipython_display_(self) -> None:
        """Show the view as two outputs in order, the table then the download.

        One output shows one of its types only (Jupyter and myst-nb take text/html over
        text/markdown), and the download must be text/markdown, which the book parses as MyST
        (``nb_render_markdown_format``) so that its ``{download}`` role copies the CSV into the
        built book, as a figure's. As a cell's last expression (the notebooks'
        ``chapter.add_claims(...)``) this takes the place of the view's own output."""
        from IPython.display import Markdown, display

        display({"text/html": self._repr_html_(), "text/plain": repr(self)}, raw=True,
                metadata={VIEW_KEY: {"claims": [c.id for c in self.claims],
                                     "anchors": list(self.anchors)}})
        if self.markdown:
            display(Markdown(self.markdown))

    def __repr__(self) -> str:
        summary, details = interpretation(self.claims)
        return "\n".join([summary, *(f"- {d}" for d in details), "",
                          self.frame.to_string(index=False)])


def image_directive(path: Path, alt: str, css_class: str) -> str:
    """A MyST image of the file at ``path`` (as the notebook reaches it)."""
    return (f"```{{image}} {path}\n---\nalt: {json.dumps(alt, ensure_ascii=False)}\n"
            f"class: {css_class}\n---\n```")


def figure_markdown(caption: str | None, paths: list[Path], alt: str, runs: str,
                    smallest_px: float | None = None) -> str:
    """A figure as the page shows it: the thesis' caption, the bitmap with its alt text, the downloads.

    ``paths``: PNG, SVG, CSV, as saved. ``smallest_px``: the height of its smallest text in the
    bitmap's pixels, which the page's script keeps legible (``_static/devrl.js``); it reaches the
    page as a class, ``devrl-smallest-<tenths of a pixel>``, the one attribute an image directive
    lets through."""
    png, svg, csv = paths
    smallest = "" if smallest_px is None else f" devrl-smallest-{round(smallest_px * 10)}"
    image = image_directive(png, alt, "devrl-figure" + smallest)
    links = (f"{{download}}`Vector figure (SVG) <{svg}>` · "
             f"{{download}}`Plotted data (CSV) <{csv}>` · runs: `{runs}`")
    return "\n\n".join(part for part in (caption, image, links) if part)


def profile_label(profile: Profile, chapter: int) -> str:
    """``profile small: 4 runs × 100,000 steps`` for a chapter's figures."""
    spec = chapters.chapter(chapter)
    return (f"profile {profile.name}: {spec.runs(profile)} {spec.run_word} × "
            f"{spec.sizes(profile).steps:,} steps")


def _optional_path(name: str, value) -> Path | None:
    if value is None or isinstance(value, Path):
        return value
    return Path(check_str(name, value))


def open_chapter(number: int, profile=None, results_dir=None, figures_dir=None,
                 claims_path=None, strict=False, executor=None) -> Chapter:
    """Validate a notebook's parameters and set up its chapter, a :class:`Chapter`.

    The chapter holds its profile, its store (``strict``: a corrupt stored run is an error;
    ``executor``: how a missing run is computed, :func:`devrl.runs.executors.get_executor`'s
    name), where its figures and claims go."""
    from devrl.runs.executors import get_executor

    number = check_chapter(number)
    resolved = resolve_profile(profile, number)
    results = _optional_path("results_dir", results_dir)
    figures = _optional_path("figures_dir", figures_dir) or DEFAULT_FIGURES
    store = ResultStore(results, strict or None, get_executor(executor))
    plotting.use_style()
    return Chapter(number, resolved, store, figures, _optional_path("claims_path", claims_path))


def run_summary(results: dict[str, list]):
    """One row per configuration: seeds, steps, device, wall time and commits of its runs."""
    rows = []
    for name, runs in results.items():
        records = [r.record for r in runs]
        commits = sorted({(r["git"]["commit"] or "?")[:10] + ("+dirty" if r["git"]["dirty"] else "")
                          for r in records})
        rows.append({"configuration": name, "seeds": len(runs),
                     "steps": f"{records[0]['config']['steps']:,}",
                     "device": records[0]["device"]["type"],
                     "wall time per run": duration(
                         sum(r["wall_time_s"] for r in records) / len(records)),
                     "commits": ", ".join(commits)})
    return Table(pd.DataFrame(rows))


def table(rows: Sequence[dict | SensitivityRow], fold: str | None = None):
    """A list of rows (dicts, or sensitivity rows as they show themselves) as a page's :class:`Table`.

    The dicts' hidden columns (names starting with "_") are left out; ``fold``: the
    summary the table is folded behind (None: shown open)."""
    shown = (row.shown() if isinstance(row, SensitivityRow) else row for row in rows)
    return Table(pd.DataFrame([{k: v for k, v in row.items() if not k.startswith("_")}
                               for row in shown]), fold=fold)


def _cell_html(value) -> str:
    """A table's text cell as HTML.

    A verdict becomes its badge (:func:`devrl.book.terms.badge`), other text has its notation
    typeset (:func:`devrl.book.reporting.math_html`)."""
    if not isinstance(value, str):
        return value
    return badge(value, "../book/") if value in BADGES else math_html(value)


class Table:
    """A table as a page shows it, the same at every execution.

    HTML in the book (every verdict a badge), plain text elsewhere (pandas' Styler gives
    each table a random id and its plain form is its memory address)."""

    def __init__(self, frame: pd.DataFrame, precision: int | None = None,
                 formatters: dict | None = None, fold: str | None = None):
        """Hold ``frame`` to show it as a page's table.

        ``formatters``: a column's cells as HTML (e.g. a link), in the book only; ``fold``: the
        summary the table is folded behind (None: shown open)."""
        self.frame, self.precision, self.fold = frame, precision, fold
        text = {name: _cell_html for name in frame.columns if frame[name].dtype == object}
        self.formatters = text | (formatters or {})

    def _repr_html_(self) -> str:
        styler = self.frame.style.hide(axis="index").set_uuid(stable_hash(self.frame.to_json()))
        if self.precision is not None:
            styler = styler.format(precision=self.precision)
        if self.formatters:
            styler = styler.format(self.formatters, subset=list(self.formatters))
        return styler.to_html() if self.fold is None else folded_html(self.fold, styler.to_html())

    def __repr__(self) -> str:
        return self.frame.to_string(index=False)
