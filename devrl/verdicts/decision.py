"""A claim's verdict from its interval, with the verdict's p-value and two one-sided tests.

The vocabulary (*holds*, *does not hold*, *inconclusive*, *no verdict*, *not testable at this
profile*), the rule that maps an interval to one (:func:`verdict`), the p-value of a verdict
(:func:`decision_p`) and the two one-sided tests against a smallest effect (:func:`tost`)."""

from __future__ import annotations

import numpy as np

from devrl.runs.validation import check_choice, check_float

HOLDS, FAILS, INCONCLUSIVE = "holds", "does not hold", "inconclusive"
NO_VERDICT, NOT_TESTABLE = "no verdict", "not testable at this profile"
VERDICTS = (HOLDS, FAILS, INCONCLUSIVE, NO_VERDICT, NOT_TESTABLE)
DECIDED = (HOLDS, FAILS)
#: greater: statistic > threshold; less: statistic < threshold;
#: equivalent: |statistic - threshold| < margin.
DIRECTIONS = ("greater", "less", "equivalent")
ROUNDING = 1e-9


def decision_p(at, direction: str, threshold: float = 0.0, margin: float = 0.0) -> float | None:
    """The p-value of a claim's verdict, by inverting its interval.

    With c* the largest confidence at which the interval ``at(c)`` still decides the claim (it
    holds, or it does not hold), p = 1 − c*, so that the claim is decided at 95% exactly when
    p < 0.05. One decision per claim, whichever way it goes: this is what a family-wise or
    false-discovery adjustment over the book's claims takes. None without ``at``; 1 when no
    confidence decides it."""
    if at is None:
        return None

    def decided(confidence):
        _, low, high = at(confidence)
        return verdict(low, high, direction, threshold, margin) in (HOLDS, FAILS)

    low, high = 0.0, 1.0 - 1e-12
    if not decided(low + 1e-9):
        return 1.0
    if decided(high):
        return 1e-12
    for _ in range(50):  # intervals nest as the confidence grows: bisect the boundary
        middle = (low + high) / 2
        low, high = (middle, high) if decided(middle) else (low, middle)
    return 1.0 - low


def verdict(low: float, high: float, direction: str, threshold: float = 0.0,
            margin: float = 0.0) -> str:
    """The verdict of a claim whose statistic has confidence interval [low, high]."""
    check_choice("direction", direction, DIRECTIONS)
    check_float("margin", margin, low=0.0)
    if np.isnan(low) or np.isnan(high):  # no calibrated interval, or no value at all
        return NO_VERDICT
    if low > high:
        raise ValueError(f"confidence interval [{low}, {high}] has low > high")
    # Bounds within ROUNDING of the boundary count as on it: float rounding
    # (an interval bound of 1e-16 for an exact 0) never decides a verdict.
    # An unbounded end (a censored upper bound) stays unbounded.
    low, high = (round(x / ROUNDING) * ROUNDING if np.isfinite(x) else x for x in (low, high))
    if direction == "greater":
        return HOLDS if low > threshold else FAILS if high <= threshold else INCONCLUSIVE
    if direction == "less":
        return HOLDS if high < threshold else FAILS if low >= threshold else INCONCLUSIVE
    if threshold - margin < low and high < threshold + margin:
        return HOLDS
    if high <= threshold - margin or low >= threshold + margin:
        return FAILS
    return INCONCLUSIVE


#: The verdicts of the two one-sided tests at α = 0.05 against ±δ (the 90% interval
#: of the claim's own method inside (boundary − δ, boundary + δ), or not), and
#: :data:`NO_VERDICT` where that interval's one-sided coverage is not verified for
#: the claim's values (:data:`devrl.verdicts.stats.TOST_CALIBRATED`).
EQUIVALENT, NOT_SHOWN = "equivalent within ±δ", "not shown equivalent"
TOST = (EQUIVALENT, NOT_SHOWN, NO_VERDICT)
#: The confidence of the interval the two one-sided tests at 5% each read.
TOST_CONFIDENCE = 0.90


def tost(at, boundary: float, delta: float) -> str:
    """The two one-sided tests' verdict against ``boundary`` ± ``delta`` from a claim's interval.

    ``at`` gives the claim's interval at any confidence: :data:`EQUIVALENT` when its 90%
    interval lies strictly inside, :data:`NOT_SHOWN` otherwise or without one."""
    _, low, high = at(TOST_CONFIDENCE)
    if not (np.isfinite(low) and np.isfinite(high)):
        return NOT_SHOWN
    return EQUIVALENT if boundary - delta < low and high < boundary + delta else NOT_SHOWN
