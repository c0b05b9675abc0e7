"""Many claims at once and more runs: adjusted verdicts, and the runs that would decide a claim.

Each claim's verdict adjusted over the book's family (Holm, Benjamini–Hochberg) and the runs
an undecided claim needs to decide with 80% power (:func:`runs_to_decide`)."""

from __future__ import annotations

import numpy as np
from scipy.stats import norm

from devrl.runs.validation import check_choice
from devrl.verdicts import stats
from devrl.verdicts.claims import Claim
from devrl.verdicts.decision import FAILS, HOLDS, INCONCLUSIVE

#: The power at which :func:`runs_to_decide` sizes a claim's runs, and the most
#: runs (a multiple of the current ones) it calls feasible.
POWER, FEASIBLE = 0.8, 20


def runs_to_decide(c: Claim) -> float:
    """How many runs an undecided claim needs for its interval to decide it with 80% power.

    The runs are seeds or trials, of each configuration the claim compares, and the count holds
    if the effect and spread are what its data show: its interval's half-width h on the side of
    the nearest boundary, at distance d from the estimate, shrinks as 1/√n, and must reach
    d·z₀.₉₇₅ / (z₀.₉₇₅ + z₀.₈), so n' = n (h (z₀.₉₇₅ + z₀.₈) / (z₀.₉₇₅ d))² (normal theory: a
    guide, not a guarantee). inf when the estimate sits on a boundary or n' exceeds
    :data:`FEASIBLE` times n (no feasible number of runs decides it at the observed effect); NaN
    for a claim that is decided, not testable, or without an interval."""
    if c.verdict != INCONCLUSIVE or not (np.isfinite(c.ci_low) and np.isfinite(c.ci_high)):
        return float("nan")
    bounds = [b for b in (c.threshold - c.margin, c.threshold + c.margin) if np.isfinite(b)]
    nearest = min(bounds, key=lambda b: abs(b - c.value))
    distance = abs(nearest - c.value)
    half = (c.ci_high - c.value) if nearest > c.value else (c.value - c.ci_low)
    if distance == 0 or half <= 0:
        return float("inf")
    z, z_power = norm.ppf(0.975), norm.ppf(POWER)
    needed = c.n * (half * (z + z_power) / (z * distance)) ** 2
    return float(np.ceil(needed)) if needed <= FEASIBLE * c.n else float("inf")


#: The adjustments of the book's verdicts for testing many claims at once.
ADJUSTMENTS = {"Holm": "family-wise error (Holm)", "BH": "false discovery rate (Benjamini–Hochberg)"}


def adjusted_verdicts(claims: list[Claim], method: str) -> list[str | None]:
    """Each claim's verdict when its p-value is adjusted over all ``claims`` by ``method``.

    ``method`` is one of :data:`ADJUSTMENTS`. A decided claim stays decided when its adjusted
    p-value is below 0.05, and is inconclusive otherwise; an undecided claim stays so. The
    family is every claim with a p-value; a decided claim without one has no adjusted verdict
    (None)."""
    check_choice("method", method, ADJUSTMENTS)
    tested = [i for i, c in enumerate(claims) if c.p_value is not None]
    p = np.array([claims[i].p_value for i in tested])
    adjusted = dict(zip(tested, stats.holm(p) if method == "Holm" else stats.benjamini_hochberg(p)))
    out: list[str | None] = []
    for i, c in enumerate(claims):
        if c.verdict in (HOLDS, FAILS) and i not in adjusted:
            out.append(None)
        elif c.verdict in (HOLDS, FAILS):
            out.append(c.verdict if adjusted[i] < 0.05 else INCONCLUSIVE)
        else:
            out.append(c.verdict)
    return out
