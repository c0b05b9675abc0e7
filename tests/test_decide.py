"""``python -m devrl decide``: the runs that would decide a claim are planned
without computing, then computed as new seeds only, recorded, and used by the
claim's figure alone."""

import json

import pytest

from devrl.commands import decide
from devrl.commands.cli import main
from devrl.gaze.experiments import FIGURES, results
from devrl.runs.profiles import get_profile
from devrl.runs.provenance import REPO_ROOT
from devrl.runs.store import ResultStore
from devrl.runs.validation import ParameterError
from devrl.verdicts import decided
from devrl.verdicts.claims import Claim

SMOKE = get_profile("smoke")
CLAIM_ID = "2.5-with-nu-eq-10-the-tutors-guidance-is-continuous"


def _claim(verdict="inconclusive", n=2, ci=(-0.1, 0.3)):
    return Claim.test(chapter=2, figure="2.5", thesis="with ν = 10 the tutor's guidance is "
                      "continuous", statistic="s", value=0.1, ci=ci, direction="greater",
                      profile="smoke", n=n)


def _files(store):
    return {p: p.read_bytes() for p in store.root.rglob("run_*")}


@pytest.fixture
def stored(tmp_path):
    """A store holding the smoke profile's 2 trials of Figure 2.5's configurations."""
    store = ResultStore(tmp_path / "results")
    results(SMOKE, store, names=FIGURES["2.5"])
    return store


def test_a_dry_run_plans_only_the_missing_seeds_and_computes_nothing(stored, capsys):
    before = _files(stored)
    plan = decide.plan(_claim(), 4, "smoke", stored)
    assert plan.names == FIGURES["2.5"] and plan.runs == 4
    assert plan.missing == 2 * len(FIGURES["2.5"])  # trials 2 and 3 of each configuration
    assert plan.cost_s is not None and plan.cost_s > 0  # from the stored trials' wall times
    assert main(["decide", CLAIM_ID, "--profile", "smoke", "--runs", "4", "--dry-run",
                 "--results", str(stored.root)]) == 0
    assert "4 runs of each of 2 configurations of Figure 2.5 at smoke" in capsys.readouterr().out
    assert _files(stored) == before and not (stored.root / decided.DECIDED).exists()


def test_a_plan_refuses_what_cannot_be_decided_before_any_compute(stored):
    with pytest.raises(ParameterError, match="give --runs"):
        decide.plan(_claim(verdict="holds", ci=(0.1, 0.3)), None, "smoke", stored)
    with pytest.raises(ParameterError, match="runs=2"):  # no more than the profile's 2
        decide.plan(_claim(), 2, "smoke", stored)
    with pytest.raises(ParameterError, match="is not in .*that figure's: 2.5-with-nu-eq-0.1"):
        decide.find_claim("2.5-no-such-claim", REPO_ROOT / "claims.json")


def test_deciding_adds_new_seeds_leaves_the_stored_ones_and_extends_only_its_figure(stored):
    before = _files(stored)
    plan = decide.plan(_claim(), 3, "smoke", stored)
    decide.execute(plan, stored)
    after = _files(stored)
    assert {p: after[p] for p in before} == before  # not one stored byte changed
    assert len(after) == len(before) + 2 * len(FIGURES["2.5"])  # run files of trial 2
    assert json.loads((stored.root / decided.DECIDED).read_text()) == {"2": {"smoke": {"2.5": 3}}}
    book = results(SMOKE, stored, names=FIGURES["2.5"] + FIGURES["2.3"][:1])
    extended = decided.decided_results(book, 2, SMOKE, stored, "2.5")
    assert [len(extended[n]) for n in FIGURES["2.5"]] == [3, 3]
    assert len(extended[FIGURES["2.3"][0]]) == 2  # another figure's configuration: as it was
    # the first two are the stored trials themselves
    sha = lambda runs: [r.record["curves_sha256"] for r in runs]  # noqa: E731
    assert sha(extended[FIGURES["2.5"][0]][:2]) == sha(book[FIGURES["2.5"][0]])
    assert decided.decided_results(book, 2, SMOKE, stored, "2.3") is book
