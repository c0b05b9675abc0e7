"""Chapter 2's readings of a figure that goes against the thesis, on hand-built
trials: the tutor's deficit told apart as fewer discoveries or less collected,
and the planner's effect on levels and verdicts."""

import numpy as np

from devrl.gaze.experiments import FIGURES, parse_name
from devrl.gaze.readings import planner_reading, tutor_reading, tutor_rows
from devrl.runs.store import RunResult
from devrl.verdicts.claims import Claim


def _trial(first=None, every=100, steps=800):
    reward = np.zeros(steps, np.float32)
    if first is not None:
        reward[first - 1::every] = 100.0
    return RunResult({"reward": reward}, {"config": {"steps": steps}})


def _results(found_of):
    """Figure 2.3's configurations, 10 trials each; ``found_of(mu, nu)`` of them find
    the task at step 100 (rewarded every 100 steps: 800 in all), the others never."""
    results = {}
    for name in FIGURES["2.3"]:
        p = parse_name(name)
        k = found_of(p["mu"], p["nu"])
        results[name] = [_trial(100 if t < k else None) for t in range(10)]
    return results


def test_a_tutor_deficit_from_fewer_discoveries_is_said_so():
    # with the tutor at ν = 0: 2 of 10 find the task, against 6 without; higher elsewhere
    results = _results(lambda mu, nu: (2 if mu else 6) if nu == 0 else (9 if mu else 5))
    rows = tutor_rows(results)
    first = rows[[r["ν"] for r in rows].index("0")]
    assert first["found the task, with the tutor"] == "2 of 10"
    assert first["reward of those, without"] == "800"
    text = tutor_reading(rows)
    assert "lower with the tutor at ν = 0:" in text
    assert "2 of 10 trials find the task with the tutor against 6 of 10 without" in text
    assert "The deficit is in discovery" in text


def test_no_deficit_no_reading_against_the_thesis():
    text = tutor_reading(tutor_rows(_results(lambda mu, nu: 8 if mu else 3)))
    assert text.startswith("With the tutor the mean accumulated reward is higher at every ν")


def _claims_of(results):
    """One claim: the tutor's gain at ν = 10 is above 0 (its verdict from the sign)."""
    gain = (np.mean([r.curves["reward"].sum() for r in results["ANY/R100/mu1/nu10"]])
            - np.mean([r.curves["reward"].sum() for r in results["ANY/R100/mu0/nu10"]]))
    return [Claim.test(chapter=2, figure="2.3", thesis="the tutor helps", statistic="gain",
                       value=gain, ci=(gain - 1, gain + 1), direction="greater", profile="t", n=10)]


def test_the_planner_reading_names_the_verdicts_it_changes():
    vi = _results(lambda mu, nu: 8 if mu else 3)
    uct = _results(lambda mu, nu: 1 if mu else 2)  # less everywhere, the gain reversed
    text = planner_reading({"vi": vi, "uct": uct}, _claims_of)
    assert "UCT accumulates less than value iteration in 8 of 8 configurations" in text
    assert ("1 of Figure 2.3's 1 claims change verdict under UCT: “the tutor helps” "
            "(holds → does not hold)") in text
    same = planner_reading({"vi": vi, "uct": vi}, _claims_of)
    assert "in 0 of 8" in same and "keep their verdicts" in same
