"""Statistics over seeds (the leading axis of every array here).

The thesis plots medians with 25-75% bands (Chapters 2 and 4) and means with
one standard deviation (Chapter 3). Verdicts on claims need intervals whose
coverage holds at the book's sample sizes (4, 10 and 30 seeds or trials):
``tests/test_coverage.py`` simulates normal, skewed and 0/1 data at those
sizes. Student-t intervals of a mean (:func:`t_interval`), of paired
differences (:func:`paired_t_interval`) and Welch's interval of a difference of
independent means (:func:`welch_interval`) keep their 95% within a few points
on normal data and on rates of 10 trials from n = 4 on, and on 0/1 outcomes
from n = 10; the F interval of a ratio of standard deviations
(:func:`sd_ratio_interval`) on normal data; the exact intervals of a median
(:func:`median_interval`, the sign test's) and of a share (Clopper–Pearson,
:func:`binomial_interval`) cover at least their level on any data.
"""

from __future__ import annotations

import numpy as np
from scipy import stats as _scipy_stats

from devrl.runs.validation import check_float, check_int

#: The intervals a verdict may use, per kind of per-seed value, and the smallest
#: sample size from which ``tests/test_coverage.py`` verifies their 95% within
#: ±3 points. The kind is measured from the values (:func:`measured_kind`):
#: "binary" 0/1 outcomes; "tied" values half of which are one value (counts
#: that are mostly 0, shares stuck at 1), simulated as zero-inflated gamma
#: values and as shares with half their mass at 1; "near_bound" values in
#: [0, 1] closer to a bound than one standard deviation, simulated as
#: Beta(0.5, 6); "rate" other values in [0, 1], simulated as successes out of
#: 10 trials; "continuous" the rest, simulated normal. "skewed" (lognormal)
#: is simulated to show where the t interval fails; a skewness measured on 10
#: values is too noisy to classify by. The exact intervals
#: (:data:`CONSERVATIVE`) cover at least 95% whatever the distribution; their
#: coverage is only bounded from below.
CALIBRATED = {("t", "continuous"): 4, ("t", "rate"): 4, ("t", "binary"): 10,
              ("paired_t", "continuous"): 4, ("paired_t", "rate"): 4, ("paired_t", "binary"): 10,
              ("paired_t", "tied"): 30, ("paired_t", "near_bound"): 4,
              ("welch", "continuous"): 4, ("welch", "rate"): 4,
              ("sd_ratio", "continuous"): 4, ("paired_sd_ratio", "continuous"): 4,
              ("paired_sd_ratio", "rate"): 10,
              ("median", "continuous"): 10, ("median", "skewed"): 10, ("median", "rate"): 10,
              ("median", "tied"): 6, ("median", "near_bound"): 6,
              ("binomial", "binary"): 4, ("first_event", "censored"): 4, ("sign", "tied"): 4}
#: The intervals whose 90% version each side misses at most 5% (within 3 standard
#: errors, ``tests/test_coverage.py``), per kind and from the smallest sample size
#: verified: the ones the two one-sided tests of an equivalence may read. A
#: two-sided 95% interval can cover well and still lean: the t interval on 0/1
#: outcomes, on rates at n = 4 and on the paired differences of counts that are
#: mostly 0 misses above 8–14% of the time, below 2–4%.
TOST_CALIBRATED = {**{key: n for key, n in CALIBRATED.items()
                      if key not in (("t", "binary"), ("paired_t", "tied"))},
                   ("t", "rate"): 10, ("median", "censored"): 6}
#: Exact (distribution-free) intervals: coverage ≥ the nominal level.
CONSERVATIVE = ("median", "binomial", "first_event", "sign")
#: The sample sizes of the book (seeds or trials) at which coverage is verified.
SAMPLE_SIZES = (4, 10, 30)
#: The kinds :func:`measured_kind` tells apart.
KINDS = ("binary", "tied", "near_bound", "rate", "continuous")
#: The share of the values one value must hold for them to be "tied".
TIED_SHARE = 0.5


def measured_kind(*samples) -> str:
    """The kind of values (:data:`KINDS`) ``samples`` hold, measured from the values, never declared.

    Each sample holds one value per seed or trial. "binary" when all are 0 or 1; "tied" when one
    value holds at least :data:`TIED_SHARE` of them (of the paired differences a − b for two
    samples, which a paired interval sees); "near_bound" when all lie in [0, 1] and a sample's
    mean is closer to 0 or 1 than its standard deviation; "rate" when all lie in [0, 1];
    "continuous" otherwise. NaN values are left out."""
    arrays = [np.asarray(s, dtype=float).ravel() for s in samples]
    values = np.concatenate(arrays)
    values = values[np.isfinite(values)]
    if not len(values):
        raise ValueError("no finite value to measure the kind of")
    if np.isin(values, (0.0, 1.0)).all():
        return "binary"
    seen = arrays[0] - arrays[1] if len(arrays) == 2 else values
    seen = seen[np.isfinite(seen)]
    if len(seen) and np.unique(seen, return_counts=True)[1].max() >= TIED_SHARE * len(seen):
        return "tied"
    if values.min() < 0 or values.max() > 1:
        return "continuous"
    for x in arrays:
        x = x[np.isfinite(x)]
        if len(x) > 1 and min(x.mean(), 1 - x.mean()) < x.std(ddof=1):
            return "near_bound"
    return "rate"


def calibrated(interval: str, kind: str, n: int, table=None) -> bool:
    """Whether ``interval`` is verified for ``n`` values of ``kind``.

    The verification is that of :data:`CALIBRATED`, or of ``table``: :data:`TOST_CALIBRATED`
    for the two one-sided tests."""
    smallest = (CALIBRATED if table is None else table).get((interval, kind))
    return smallest is not None and n >= smallest


#: Stored curves are float32, and a competence of 90 successes in 100 is stored as
#: 0.899999976 < 0.9: thresholds are compared with this tolerance, so that float
#: rounding decides no comparison (float32's spacing on [0, 1] is below 1.2e-7; the
#: curves' own resolution is 1e-2 or coarser).
THRESHOLD_TOLERANCE = 1e-6


def at_least(values, threshold: float) -> np.ndarray:
    """values ≥ threshold, up to :data:`THRESHOLD_TOLERANCE`."""
    return np.asarray(values) >= threshold - THRESHOLD_TOLERANCE


def above(values, threshold: float) -> np.ndarray:
    """values > threshold, beyond :data:`THRESHOLD_TOLERANCE`."""
    return np.asarray(values) > threshold + THRESHOLD_TOLERANCE


def below(values, threshold: float) -> np.ndarray:
    """values < threshold, beyond :data:`THRESHOLD_TOLERANCE`."""
    return np.asarray(values) < threshold - THRESHOLD_TOLERANCE


def median_iqr(x, axis: int = 0):
    """Median and the 25th and 75th percentiles (linear interpolation)."""
    q25, median, q75 = np.percentile(np.asarray(x, dtype=float), [25, 50, 75], axis=axis)
    return median, q25, q75


def mean_std(x, axis: int = 0, ddof: int = 1):
    """Mean and standard deviation (sample standard deviation by default)."""
    x = np.asarray(x, dtype=float)
    return x.mean(axis=axis), x.std(axis=axis, ddof=ddof)


def _t(values, confidence: float):
    values = np.asarray(values, dtype=float)
    check_float("confidence", confidence, low=0.0, high=1.0)
    if values.ndim != 1 or len(values) < 2:
        raise ValueError(f"a t interval needs at least 2 values, got shape {values.shape}")
    return values, _scipy_stats.t.ppf(0.5 + confidence / 2, len(values) - 1)


def t_interval(x, confidence: float = 0.95) -> tuple[float, float, float]:
    """The mean of ``x`` (one value per seed) and its Student-t interval."""
    x, quantile = _t(x, confidence)
    mean, half = x.mean(), quantile * x.std(ddof=1) / np.sqrt(len(x))
    return float(mean), float(mean - half), float(mean + half)


def paired_t_interval(a, b, confidence: float = 0.95) -> tuple[float, float, float]:
    """mean(a − b) over seeds paired by index and its Student-t interval.

    Seeds are paired by index: the same seed under two settings."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape} vs {b.shape}")
    return t_interval(a - b, confidence)


def median_interval(x, confidence: float = 0.95) -> tuple[float, float, float]:
    """The median of ``x`` and its distribution-free interval between order statistics (the sign test's).

    The interval is [x_(k), x_(n+1−k)] with k the largest rank such that
    P(Binomial(n, ½) < k) ≤ (1 − confidence)/2; coverage ≥ ``confidence`` for any
    distribution (ties only widen it). Below 6 values no such k exists at 95% and the
    interval is (nan, nan): no verdict."""
    x = np.sort(np.asarray(x, dtype=float))
    check_float("confidence", confidence, low=0.0, high=1.0)
    n = len(x)
    tail = (1 - confidence) / 2
    k = int(_scipy_stats.binom.ppf(tail, n, 0.5))  # P(B ≤ k) ≥ tail: ranks 1..k are outside
    if _scipy_stats.binom.cdf(k, n, 0.5) > tail:
        k -= 1
    median = float(np.median(x)) if n else float("nan")
    if k < 0 or n == 0:
        return median, float("nan"), float("nan")
    return median, float(x[k]), float(x[n - 1 - k])


def paired_median_interval(a, b, confidence: float = 0.95) -> tuple[float, float, float]:
    """The median of the paired differences a − b and its sign-test interval (:func:`median_interval`).

    Seeds are paired by index."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape} vs {b.shape}")
    return median_interval(a - b, confidence)


def binomial_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float, float]:
    """The share successes / n and its Clopper–Pearson interval.

    The interval is exact: coverage ≥ ``confidence`` for every true share."""
    n = check_int("n", n, low=1)
    successes = check_int("successes", successes, low=0, high=n)
    check_float("confidence", confidence, low=0.0, high=1.0)
    tail = (1 - confidence) / 2
    low = _scipy_stats.beta.ppf(tail, successes, n - successes + 1) if successes else 0.0
    high = _scipy_stats.beta.ppf(1 - tail, successes + 1, n - successes) if successes < n else 1.0
    return successes / n, float(low), float(high)


def paired_sign_interval(a, b, confidence: float = 0.95):
    """The share of the untied pairs in which a > b, its Clopper–Pearson interval and their number.

    ``(share, low, high), untied``: the interval is the sign test's, exact given the untied
    pairs; (nan, 0, 1) without one. For values with many ties (counts that are mostly 0),
    where a tie is no evidence either way and a median or mean difference of 0 would read as
    a refutation."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape} vs {b.shape}")
    untied = int((a != b).sum())
    if not untied:
        return (float("nan"), 0.0, 1.0), 0
    return binomial_interval(int((a > b).sum()), untied, confidence), untied


def paired_first_event(a, b, horizon: float, confidence: float = 0.95):
    """Which of two paired runs sees an event first, when a run may end before its event.

    A time ≥ ``horizon`` is censored: the event never happened. A pair is informative when its
    order is known: both events happen at different times, or one happens and the other never
    does within the same horizon. Returns ``(share, low, high), informative, both_censored``:
    the share of informative pairs in which a's event comes first and its Clopper–Pearson
    interval (the sign test of a paired Gehan comparison, exact given the informative pairs);
    (nan, 0, 1) without one. Pairs where neither event happens, or both at the same step, say
    nothing about the order and never count for either side."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in shape: {a.shape} vs {b.shape}")
    a_seen, b_seen = a < horizon, b < horizon
    a_first = (a_seen & ~b_seen) | (a_seen & b_seen & (a < b))
    b_first = (b_seen & ~a_seen) | (a_seen & b_seen & (b < a))
    informative = int((a_first | b_first).sum())
    both_censored = int((~a_seen & ~b_seen).sum())
    if not informative:
        return (float("nan"), 0.0, 1.0), 0, both_censored
    return binomial_interval(int(a_first.sum()), informative, confidence), informative, both_censored


def median_interval_censored(x, horizon: float, confidence: float = 0.95):
    """:func:`median_interval` of times to an event where a time ≥ ``horizon`` is censored.

    A censored time is one whose event never happened: an order statistic that is censored
    is only a lower bound, so an upper end that falls on one is +inf."""
    median, low, high = median_interval(x, confidence)
    if not np.isnan(high) and high >= horizon:
        high = float("inf")
    if not np.isnan(median) and median >= horizon:
        median = float("inf")
    return median, low, high


def clipped(estimate, low_bound: float, high_bound: float) -> tuple[float, float, float]:
    """An ``(estimate, low, high)`` interval cut to the support [low_bound, high_bound] of its statistic.

    A true value lies in the support, so the cut interval covers whenever the whole one does
    (the same coverage), and it never claims values the statistic cannot take (a share above
    1)."""
    value, low, high = estimate
    return value, float(np.clip(low, low_bound, high_bound)), float(np.clip(high, low_bound, high_bound))


def welch_interval(a, b, confidence: float = 0.95) -> tuple[float, float, float]:
    """mean(a) − mean(b) for independent groups and Welch's interval."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    check_float("confidence", confidence, low=0.0, high=1.0)
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    diff, se = a.mean() - b.mean(), np.sqrt(va + vb)
    if se == 0:
        return float(diff), float(diff), float(diff)
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    half = _scipy_stats.t.ppf(0.5 + confidence / 2, dof) * se
    return float(diff), float(diff - half), float(diff + half)


def sd_ratio_interval(a, b, confidence: float = 0.95) -> tuple[float, float, float]:
    """sd(a) / sd(b) for independent groups and its F interval (exact for normal data).

    A claim that a varies less than b holds when the interval is below 1."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    check_float("confidence", confidence, low=0.0, high=1.0)
    sa, sb = a.std(ddof=1), b.std(ddof=1)
    if sb == 0:
        return float("nan"), float("nan"), float("nan")
    ratio, tail = sa / sb, (1 - confidence) / 2
    f_high = _scipy_stats.f.ppf(1 - tail, len(a) - 1, len(b) - 1)
    f_low = _scipy_stats.f.ppf(tail, len(a) - 1, len(b) - 1)
    return float(ratio), float(ratio / np.sqrt(f_high)), float(ratio / np.sqrt(f_low))


def paired_sd_ratio_interval(a, b, confidence: float = 0.95) -> tuple[float, float, float]:
    """sd(a) / sd(b) over seeds paired by index and its Pitman–Morgan interval.

    The interval is exact for bivariate normal data: with F = s_a²/s_b², r the correlation of a
    and b and K = 1 + 2(1 − r²) t²(n − 2) / (n − 2), the variance ratio lies in F·[K − √(K² −
    1), K + √(K² − 1)]."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    check_float("confidence", confidence, low=0.0, high=1.0)
    n = len(a)
    if a.shape != b.shape or n < 3:
        raise ValueError(f"paired samples of at least 3 values needed, got {a.shape}, {b.shape}")
    sa, sb = a.std(ddof=1), b.std(ddof=1)
    if sa == 0 or sb == 0:
        return float("nan"), float("nan"), float("nan")
    r = np.corrcoef(a, b)[0, 1]
    t = _scipy_stats.t.ppf(0.5 + confidence / 2, n - 2)
    k = 1 + 2 * (1 - r ** 2) * t ** 2 / (n - 2)
    f = (sa / sb) ** 2
    spread = np.sqrt(k ** 2 - 1)
    return float(sa / sb), float(np.sqrt(f * (k - spread))), float(np.sqrt(f * (k + spread)))


def holm(p) -> np.ndarray:
    """Holm's step-down adjusted p-values (family-wise error).

    The k-th smallest p times (m − k + 1), made non-decreasing, capped at 1."""
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    m = len(p)
    stepped = np.minimum(1.0, np.maximum.accumulate(p[order] * (m - np.arange(m))))
    out = np.empty(m)
    out[order] = stepped
    return out


def benjamini_hochberg(p) -> np.ndarray:
    """Benjamini–Hochberg adjusted p-values (false discovery rate), by scipy."""
    p = np.asarray(p, dtype=float)
    return _scipy_stats.false_discovery_control(p) if len(p) else p


def area_under_curve(curves, steps):
    """Per-seed area under each curve (trapezoidal rule) divided by the span of ``steps``.

    That is the mean height of the curve over the run."""
    steps = np.asarray(steps, dtype=float)
    return np.trapezoid(np.asarray(curves, dtype=float), steps, axis=-1) / (steps[-1] - steps[0])
