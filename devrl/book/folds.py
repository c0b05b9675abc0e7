"""What a page folds away: a part a reader rarely needs, behind a summary that says what it holds.

The fold is a sphinx-design dropdown, ``<details>`` in the built page."""

from __future__ import annotations

import html


def folded_markdown(summary: str, body: str) -> str:
    """``body`` (MyST Markdown) folded behind ``summary``, as a page's Markdown output.

    Four backticks, so that the body may hold a fenced block of its own."""
    return f"````{{dropdown}} {summary}\n:class-container: devrl-fold\n\n{body.strip()}\n````"


def folded_html(summary: str, body: str) -> str:
    """``body`` (HTML) folded behind ``summary`` (plain text), as a page's HTML output."""
    return (f'<details class="devrl-fold"><summary>{html.escape(summary)}</summary>'
            f"{body}</details>")
