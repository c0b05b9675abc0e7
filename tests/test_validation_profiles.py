import dataclasses

import pytest

from devrl.chapters import CHAPTERS, resolve_profile
from devrl.runs.profiles import PROFILES, get_profile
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
    for spec in CHAPTERS.values():
        smoke, small, paper = (spec.sizes(PROFILES[n]) for n in ("smoke", "small", "paper"))
        for field in dataclasses.fields(paper):
            a, b, c = (getattr(sizes, field.name) for sizes in (smoke, small, paper))
            assert a <= b <= c, (spec.package, field.name)


def test_paper_profile_is_the_thesis_protocol():
    paper = PROFILES["paper"]
    gaze, abcl, clic = (CHAPTERS[n].sizes(paper) for n in (2, 3, 4))
    assert (gaze.runs, gaze.steps, gaze.switch_steps) == (30, 800, 2000)
    assert (abcl.runs, abcl.steps, abcl.log_every, abcl.warmup) == (10, 500_000, 1000, 192)
    assert (clic.runs, clic.steps, clic.log_every, clic.warmup, clic.demo_every) == \
        (10, 500_000, 2000, 10_000, 5000)


def test_every_chapter_has_sizes_at_every_profile_and_no_other():
    for spec in CHAPTERS.values():
        assert set(spec.experiment.sizes) == set(PROFILES)


def test_sizes_reject_non_positive_values():
    with pytest.raises(ParameterError, match=r"ClicSizes\.runs=0 is out of range"):
        CHAPTERS[4].experiment.resized(PROFILES["smoke"], runs=0)


def test_a_resized_profile_keeps_its_name_and_the_other_chapters_sizes():
    tiny = CHAPTERS[3].experiment.resized(PROFILES["smoke"], steps=400)
    assert tiny.name == "smoke" and CHAPTERS[3].sizes(tiny).steps == 400
    assert CHAPTERS[4].sizes(tiny) == CHAPTERS[4].sizes(PROFILES["smoke"])
    assert CHAPTERS[3].experiment.make_config("active", tiny)["steps"] == 400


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
        CHAPTERS[3].experiment.resized(smoke, steps=100)
    with pytest.raises(ParameterError, match=r"ClicSizes.steps=400 is below its log_every=500"):
        CHAPTERS[4].experiment.resized(smoke, steps=400)
