"""Each claim keeps the per-run values it was computed from: the page offers them
as a CSV beside the figure's files, claims.json never holds them, and each claim's
row in its table is an anchor the scorecard links to."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest

from devrl.book.page import open_chapter
from devrl.verdicts.claims import Claim
from devrl.verdicts.estimates import first_event, interval, named_samples, sign
from devrl.verdicts.records import claim_record, read_claims, write_claims


def _values(claim):
    return {name: list(values) for name, values in claim.values}


def _paired_claim(a, b, figure="4.2A", thesis="Bob helps: all > none"):
    estimate, note = interval("paired_t", a, b)
    return Claim.from_estimate(found=(estimate, note), chapter=4, figure=figure, thesis=thesis,
                               statistic="mean C(k): all − none", direction="greater",
                               profile="paper", n=len(a))


def test_a_paired_claim_keeps_exactly_the_two_samples_it_was_computed_from():
    a, b = np.array([0.5, 0.75, 0.25, 1.0, 0.625]), np.array([0.25, 0.5, 0.25, 0.5, 0.125])
    claim = _paired_claim(a, b)
    assert claim.method == "paired t"  # the interval's own path, not a fallback
    assert _values(claim) == {"a": [0.5, 0.75, 0.25, 1.0, 0.625],
                              "b": [0.25, 0.5, 0.25, 0.5, 0.125]}
    a[0] = 99.0  # the caller's arrays are not the claim's
    assert claim.values[0][1][0] == 0.5
    with pytest.raises(ValueError):
        claim.values[0][1][0] = 1.0


@pytest.mark.parametrize("samples, method", [
    (([1.0, 2.0],), "t"),  # n = 2: no interval is verified, no verdict
    (([np.nan] * 4,), ""),  # no value at all
    (([0.0, 1.0, 1.0, 1.0, 0.0, 1.0],), "Clopper–Pearson"),  # binary values: a share
])
def test_every_path_of_the_interval_gate_carries_its_samples(samples, method):
    estimate, _ = interval("t", *samples)
    assert estimate.method == method
    assert [name for name, _ in estimate.samples] == ["x"]
    np.testing.assert_array_equal(estimate.samples[0][1], samples[0])


def test_the_event_and_sign_helpers_carry_their_pairs_and_an_untestable_claim_has_none():
    a, b = [3.0, np.inf, 5.0], [4.0, 6.0, 2.0]
    for estimate, _ in (first_event(a, b, np.inf), sign(a, b)):
        assert [name for name, _ in estimate.samples] == ["a", "b"]
        np.testing.assert_array_equal(estimate.samples[1][1], b)
    from devrl.gaze.claims import _share
    estimate, _ = _share(np.array([True, False, True]))  # a share of trials: its 0/1 hits
    assert _values(Claim.from_estimate(found=(estimate, ""), chapter=2, figure="2.4", thesis="t",
                                       statistic="s", direction="greater", profile="paper",
                                       n=3)) == {"x": [1.0, 0.0, 1.0]}
    untestable = Claim.untestable(chapter=3, figure="3.3", thesis="t", statistic="s",
                                  profile="small", needs=500_000, reached=100_000)
    assert untestable.values == ()


def test_claims_json_is_unchanged_by_the_values(tmp_path):
    claim = _paired_claim([0.5, 0.75, 0.25, 1.0, 0.625], [0.25, 0.5, 0.25, 0.5, 0.125])
    bare = replace(claim, values=())
    assert claim.values and "values" not in claim_record(claim)
    assert claim_record(claim) == claim_record(bare)
    write_claims(tmp_path / "with.json", [claim])
    write_claims(tmp_path / "bare.json", [bare])
    assert (tmp_path / "with.json").read_bytes() == (tmp_path / "bare.json").read_bytes()
    (read,) = read_claims(tmp_path / "with.json")
    assert read.values == () and read == replace(read, values=claim.values)  # not compared


def _figure_claims():
    kwargs = dict(chapter=4, direction="greater", profile="paper")
    return [
        Claim.test(figure="4.2A", thesis="all > none", statistic="mean C(k): all − none",
                   value=0.5, ci=(0.1, 0.9), n=3, values=named_samples([1.5, 1 / 3, 2e-7],
                                                                        [1.0, 0.0, np.nan]),
                   **kwargs),
        Claim.untestable(chapter=4, figure="4.2B", thesis="late", statistic="s", profile="paper",
                         needs=500_000, reached=150_000),
        Claim.test(figure="4.2B", thesis="O5, O6 mastered", statistic="final C(k), all (> 0.9)",
                   value=0.95, ci=(0.9, 1.0), n=2, values=named_samples([0.9, 1.0]),
                   threshold=0.9, **kwargs),
    ]


EXPECTED_CSV = (
    "claim,statistic,sample,run,value\n"
    "4.2A-all-gt-none,mean C(k): all − none,a,0,1.5\n"
    "4.2A-all-gt-none,mean C(k): all − none,a,1,0.333333\n"
    "4.2A-all-gt-none,mean C(k): all − none,a,2,2e-07\n"
    "4.2A-all-gt-none,mean C(k): all − none,b,0,1\n"
    "4.2A-all-gt-none,mean C(k): all − none,b,1,0\n"
    "4.2A-all-gt-none,mean C(k): all − none,b,2,\n"
    "4.2B-o5-o6-mastered,final C(k), all (> 0.9),x,0,0.9\n"
    "4.2B-o5-o6-mastered,final C(k), all (> 0.9),x,1,1\n"
).replace("final C(k), all (> 0.9)", '"final C(k), all (> 0.9)"')  # a comma: quoted


def test_add_claims_writes_the_figures_per_run_values_and_links_them(tmp_path, monkeypatch):
    figures = tmp_path / "figures"
    chapter = open_chapter(4, "paper", results_dir=tmp_path, figures_dir=figures,
                           claims_path=tmp_path / "ch4.json")
    view = chapter.add_claims(_figure_claims())
    path = figures / "claims4_2.csv"
    assert sorted(p.name for p in figures.iterdir()) == ["claims4_2.csv"]
    assert path.read_text() == EXPECTED_CSV
    assert view.markdown == f"{{download}}`Per-run values of these claims (CSV) <{path}>`"
    assert "values" not in json.loads((tmp_path / "ch4.json").read_text())[0]
    # a notebook shows the table, then the link: two outputs, in that order
    shown = []
    monkeypatch.setattr("IPython.display.display", lambda obj, **kw: shown.append(obj))
    view._ipython_display_()
    assert shown[0]["text/html"] == view._repr_html_()
    assert shown[1].data == view.markdown
    # a rerun on the same results rewrites the file byte for byte
    before = path.read_bytes()
    path.write_text("stale")
    open_chapter(4, "paper", results_dir=tmp_path, figures_dir=figures).add_claims(
        _figure_claims())
    assert path.read_bytes() == before


def test_each_claim_row_is_the_anchor_the_scorecard_links_to(tmp_path):
    from devrl.book.scorecard import scorecard

    notebook = tmp_path / "ch4.ipynb"
    notebook.write_text(json.dumps({"cells": [
        {"cell_type": "markdown", "source": ["## Imitating Bob (Figure 4.2)\n"]}]}))
    chapter = open_chapter(4, "paper", results_dir=tmp_path, figures_dir=tmp_path / "figures",
                           claims_path=tmp_path / "ch4.json")
    claims = _figure_claims()
    twin = replace(claims[0], figure="4.2a")  # its id differs, its anchor would not
    views = [chapter.add_claims(claims[:1]), chapter.add_claims(claims[1:] + [claims[0], twin])]
    page_ids = [i for v in views for i in re.findall(r'<a id="([^"]+)" href="#\1">',
                                                     v._repr_html_())]
    assert page_ids == ["claim-4-2a-all-gt-none", "claim-4-2b-late",
                        "claim-4-2b-o5-o6-mastered", "claim-4-2a-all-gt-none-2",
                        "claim-4-2a-all-gt-none-3"]
    links = re.findall(r'href="\.\./notebooks/ch4\.html#(claim-[^"]+)"',
                       scorecard(read_claims(tmp_path / "ch4.json"), {4: notebook}))
    assert links == page_ids
