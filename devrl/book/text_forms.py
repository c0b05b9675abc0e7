"""The notebooks' text forms (MyST markdown, through jupytext, in ``notebooks/text/``).

They are what is edited and reviewed; the module also makes the notebook a
regeneration executes from one (:func:`source_notebook`)."""

from __future__ import annotations

from pathlib import Path

from devrl.chapters import CHAPTERS
from devrl.runs.provenance import REPO_ROOT

NOTEBOOKS_DIR = REPO_ROOT / "notebooks"


#: The format of the notebooks' text forms (MyST markdown, through jupytext), kept in
#: ``notebooks/text/``: each holds its notebook's prose and code and is what is edited and
#: reviewed; the executed ``.ipynb`` beside them is the book's output.
TEXT_FORMAT = "md:myst"


def text_form(chapter: int) -> Path:
    """The chapter's text form: ``notebooks/text/ch<N>_<package>.md``."""
    return NOTEBOOKS_DIR / "text" / Path(CHAPTERS[chapter].notebook).with_suffix(".md").name


def source_notebook(chapter: int):
    """The notebook a regeneration executes: the cells of the chapter's text form.

    Each cell keeps the id and metadata of the committed notebook's same cell (so that an
    unchanged page regenerates to the same file) but the text form's tags (what the page
    hides is the text's to say)."""
    import jupytext
    import nbformat
    from jupytext.combine import combine_inputs_with_outputs

    path = text_form(chapter)
    if not path.exists():
        raise FileNotFoundError(f"{path}: chapter {chapter}'s text form is missing (write it "
                                f"from its notebook: jupytext --to text//{TEXT_FORMAT} "
                                f"notebooks/{CHAPTERS[chapter].notebook})")
    notebook = jupytext.read(path, fmt=TEXT_FORMAT)
    committed = NOTEBOOKS_DIR / CHAPTERS[chapter].notebook
    if committed.exists():
        tags = [cell.metadata.get("tags", []) for cell in notebook.cells]
        notebook = combine_inputs_with_outputs(notebook, nbformat.read(committed, as_version=4),
                                               fmt=TEXT_FORMAT)
        for cell, cell_tags in zip(notebook.cells, tags):
            if cell_tags or "tags" in cell.metadata:
                cell.metadata["tags"] = cell_tags
    return notebook


def write_text_form(chapter: int) -> Path:
    """Write the chapter's text form from its committed notebook; return its path.

    The cell papermill injects is left out. This is how a page edited as a notebook goes
    back to its text."""
    import jupytext
    import nbformat

    notebook = nbformat.read(NOTEBOOKS_DIR / CHAPTERS[chapter].notebook, as_version=4)
    notebook.cells = [c for c in notebook.cells
                      if "injected-parameters" not in c.metadata.get("tags", [])]
    path = text_form(chapter)
    path.parent.mkdir(parents=True, exist_ok=True)
    jupytext.write(notebook, path, fmt=TEXT_FORMAT)
    return path
