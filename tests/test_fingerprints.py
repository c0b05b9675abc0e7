"""The code computes the numbers its experiments' numerics versions stand for
(:mod:`devrl.runs.fingerprint`); and the comparison catches what it must.

If ``test_*_block`` fails after a change: either the change was meant to move
the experiment's numbers (bump ``NUMERICS`` in its ``experiments.py``, then
``python -m devrl fingerprint --record EXPERIMENT``), or it is a regression.
"""

import functools
import sys

import numpy as np
import pytest

from devrl.runs import fingerprint

#: Not in `make unit`: it recomputes every experiment's fingerprint.
pytestmark = pytest.mark.slow


@functools.cache
def _check(experiment):
    return fingerprint.check(experiment)


@pytest.mark.parametrize("block", fingerprint.BLOCKS)
@pytest.mark.parametrize("experiment", fingerprint.EXPERIMENTS)
def test_block(experiment, block):
    """Each block agrees with this platform's record, or with another's as far as it can."""
    result = _check(experiment)
    assert result.recorded_numerics == result.numerics, result.message()
    assert not result.moved.get(block), result.message()
    if block not in result.compared:
        pytest.skip(f"the {experiment} fingerprint has no {block} block")
    if not result.compared[block]:
        pytest.skip(result.unrecorded_message(block))


def test_every_experiment_is_recorded_on_this_platform_or_says_how_to_record_it():
    """The full block, the one that catches what a few updates cannot, is compared here
    wherever a record of this platform exists; the message names the platforms recorded."""
    for experiment in fingerprint.EXPERIMENTS:
        result = _check(experiment)
        if result.own:
            assert result.compared["full"] and not result.unrecorded["full"], experiment
        else:
            assert "python -m devrl fingerprint --record" in result.unrecorded_message("full")
            assert all(p in result.unrecorded_message("full") for p in result.platforms)


def test_exact_comparison_catches_one_ulp_and_tolerance_forgives_it():
    old = {"q": np.array([1.0, 2.0]), "gone": np.zeros(1)}
    new = {"q": np.array([1.0, np.nextafter(2.0, 3.0)]), "new": np.zeros(1)}
    moved = fingerprint.differences(old, new, exact=True)
    assert moved[0] == "gone: no longer computed" and moved[1] == "new: new"
    assert moved[2].startswith("q: 1 of 2 values moved, most at (1,): 2.0 -> 2.0000000000000004")
    assert fingerprint.differences({"q": old["q"]}, {"q": new["q"]}, exact=False) == []
    assert fingerprint.differences({"q": old["q"]}, {"q": 1.01 * new["q"]}, exact=False)


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """A toy experiment whose numbers, platform and commit the test sets."""
    state = {"value": 1.0, "probe": 3.0, "numerics": 1, "platform": {"machine": "here"},
             "dirty": False}

    class Module:
        @property
        def NUMERICS(self):
            return state["numerics"]

    from devrl.runs import provenance

    monkeypatch.setattr(fingerprint, "path", lambda experiment: tmp_path / f"{experiment}.json")
    monkeypatch.setattr(fingerprint, "experiments_module", lambda experiment: Module())
    monkeypatch.setattr(fingerprint, "platform_tag", lambda: state["platform"])
    monkeypatch.setattr(provenance, "git_state", lambda: {"commit": "c0ffee", "dirty": state["dirty"]})
    monkeypatch.setattr(provenance, "uncommitted_code",
                        lambda: ["devrl/toy/fingerprint.json"] + ["devrl/toy/x.py"] * state["dirty"])
    monkeypatch.setattr(fingerprint, "compute", lambda experiment: {
        "early": {"a": np.array([state["value"]])}, "full": {"b": np.array([2 * state["value"]])},
        "probes": {"p": np.array([state["probe"]])}})
    return state


def test_moved_numbers_fail_with_what_moved_and_what_to_do(toy):
    fingerprint.record("toy")
    assert fingerprint.check("toy").ok
    toy["value"] = 1.5
    result = fingerprint.check("toy")
    assert not result.ok and result.moved == {"early": ["a: 1 of 1 values moved, most at (0,): 1.0 -> 1.5"],
                                              "full": ["b: 1 of 1 values moved, most at (0,): 2.0 -> 3.0"],
                                              "probes": []}
    message = result.message()
    assert "bump NUMERICS in devrl/toy/experiments.py (1 -> 2" in message
    assert "python -m devrl fingerprint --record toy" in message and "regression" in message


def test_recording_moved_numbers_needs_a_numerics_bump(toy):
    fingerprint.record("toy")
    toy["value"] = 1.5
    with pytest.raises(fingerprint.FingerprintMoved, match="bump NUMERICS"):
        fingerprint.record("toy")
    toy["numerics"] = 2
    assert not fingerprint.check("toy").ok  # recorded for version 1
    assert "re-record" in fingerprint.check("toy").message()
    assert fingerprint.record("toy") == "toy: recorded for numerics version 2"
    assert fingerprint.check("toy").ok


def test_another_platform_compares_early_within_tolerance_probes_exactly_and_full_not(toy):
    fingerprint.record("toy")
    toy["platform"] = {"machine": "elsewhere"}
    toy["value"] = 1.0 + 1e-9  # rounding
    result = fingerprint.check("toy")
    assert result.ok and not result.own
    assert result.compared == {"early": 1, "full": 0, "probes": 1}
    assert result.unrecorded["full"] == ["b"] and "--record toy" in result.unrecorded_message("full")
    toy["value"] = 1.1  # a real change
    assert not fingerprint.check("toy").ok
    toy["value"], toy["probe"] = 1.0, float(np.nextafter(3.0, 4.0))  # probes: the same bits anywhere
    assert fingerprint.check("toy").moved["probes"]


def test_a_platforms_record_is_added_from_a_clean_commit_and_then_compares_its_full_block(toy):
    fingerprint.record("toy")
    toy["platform"], toy["value"] = {"machine": "elsewhere"}, 1.0 + 1e-9
    toy["dirty"] = True
    with pytest.raises(fingerprint.RecordRefused, match="clean commit"):
        fingerprint.record("toy")
    toy["dirty"] = False
    assert fingerprint.record("toy").startswith("toy: added this platform's record")
    saved = fingerprint.load("toy")
    assert [r.platform for r in saved.records] == [{"machine": "here"}, {"machine": "elsewhere"}]
    assert saved.records[1].git == {"commit": "c0ffee", "dirty": False}
    assert fingerprint.check("toy").own and fingerprint.check("toy").compared["full"] == 1
    toy["value"] = float(np.nextafter(1.0 + 1e-9, 2.0))  # one ulp: caught on this platform now
    assert fingerprint.check("toy").moved["full"]
    toy["platform"], toy["value"] = {"machine": "here"}, 1.0  # the first platform is unchanged
    assert fingerprint.check("toy").ok


def test_a_platform_whose_early_block_moved_is_not_recorded_and_a_bump_keeps_only_its_record(toy):
    fingerprint.record("toy")
    toy["platform"], toy["value"] = {"machine": "elsewhere"}, 1.1
    with pytest.raises(fingerprint.FingerprintMoved):
        fingerprint.record("toy")
    toy["numerics"] = 2
    fingerprint.record("toy")
    assert [r.platform for r in fingerprint.load("toy").records] == [{"machine": "elsewhere"}]


def test_quantities_new_to_a_platforms_record_are_added_and_old_ones_kept(toy, monkeypatch):
    fingerprint.record("toy")
    computed = fingerprint.compute("toy")
    computed["full"]["c"] = np.array([5.0])
    monkeypatch.setattr(fingerprint, "compute", lambda experiment: computed)
    assert fingerprint.check("toy").unrecorded["full"] == ["c"]
    assert fingerprint.record("toy").startswith("toy: added quantities to this platform's record")
    assert fingerprint.check("toy").compared["full"] == 2


def _mutation_script():
    import importlib.util

    spec = importlib.util.spec_from_file_location("mutation_test", fingerprint.REPO_ROOT / "scripts"
                                                  / "mutation_test.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # a dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("mutant", _mutation_script().MUTANTS, ids=lambda m: m.what)
def test_each_mutant_applies_once_and_its_committed_result_says_it_is_caught(mutant):
    """A listed mutant still names one place of the code, and ``benchmarks/mutation.md`` (the
    last ``make mutation``, committed with its machine) holds its verdict: caught."""
    source = (fingerprint.REPO_ROOT / "devrl" / mutant.path).read_text()
    assert source.count(mutant.old) == 1, (mutant.path, mutant.old)
    result = (fingerprint.REPO_ROOT / "benchmarks" / "mutation.md").read_text()
    rows = [line for line in result.splitlines() if f"| {mutant.what} |" in line]
    assert len(rows) == 1 and "| caught" in rows[0], (mutant.what, rows)
    assert "make mutation" in result and " at commit `" in result
