import dataclasses

import pytest

from devrl.chapters import CHAPTERS
from devrl.runs.profiles import PROFILES, Profile, get_profile, resolve_profile
from devrl.runs.validation import ParameterError, check_choice, check_float, check_int


def test_check_choice_names_parameter_and_allowed_values():
    with pytest.raises(ParameterError, match=r"profile='nonsense'.*'smoke', 'small', 'paper'"):
        get_profile("nonsense")


@pytest.mark.parametrize("value", [1.5, "3", True, None])
def test_check_int_rejects_non_integers(value):
    with pytest.raises(ParameterError, match="steps must be an integer"):
        check_int("steps", value)


def test_check_int_range():
    assert check_int("seeds", 3, low=1, high=3) == 3
    with pytest.raises(ParameterError, match=r"seeds=0 is out of range; allowed: \[1, inf\]"):
        check_int("seeds", 0, low=1)


def test_check_float_accepts_ints_and_rejects_strings():
    assert check_float("beta", 4, low=0) == 4.0
    with pytest.raises(ParameterError, match="beta must be a number"):
        check_float("beta", "4")


def test_check_choice_returns_value():
    assert check_choice("env", "E6", ("E6", "Eh")) == "E6"


def test_three_profiles_grow_in_size():
    smoke, small, paper = (PROFILES[n] for n in ("smoke", "small", "paper"))
    for section in ("gaze", "abcl", "clic"):
        for field in dataclasses.fields(getattr(paper, section)):
            a, b, c = (getattr(getattr(p, section), field.name) for p in (smoke, small, paper))
            assert a <= b <= c, (section, field.name)


def test_paper_profile_is_the_thesis_protocol():
    paper = PROFILES["paper"]
    assert (paper.gaze.runs, paper.gaze.steps, paper.gaze.switch_steps) == (30, 800, 2000)
    assert (paper.abcl.runs, paper.abcl.steps, paper.abcl.log_every, paper.abcl.warmup) == \
        (10, 500_000, 1000, 192)
    assert (paper.clic.runs, paper.clic.steps, paper.clic.log_every, paper.clic.warmup,
            paper.clic.demo_every) == (10, 500_000, 2000, 10_000, 5000)


def test_profile_rejects_non_positive_sizes():
    good = PROFILES["smoke"]
    with pytest.raises(ParameterError, match=r"bad\.ClicSizes\.runs=0 is out of range"):
        Profile("bad", good.gaze, good.abcl, dataclasses.replace(good.clic, runs=0))


def test_resolve_profile_order(monkeypatch):
    assert resolve_profile(None, 4).name == CHAPTERS[4].profile
    monkeypatch.setenv("DEVRL_PROFILE", "smoke")
    assert resolve_profile(None, 4).name == "smoke"
    assert resolve_profile("paper", 4).name == "paper"
    monkeypatch.setenv("DEVRL_PROFILE", "huge")
    with pytest.raises(ParameterError, match="profile='huge'"):
        resolve_profile(None, 4)


def test_resolve_profile_rejects_unknown_chapter():
    with pytest.raises(ParameterError, match=r"chapter=7 is not allowed; choose one of: 2, 3, 4"):
        resolve_profile("smoke", 7)


def test_a_profile_whose_runs_would_log_nothing_is_refused_before_any_compute():
    smoke = PROFILES["smoke"]
    with pytest.raises(ParameterError, match=r"AbclSizes.steps=100 is below its log_every=200"):
        dataclasses.replace(smoke, abcl=dataclasses.replace(smoke.abcl, steps=100))
    with pytest.raises(ParameterError, match=r"ClicSizes.steps=400 is below its log_every=500"):
        dataclasses.replace(smoke, clic=dataclasses.replace(smoke.clic, steps=400))
