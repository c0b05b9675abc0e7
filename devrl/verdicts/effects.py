"""The smallest effects of interest of the comparisons the thesis states as a difference.

For such a comparison, the smallest effect is the size below which a difference would not
matter to its sentence, declared with its reason before any claim is judged on the fresh
runs (:mod:`devrl.runs.fresh`), so that no declaration is chosen for the verdict it gives.

Where one is declared, an undecided claim also gets the verdict of the two
one-sided tests (TOST) against ±δ around its boundary: *equivalent within ±δ*
when its 90% interval lies inside, *not shown equivalent* otherwise. A claim the
thesis states as an equivalence ("≈", "equally", "at the same level") carries
its own margin and needs no declaration here. A comparison without a
declaration has no TOST verdict: neither the thesis nor its protocol gives a
size below which its difference would not matter (the accumulated rewards of
Chapter 2, a ratio of spreads, a step count).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SmallestEffect:
    """δ, in the claim's statistic's own units, and why that size."""

    delta: float
    reason: str


#: One evaluation of §3.4 runs ten 50-step test episodes at ε = 0.02, so a success
#: rate moves by steps of 0.1: a difference in mean success smaller than one test
#: episode in ten is below what a single evaluation of the thesis' protocol resolves.
_ONE_TEST_EPISODE = SmallestEffect(
    0.1, "one test episode in the ten of each evaluation (§3.4): a smaller difference in "
    "success is below what one evaluation of the thesis' protocol resolves")

#: ``{claim id: SmallestEffect}`` (:attr:`devrl.verdicts.claims.Claim.id`).
SMALLEST_EFFECTS = {
    "3.3-active-eps-beats-random-eps": _ONE_TEST_EPISODE,
    "3.3-active-eps-progresses-faster-early-on": _ONE_TEST_EPISODE,
    "3.3-active-eps-reaches-a-higher-final-accuracy": _ONE_TEST_EPISODE,
}
