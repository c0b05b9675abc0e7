"""The claims an executed page shows, rendered again from their final records (:func:`write_final_views`).

A page executed before the other chapters, or before its own claims were final, could only
show an earlier state."""

from __future__ import annotations

from pathlib import Path

from devrl.runs.files import atomic_write
from devrl.verdicts.records import read_claims

#: The cells whose outputs a regeneration rewrites from every chapter's final claims
#: (beside the claims tables, found by their outputs' metadata, and the cell whose
#: id is ``multiplicity``).
HEADLINE_SOURCE, REPRODUCTION_SOURCE, CONFIRMATION_SOURCE = (
    "chapter.headline()", "chapter.reproduction()", "chapter.confirmation()")


def _set_markdown(cell, text: str) -> None:
    import nbformat

    cell.outputs = [nbformat.v4.new_output(
        "execute_result", data={"text/markdown": text,
                                "text/plain": "<IPython.core.display.Markdown object>"},
        execution_count=cell.execution_count)]


def _rewrite_views(cell, by_anchor: dict) -> None:
    """Render each claims table among ``cell``'s outputs again from the final records of its claims.

    ``by_anchor`` holds the chapter's claims by row anchor."""
    from devrl.book.page import VIEW_KEY, ClaimsView

    for output in cell.get("outputs", []):
        view = output.get("metadata", {}).get(VIEW_KEY)
        if view is None:
            continue
        missing = [a for a in view["anchors"] if a not in by_anchor]
        if missing:
            raise ValueError(f"claims table of {', '.join(missing)}: no such claim in "
                             "claims.json")
        final = ClaimsView([by_anchor[a] for a in view["anchors"]], view["anchors"])
        output["data"] = {"text/html": final._repr_html_(), "text/plain": repr(final)}


def write_final_views(notebooks: dict[int, Path], claims_path: Path) -> None:
    """Render every place a page shows its claims from their final records in ``claims_path``.

    The records are final after every reading, setting, run left out, adjustment and
    confirmation. The places are the claims table under each figure, the headline (the cell
    ``chapter.headline()``), "What reproduces" (``chapter.reproduction()``) and
    "many claims at once" (the cell ``multiplicity``). A page executed before the
    other chapters, or before its own claims were final, could only show an
    earlier state; a second regeneration rewrites nothing."""
    import nbformat

    from devrl.book.confirmation_text import confirmation_section
    from devrl.book.reporting import claim_anchors, multiplicity, page_headline, reproduction
    from devrl.verdicts.confirmation import stored_checks

    everything = read_claims(claims_path) if claims_path.exists() else []
    claims: dict = {}
    for c in everything:
        claims.setdefault(c.chapter, []).append(c)
    for chapter, path in notebooks.items():
        if chapter not in claims:
            continue
        mine = claims[chapter]
        by_anchor = dict(zip(claim_anchors(mine), mine))
        notebook = nbformat.read(path, as_version=4)
        others = [c for c in everything if c.chapter != chapter]
        for cell in notebook.cells:
            if cell.get("id") == "multiplicity":
                _set_markdown(cell, multiplicity(mine, others))
            elif cell.cell_type == "code" and cell.source.strip() == HEADLINE_SOURCE:
                _set_markdown(cell, page_headline(mine))
            elif cell.cell_type == "code" and cell.source.strip() == REPRODUCTION_SOURCE:
                _set_markdown(cell, reproduction(mine))
            elif cell.cell_type == "code" and cell.source.strip() == CONFIRMATION_SOURCE:
                _set_markdown(cell, confirmation_section(
                    mine, *stored_checks(claims_path.parent / "claims", chapter)))
            elif cell.cell_type == "code":
                _rewrite_views(cell, by_anchor)
        write_notebook(notebook, path)


def write_notebook(notebook, path: Path) -> None:
    """Write ``notebook`` to ``path`` as nbformat writes it, by an atomic rename.

    A stop never leaves a page half written."""
    import nbformat

    text = nbformat.writes(notebook)
    data = (text if text.endswith("\n") else text + "\n").encode()
    atomic_write(path, lambda handle: handle.write(data))
