"""The glossary's terms as the pages link them: a word linked to its entry, a verdict as a badge."""

from __future__ import annotations

import re

from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE


def glossary_anchor(term: str) -> str:
    """The id Sphinx gives ``term`` on the glossary page (``book/glossary.md``)."""
    return "term-" + re.sub(r"[^A-Za-z0-9]+", "-", term).strip("-")


def glossary_link(word: str, href_to_book: str) -> str:
    """``word`` as an HTML link to its glossary entry.

    ``href_to_book``: the path from the page to the book's ``book/`` folder (``""`` from a page in
    it)."""
    return (f'<a class="devrl-term" href="{href_to_book}glossary.html#'
            f'{glossary_anchor(word)}">{word}</a>')


#: Each verdict's badge class (``_static/devrl.css``: colour beside the word, never instead).
BADGES = {HOLDS: "holds", FAILS: "fails", INCONCLUSIVE: "inconclusive",
          NO_VERDICT: "none", NOT_TESTABLE: "untestable"}


def badge(verdict: str, href_to_book: str = "") -> str:
    """A verdict as every table shows it: its word in a labelled badge, linked to its glossary entry.

    ``href_to_book``: as :func:`glossary_link`'s."""
    return (f'<a class="devrl-term" href="{href_to_book}glossary.html#{glossary_anchor(verdict)}">'
            f'<span class="verdict verdict-{BADGES[verdict]}">{verdict}</span></a>')
