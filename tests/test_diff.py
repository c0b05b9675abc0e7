"""``python -m devrl diff``: the claims that changed between two commits, and why."""

import json
import subprocess

import pytest

from devrl.clic.experiments import make_config
from devrl.commands import between
from devrl.runs.profiles import PROFILES
from devrl.runs.validation import ParameterError


def _claim(claim_id, value, verdict="holds"):
    return {"id": claim_id, "chapter": 4, "figure": "4.2A", "thesis": claim_id,
            "statistic": "mean C(k)", "method": "paired t", "note": "", "profile": "paper",
            "value": value, "ci_low": value - 0.1, "ci_high": value + 0.1, "verdict": verdict}


def _commit(root, claims, runs=()):
    (root / "claims").mkdir(exist_ok=True)
    (root / "claims" / "ch4.json").write_text(json.dumps(claims))
    for folder, config in runs:
        path = root / "results" / "clic" / "paper" / folder
        path.mkdir(parents=True)
        for seed in range(2):
            (path / f"run_{seed}.json").write_text(json.dumps(
                {"experiment": "clic", "profile": "paper", "numerics_version": 2, "config": config}))
    subprocess.run(["git", "-C", str(root), "add", "-A"], check=True)
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t",
                    "commit", "-qm", "c"], check=True)
    return subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], check=True,
                          capture_output=True, text=True).stdout.strip()


@pytest.fixture
def repo(tmp_path):
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    return tmp_path


def test_diff_lists_exactly_the_changed_claims_with_the_runs_behind_them(repo):
    paper = PROFILES["paper"]
    wide = make_config("E6/CLIC/all", paper, hidden=[400, 300])
    a = _commit(repo, [_claim("4.2A-one", 0.2), _claim("4.2A-two", 0.5), _claim("4.2A-gone", 1.0)])
    b = _commit(repo, [_claim("4.2A-one", 0.2 + 1e-15), _claim("4.2A-two", 0.05, "inconclusive"),
                       _claim("4.2A-new", 0.3)],
                runs=[("abcd-n2", wide)])
    changes = {c.id: c for c in between.diff(repo, a, b)}
    assert sorted(changes) == ["4.2A-gone", "4.2A-new", "4.2A-two"]  # rounding is no change
    two = changes["4.2A-two"]
    assert two.moved["verdict"] == ("holds", "inconclusive") and two.moved["value"] == (0.5, 0.05)
    assert two.reasons == ["runs: E6/CLIC/all (hidden=[400, 300]), numerics 2: 2 runs added "
                           "(results/clic/paper/)"]
    assert changes["4.2A-gone"].reasons == ["claim removed"]
    assert "2 claims" not in between.report(list(changes.values()), "A", "B")


def test_a_changed_analysis_is_named_when_no_run_changed(repo):
    a = _commit(repo, [_claim("4.2A-one", 0.2)])
    changed = dict(_claim("4.2A-one", 0.4), method="sign test")
    b = _commit(repo, [changed])
    (change,) = between.diff(repo, a, b)
    assert change.reasons == ["method: 'paired t' -> 'sign test'"]


def test_an_unknown_revision_is_named(repo):
    _commit(repo, [])
    with pytest.raises(ParameterError, match="revision 'nope'"):
        between.diff(repo, "nope", "HEAD")
