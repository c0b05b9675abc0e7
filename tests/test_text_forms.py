"""Each notebook's text form (``notebooks/text/``, MyST markdown) holds exactly the
committed notebook's cells, and a regeneration executes the text form with the
committed notebook's cell ids, so a page edited as text regenerates to the same
file when nothing else changed."""

import jupytext
import nbformat
import pytest

from devrl.book import text_forms
from devrl.chapters import CHAPTERS

CHAPTER = pytest.mark.parametrize("chapter", list(CHAPTERS))


def _committed_cells(chapter):
    notebook = nbformat.read(text_forms.NOTEBOOKS_DIR / CHAPTERS[chapter].notebook, as_version=4)
    return [c for c in notebook.cells if "injected-parameters" not in c.metadata.get("tags", [])]


@CHAPTER
def test_the_text_form_holds_the_notebooks_cells(chapter):
    text = jupytext.read(text_forms.text_form(chapter), fmt=text_forms.TEXT_FORMAT)
    assert [(c.cell_type, c.source) for c in text.cells] == [
        (c.cell_type, c.source) for c in _committed_cells(chapter)]


@CHAPTER
def test_a_regeneration_executes_the_text_form_with_the_committed_ids(chapter):
    executed = text_forms.source_notebook(chapter)
    assert [c.id for c in executed.cells] == [c.id for c in _committed_cells(chapter)]


def test_an_edit_of_the_text_form_is_what_executes(tmp_path, monkeypatch):
    monkeypatch.setattr(text_forms, "NOTEBOOKS_DIR", tmp_path)
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# Chapter 4"),
                                               nbformat.v4.new_code_cell("x = 1")])
    nbformat.write(notebook, tmp_path / CHAPTERS[4].notebook)
    text_forms.write_text_form(4)
    text = text_forms.text_form(4)
    text.write_text(text.read_text().replace("x = 1", "x = 2"))
    executed = text_forms.source_notebook(4)
    assert executed.cells[1].source == "x = 2"
    assert executed.cells[0].id == notebook.cells[0].id


def test_a_missing_text_form_is_named(tmp_path, monkeypatch):
    monkeypatch.setattr(text_forms, "NOTEBOOKS_DIR", tmp_path)
    with pytest.raises(FileNotFoundError, match=r"text/ch3_abcl\.md: chapter 3's text form"):
        text_forms.source_notebook(3)


#: What a reader of a page need not see: its code, one toggle away.
HIDDEN = {"hide-input", "remove-input", "hide-cell", "remove-cell"}


@CHAPTER
def test_every_code_cell_is_folded_and_every_run_table_collapsed(chapter):
    text = jupytext.read(text_forms.text_form(chapter), fmt=text_forms.TEXT_FORMAT)
    for cell in (c for c in text.cells if c.cell_type == "code"):
        tags = set(cell.metadata.get("tags", []))
        assert tags & HIDDEN, cell.source
        if "run_summary(" in cell.source:
            assert "hide-output" in tags, cell.source
