"""The reproduction scorecard: every claim of the book with its verdict, one page.

Written by ``python -m devrl regenerate`` from ``claims.json`` (the claims the
chapters' notebooks computed), so it cannot disagree with them: counts per
chapter and overall, then one static table per chapter whose rows link to
the section of the chapter page that holds the claim's figure.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

from docutils.nodes import make_id

from devrl.claims import VERDICTS, Claim, read_claims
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


def scorecard(claims: list[Claim], notebooks: dict[int, Path]) -> str:
    """The scorecard page (MyST markdown) for ``claims``; ``notebooks`` maps each
    chapter to its notebook, whose page the figure links point at."""
    chapters = sorted({c.chapter for c in claims})
    lines = ["# Which of the thesis' claims reproduce?", "",
             "Every claim the chapters test, with the verdict computed from the regenerated "
             "data at the profile shown (the chapter pages give the statistic, its interval "
             "and the data behind each). Generated from `claims.json` by "
             "`python -m devrl regenerate`.", "",
             "| chapter | " + " | ".join(VERDICTS) + " | claims |",
             "|---|" + "---|" * (len(VERDICTS) + 1)]
    lines += [_counts_row(f"{ch}", [c for c in claims if c.chapter == ch]) for ch in chapters]
    lines += [_counts_row("**all**", claims), ""]
    for chapter in chapters:
        page = notebooks[chapter]
        anchors = figure_anchors(page)
        html = f"../notebooks/{page.stem}.html"
        lines += [f"## Chapter {chapter}: {TITLES.get(chapter, '')}", "",
                  "| figure | thesis claim | verdict | profile |", "|---|---|---|---|"]
        for c in (c for c in claims if c.chapter == chapter):
            anchor = anchors.get(c.figure[:3])
            target = f"{html}#{anchor}" if anchor else html
            lines.append(f'| <a href="{target}">{c.figure}</a> | {_cell(c.thesis)} | '
                         f"{c.verdict} | {c.profile} |")
        lines.append("")
    return "\n".join(lines)


def write_scorecard(claims_path: Path, notebooks: dict[int, Path], path: Path) -> None:
    """Write the scorecard of the claims in ``claims_path`` to ``path``."""
    claims = read_claims(claims_path)
    text = scorecard(claims, notebooks).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, lambda handle: handle.write(text))
