"""``python -m devrl verify``: a tampered curves file or an edited record is named,
and a recomputed claim that differs from the committed one is named with what moved."""

import json
import shutil

from devrl.commands.verify import Findings, _compare, check_store
from devrl.runs.provenance import REPO_ROOT


def _one_committed_run(tmp_path):
    """A checkout whose store holds one committed Chapter 3 run, copied."""
    record = sorted((REPO_ROOT / "results" / "abcl" / "paper").glob("*/run_0.json"))[0]
    target = tmp_path / "results" / "abcl" / "paper" / record.parent.name
    target.mkdir(parents=True)
    for suffix in (".json", ".npz"):
        shutil.copy(record.with_suffix(suffix), target / f"run_0{suffix}")
    return target


def test_the_committed_store_is_verified_and_a_tampered_run_named(tmp_path):
    run = _one_committed_run(tmp_path)
    findings = Findings()
    check_store(tmp_path, findings)
    assert findings.ok and findings.checked[3] == ["1 runs' checksums and keys"]

    curves = (run / "run_0.npz").read_bytes()
    (run / "run_0.npz").write_bytes(curves[:-1] + bytes([curves[-1] ^ 1]))
    findings = Findings()
    check_store(tmp_path, findings)
    assert findings.problems[3] == [f"{run / 'run_0.npz'}: its checksum is not its record's "
                                    "(altered, truncated or missing)"]

    (run / "run_0.npz").write_bytes(curves)
    record = json.loads((run / "run_0.json").read_text())
    record["config"]["beta"] = 8.0  # an edited setting: the record no longer matches its key
    (run / "run_0.json").write_text(json.dumps(record))
    findings = Findings()
    check_store(tmp_path, findings)
    (problem,) = findings.problems[3]
    assert problem.endswith(f"not to the key it is stored under ({run.name})")


def test_a_recomputed_claim_that_moved_is_named_with_what_moved():
    claim = {"id": "3.3-x", "chapter": 3, "value": 0.5, "ci_low": float("nan"),
             "ci_high": float("nan"), "verdict": "inconclusive"}
    findings = Findings()
    _compare(3, [claim], [dict(claim)], findings)  # NaN intervals equal NaN
    assert findings.ok
    _compare(3, [claim], [dict(claim, value=0.6, verdict="holds")], findings)
    assert findings.problems[3] == ["claim 3.3-x: value, verdict differ (0.5 → 0.6, "
                                    "inconclusive → holds)"]
    _compare(3, [claim], [], findings)
    assert findings.problems[3][-1] == "claim 3.3-x: not recomputed"


def test_an_edited_robustness_word_is_named_with_its_claim(tmp_path):
    """A record whose robustness word is not what its own axes give (a hand edit
    of claims.json) is named; the committed records all give their own words."""
    from devrl.commands.verify import check_records

    records = json.loads((REPO_ROOT / "claims.json").read_text())
    findings = Findings()
    check_records(REPO_ROOT, findings)
    assert findings.ok and findings.checked[4] == ["32 records' derived fields"]
    target = next(r for r in records if r["id"].endswith("all-gt-o1-o3"))
    assert target["robustness"] == "fragile"
    target["robustness"] = "robust"
    (tmp_path / "claims.json").write_text(json.dumps(records))
    findings = Findings()
    check_records(tmp_path, findings)
    assert findings.problems == {4: [f"claim {target['id']}: robustness not what its record "
                                     "gives (robust → fragile)"]}


def test_a_page_whose_claims_table_is_not_what_claims_json_renders_is_named(tmp_path):
    """The committed chapter pages render from claims.json; a page whose claims
    table was edited (a verdict word in its HTML) is named with its cell."""
    import nbformat

    from devrl.book.page import VIEW_KEY
    from devrl.commands.verify import check_pages

    shutil.copytree(REPO_ROOT / "notebooks", tmp_path / "notebooks")
    shutil.copy(REPO_ROOT / "claims.json", tmp_path / "claims.json")
    shutil.copytree(REPO_ROOT / "claims", tmp_path / "claims")  # the fresh runs' judgments
    findings = Findings()
    check_pages(tmp_path, findings)
    assert findings.ok, findings.problems
    page = tmp_path / "notebooks" / "ch3_abcl.ipynb"
    notebook = nbformat.read(page, as_version=4)
    index, output = next((i, o) for i, c in enumerate(notebook.cells) for o in c.get("outputs", [])
                         if VIEW_KEY in o.get("metadata", {}))
    html = output["data"]["text/html"]
    output["data"]["text/html"] = html.replace(">inconclusive<", ">holds<", 1)
    assert output["data"]["text/html"] != html
    nbformat.write(notebook, page)
    findings = Findings()
    check_pages(tmp_path, findings)
    assert findings.problems == {3: [f"ch3_abcl.ipynb, cell {index} ({notebook.cells[index].id}): "
                                     "its claims are not what claims.json renders"]}


def test_an_edited_figure_or_paragraph_is_named_against_its_regeneration(tmp_path):
    """The committed figures and pages against a regeneration into ``--out``'s
    layout (here a copy of them, its pages naming their figures' folder as
    ``--out`` does): the same, nothing named; one value of a figure's CSV or one
    sentence of a page changed, that file or cell is named."""
    import nbformat

    from devrl.commands.verify import compare_outputs

    again = tmp_path / "again"
    shutil.copytree(REPO_ROOT / "figures", again / "figures")
    for page in (REPO_ROOT / "notebooks").glob("ch*.ipynb"):
        text = page.read_text().replace("../figures/", "figures/")
        (again / page.name).write_text(text)
    findings = Findings()
    compare_outputs(REPO_ROOT, again, findings)
    assert findings.ok and findings.checked[3] == ["its figures and page"]

    csv = again / "figures" / "fig3_3.csv"
    lines = csv.read_text().splitlines()
    header, first = lines[0], lines[1].split(",")
    k = next(k for k, x in enumerate(first) if x.replace(".", "", 1).replace("-", "", 1).isdigit())
    first[k] = str(float(first[k]) + 1.0)
    csv.write_text("\n".join([header, ",".join(first), *lines[2:]]) + "\n")
    page = again / "ch4_clic.ipynb"
    notebook = nbformat.read(page, as_version=4)
    index = next(i for i, c in enumerate(notebook.cells) if c.cell_type == "markdown" and i > 2)
    notebook.cells[index].source += " One sentence more."
    nbformat.write(notebook, page)
    findings = Findings()
    compare_outputs(REPO_ROOT, again, findings)
    assert findings.problems[3] == ["figures/fig3_3.csv: not what the stored runs draw"]
    cell = notebook.cells[index].get("id")
    assert [p for p in findings.problems[4] if "cell" in p] == [
        f"ch4_clic.ipynb, cell {index - 1} ({cell}): its text not what its execution gives"]
