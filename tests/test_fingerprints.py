"""The code computes the numbers its experiments' numerics versions stand for
(:mod:`devrl.runs.fingerprint`); and the comparison catches what it must.

If ``test_*_block`` fails after a change: either the change was meant to move
the experiment's numbers (bump ``NUMERICS`` in its ``experiments.py``, then
``python -m devrl fingerprint --record EXPERIMENT``), or it is a regression.
"""

import functools

import numpy as np
import pytest

from devrl.runs import fingerprint

#: Not in `make unit`: it recomputes every experiment's fingerprint.
pytestmark = pytest.mark.slow


@functools.cache
def _check(experiment):
    return fingerprint.check(experiment)


@pytest.mark.parametrize("experiment", fingerprint.EXPERIMENTS)
def test_early_block(experiment):
    result = _check(experiment)
    assert result.recorded_numerics == result.numerics, result.message()
    assert not result.moved["early"], result.message()


@pytest.mark.parametrize("experiment", fingerprint.EXPERIMENTS)
def test_full_block(experiment):
    result = _check(experiment)
    if not result.same_platform:
        pytest.skip(f"{fingerprint.path(experiment)} was recorded on another platform "
                    f"({fingerprint.load(experiment)['platform']}, here {fingerprint.platform_tag()}): "
                    "its rounding grows over the full block, so only the early block is compared")
    assert not result.moved["full"], result.message()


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
    """A toy experiment whose numbers the test sets, its fingerprint in tmp_path."""
    state = {"value": 1.0, "numerics": 1}

    class Module:
        @property
        def NUMERICS(self):
            return state["numerics"]

    monkeypatch.setattr(fingerprint, "path", lambda experiment: tmp_path / f"{experiment}.json")
    monkeypatch.setattr(fingerprint, "experiments_module", lambda experiment: Module())
    monkeypatch.setattr(fingerprint, "compute", lambda experiment: {
        "early": {"a": np.array([state["value"]])}, "full": {"b": np.array([2 * state["value"]])}})
    return state


def test_moved_numbers_fail_with_what_moved_and_what_to_do(toy):
    fingerprint.record("toy")
    assert fingerprint.check("toy").ok
    toy["value"] = 1.5
    result = fingerprint.check("toy")
    assert not result.ok and result.moved == {"early": ["a: 1 of 1 values moved, most at (0,): 1.0 -> 1.5"],
                                              "full": ["b: 1 of 1 values moved, most at (0,): 2.0 -> 3.0"]}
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


def test_another_platform_compares_the_early_block_within_tolerance_only(toy, monkeypatch):
    fingerprint.record("toy")
    monkeypatch.setattr(fingerprint, "platform_tag", lambda: {"machine": "elsewhere"})
    toy["value"] = 1.0 + 1e-9  # rounding
    result = fingerprint.check("toy")
    assert result.ok and not result.same_platform and set(result.moved) == {"early"}
    toy["value"] = 1.1  # a real change
    assert not fingerprint.check("toy").ok
