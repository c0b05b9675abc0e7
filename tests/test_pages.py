"""Every place the committed book shows a claim says what its record in
``claims.json`` says: the claims table under each figure, the one-minute list and
"What reproduces" of its chapter, the scorecard's row (verdict, robustness and
the axes that move it, value and interval, Holm and BH). The pages are read back
with an HTML parser (``tests/pages.py``), not with the code that wrote them."""

import json
import math
import re

import nbformat
import pytest
from pages import FRAGILE_QUALIFIERS, listed, scorecard_rows, table_rows

from devrl.book.reporting import claim_anchors
from devrl.chapters import CHAPTERS
from devrl.runs.provenance import REPO_ROOT
from devrl.verdicts.records import claim_from_record


def _numbers(text: str) -> list[tuple[float, float]]:
    """The numbers of a shown "value [low, high]" with half a unit of each one's
    last digit (what its rounding may hide); ``[−1\u202f549, 609]`` has a thousands
    separator."""
    found = re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?",
                       text.replace("−", "-").replace("\u202f", ""))
    out = []
    for number in found:
        digits = len(number.split(".")[1].split("e")[0]) if "." in number else 0
        scale = 10 ** int(number.split("e")[1]) if "e" in number else 1
        out.append((float(number), 0.5 * 10 ** -digits * scale + 1e-12))
    return out


def disagreements(records: list[dict], shown, lists) -> list[str]:
    """Where a page's claim is not its record: ``shown``, the rows of claims tables
    and the scorecard (``pages.Shown``); ``lists``, (page, chapter,
    items) of the one-minute lists and "What reproduces" lists."""
    by_anchor = {}
    for chapter in {r["chapter"] for r in records}:
        mine = [r for r in records if r["chapter"] == chapter]
        by_anchor.update(zip(claim_anchors([claim_from_record(r) for r in mine]), mine))
    problems = []
    for s in shown:
        r = by_anchor.get(s.anchor)
        if r is None:
            problems.append(f"{s.where}: {s.anchor}: no such claim in claims.json")
            continue
        if s.verdict != r["verdict"]:
            problems.append(f"{s.where}: {r['id']}: verdict {s.verdict!r}, record {r['verdict']!r}")
        word = s.robustness.split(" (")[0].split(":")[0]
        if word != r["robustness"]:
            problems.append(f"{s.where}: {r['id']}: robustness {word!r}, "
                            f"record {r['robustness']!r}")
        moving = [axis for axis, a in (r.get("axes") or {}).items() if a["moves"]]
        if r["robustness"] == "fragile" and not all(f"{a}:" in s.robustness for a in moving):
            problems.append(f"{s.where}: {r['id']}: robustness does not name {moving}")
        wanted = ([] if math.isnan(r["value"]) else [r["value"]]) + (
            [] if math.isnan(r["ci_low"]) else [r["ci_low"], r["ci_high"]])
        got = _numbers(s.interval)
        if len(got) != len(wanted) or any(
                not math.isclose(v, w, rel_tol=0, abs_tol=tol) for (v, tol), w in zip(got, wanted)
                if not math.isnan(w)):
            problems.append(f"{s.where}: {r['id']}: interval {s.interval!r}, record "
                            f"{wanted}")
        if s.adjusted and s.adjusted != (r["adjusted"]["Holm"], r["adjusted"]["BH"]):
            problems.append(f"{s.where}: {r['id']}: adjusted {s.adjusted}, record "
                            f"{r['adjusted']}")
    for page, chapter, items in lists:
        by_sentence = {(r["figure"], r["thesis"]): r for r in records if r["chapter"] == chapter}
        for verdict, qualifier, figure, thesis in items:
            r = by_sentence.get((figure, thesis))
            if r is None:
                problems.append(f"{page}: Figure {figure}, “{thesis}”: no such claim")
                continue
            if verdict != r["verdict"]:
                problems.append(f"{page}: {r['id']}: listed as {verdict!r}, record {r['verdict']!r}")
            if qualifier.startswith(FRAGILE_QUALIFIERS) and r["robustness"] != "fragile":
                problems.append(f"{page}: {r['id']}: listed as {verdict!r} ({qualifier}), record "
                                f"{r['robustness']!r}")
    return problems


def committed_pages(root=REPO_ROOT):
    """What the committed book shows of its claims: each chapter notebook's
    outputs and the scorecard."""
    shown, lists = [], []
    for number, spec in CHAPTERS.items():
        notebook = nbformat.read(root / "notebooks" / spec.notebook, as_version=4)
        for cell in notebook.cells:
            for output in cell.get("outputs", []):
                data = output.get("data", {})
                if "text/html" in data:
                    shown += table_rows(data["text/html"], spec.notebook)
                if "text/markdown" in data:
                    items = listed(data["text/markdown"])
                    if items:
                        lists.append((spec.notebook, number, items))
    shown += scorecard_rows((root / "book" / "scorecard.md").read_text())
    return shown, lists


@pytest.fixture(scope="module")
def committed():
    return json.loads((REPO_ROOT / "claims.json").read_text()), committed_pages()


def test_every_committed_page_shows_each_claim_as_its_record_says(committed):
    records, (shown, lists) = committed
    # every claim appears in its chapter's tables and on the scorecard
    for where in ("scorecard", *(c.notebook for c in CHAPTERS.values())):
        ids = [s.anchor for s in shown if s.where == where]
        chapter = [n for n, c in CHAPTERS.items() if c.notebook == where]
        expected = [r for r in records if not chapter or r["chapter"] == chapter[0]]
        assert len(ids) == len(expected), where
    assert sum(len(items) for _, _, items in lists) > 20
    assert disagreements(records, shown, lists) == []


def test_a_claim_whose_page_and_record_differ_is_named(committed):
    records, (shown, lists) = committed
    edited = [dict(r) for r in records]
    target = next(r for r in edited if r["id"].startswith("4.2A-") and "all-gt-o1-o3" in r["id"])
    target["robustness"] = "robust"
    problems = disagreements(edited, shown, lists)
    assert problems and all(target["id"] in p for p in problems)
    assert any(p.startswith("scorecard:") for p in problems)
    assert any("only under this page's choices" in p for p in problems)


def test_a_claim_reversed_by_the_original_codes_setting_is_not_robust(committed):
    """Figure 4.2A "all > O1–O3" holds on the book's runs and reverses under the
    original code's Q-value start: fragile, its page naming the setting."""
    records, (shown, _) = committed
    record = next(r for r in records if r["id"].startswith("4.2A-")
                  and r["id"].endswith("all-gt-o1-o3"))
    assert record["verdict"] == "holds" and record["robustness"] == "fragile"
    assert any("reverses it" in m and "Q-values start at −100" in m
               for m in record["axes"]["setting"]["moves"])
    for row in (s for s in shown if s.anchor.endswith("all-gt-o1-o3")):
        assert row.robustness.startswith("fragile") and "Q-values start at −100" in row.robustness
