"""The reproduction scorecard: every claim of the book with its verdict, one page.

Written by ``python -m devrl regenerate`` from ``claims.json`` (the claims the
chapters' notebooks computed), so it cannot disagree with them: counts per
chapter and overall, then one static table per chapter whose rows link to
the section of the chapter page that holds the claim's figure. Where the same
claims were also computed on a chapter's runs at another profile (``claims/small/``,
see :func:`devrl.cli.compare_claims`), its table shows those verdicts beside the
book's and says how many differ: what the longer runs changed.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

from docutils.nodes import make_id

from devrl.claims import NOT_TESTABLE, VERDICTS, Claim, read_claims
from devrl.files import atomic_write

TITLES = {2: "Novelty search and gaze following", 3: "Accuracy-based curriculum (DDPG)",
          4: "CLIC: imitation and a learning-progress curriculum"}
_FIGURE_HEADING = re.compile(r"^#{2,3} (.+\(Figures? (\d\.\d)[^)]*\))\s*$", re.MULTILINE)


def figure_anchors(notebook: Path) -> dict[str, str]:
    """``{"2.3": "curiosity-and-guidance-...-figure-2-3"}``: the HTML id of the
    section whose heading names each figure, in a chapter notebook."""
    cells = json.loads(notebook.read_text())["cells"]
    text = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    anchors: dict[str, str] = {}
    for heading, figure in _FIGURE_HEADING.findall(text):
        anchors.setdefault(figure, make_id(heading))
    return anchors


def _counts_row(label: str, claims: list[Claim]) -> str:
    counts = Counter(c.verdict for c in claims)
    return f"| {label} | " + " | ".join(str(counts[v]) for v in VERDICTS) + f" | {len(claims)} |"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _key(claim: Claim) -> tuple[str, str]:
    return claim.figure, claim.thesis


def _comparison(claims: list[Claim], other: list[Claim]) -> tuple[list[str], dict]:
    """The sentence introducing a chapter's comparison with ``other`` (the same
    claims at another profile) and the other verdict of each claim, by key."""
    verdicts = {_key(c): c.verdict for c in other}
    profile = other[0].profile
    changed = [verdicts[_key(c)] for c in claims if verdicts.get(_key(c), c.verdict) != c.verdict]
    text = (f"At `{profile}` (the same claims on its committed runs; the column *at "
            f"{profile}*, in bold where it differs): {len(changed)} of {len(claims)} verdicts "
            f"differ, {changed.count(NOT_TESTABLE)} of them because the claim was not "
            f"testable at `{profile}`.")
    return [text, ""], verdicts


def _table(claims: list[Claim], page: Path, other: list[Claim]) -> list[str]:
    anchors = figure_anchors(page)
    html = f"../notebooks/{page.stem}.html"
    header, verdicts = _comparison(claims, other) if other else ([], {})
    extra = f" at {other[0].profile} |" if other else ""
    lines = header + ["| figure | thesis claim | verdict | profile |" + extra,
                      "|---|---|---|---|" + "---|" * bool(other)]
    for c in claims:
        anchor = anchors.get(c.figure[:3])
        target = f"{html}#{anchor}" if anchor else html
        row = (f'| <a href="{target}">{c.figure}</a> | {_cell(c.thesis)} | '
               f"{c.verdict} | {c.profile} |")
        if other:
            then = verdicts.get(_key(c), "—")
            row += f" **{then}** |" if then not in ("—", c.verdict) else f" {then} |"
        lines.append(row)
    return lines + [""]


def scorecard(claims: list[Claim], notebooks: dict[int, Path],
              compared: dict[int, list[Claim]] | None = None) -> str:
    """The scorecard page (MyST markdown) for ``claims``; ``notebooks`` maps each
    chapter to its notebook, whose page the figure links point at; ``compared``
    maps a chapter to the same claims computed at another profile."""
    compared = compared or {}
    chapters = sorted({c.chapter for c in claims})
    lines = ["# Which of the thesis' claims reproduce?", "",
             "Every claim the chapters test, with the verdict computed from the regenerated "
             "data at the profile shown (the chapter pages give the statistic, its interval "
             "and the data behind each). Generated from `claims.json` by "
             "`python -m devrl regenerate`.", "",
             "| chapter | " + " | ".join(VERDICTS) + " | claims |",
             "|---|" + "---|" * (len(VERDICTS) + 1)]
    for ch in chapters:
        lines.append(_counts_row(f"{ch}", [c for c in claims if c.chapter == ch]))
        if compared.get(ch):
            lines.append(_counts_row(f"{ch} at {compared[ch][0].profile}", compared[ch]))
    lines += [_counts_row("**all**", claims), ""]
    for chapter in chapters:
        lines += [f"## Chapter {chapter}: {TITLES.get(chapter, '')}", ""]
        lines += _table([c for c in claims if c.chapter == chapter], notebooks[chapter],
                        compared.get(chapter, []))
    return "\n".join(lines)


def write_scorecard(claims_path: Path, notebooks: dict[int, Path], path: Path,
                    compared_dirs: dict[str, Path] | None = None) -> None:
    """Write the scorecard of the claims in ``claims_path`` to ``path``, beside the
    claims of each chapter found in ``compared_dirs`` (``{profile: dir}``, a
    ``ch<N>.json`` per chapter) at a profile other than the chapter's own."""
    claims = read_claims(claims_path)
    own = {c.chapter: c.profile for c in claims}
    compared = {}
    for profile, directory in (compared_dirs or {}).items():
        for chapter, profile_here in own.items():
            path_other = directory / f"ch{chapter}.json"
            if profile_here != profile and path_other.exists():
                compared[chapter] = read_claims(path_other)
    text = scorecard(claims, notebooks, compared).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: handle.write(text))
