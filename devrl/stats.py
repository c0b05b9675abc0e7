"""Statistics over seeds (the leading axis of every array here).

The thesis plots medians with 25-75% bands (Chapters 2 and 4) and means with
one standard deviation (Chapter 3). Verdicts on claims use percentile bootstrap
confidence intervals over seeds; with one task per figure, the stratified
bootstrap of Agarwal et al. (2021) reduces to this.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import stats as _scipy_stats

from devrl.validation import check_float, check_int

Statistic = Callable[..., np.ndarray]


def median_iqr(x, axis: int = 0):
    """Median and the 25th and 75th percentiles (linear interpolation)."""
    q25, median, q75 = np.percentile(np.asarray(x, dtype=float), [25, 50, 75], axis=axis)
    return median, q25, q75


def mean_std(x, axis: int = 0, ddof: int = 1):
    """Mean and standard deviation (sample standard deviation by default)."""
    x = np.asarray(x, dtype=float)
    return x.mean(axis=axis), x.std(axis=axis, ddof=ddof)


def _check_bootstrap(n_resamples, confidence):
    check_int("n_resamples", n_resamples, low=100)
    check_float("confidence", confidence, low=0.0, high=1.0)


def bootstrap_ci(x, statistic: Statistic = np.mean, *, n_resamples: int = 10_000,
                 confidence: float = 0.95, rng: np.random.Generator):
    """``statistic`` of ``x`` over its seeds and its percentile bootstrap CI.

    Returns ``(estimate, low, high)``. ``statistic(sample, axis=-1)`` must
    reduce the last axis.
    """
    _check_bootstrap(n_resamples, confidence)
    x = np.asarray(x, dtype=float)
    result = _scipy_stats.bootstrap((x,), statistic, n_resamples=n_resamples,
                                    confidence_level=confidence, method="percentile",
                                    vectorized=True, axis=0, rng=rng)
    ci = result.confidence_interval
    return float(statistic(x, axis=-1)), float(ci.low), float(ci.high)


def bootstrap_diff_ci(a, b, statistic: Statistic = np.mean, *, n_resamples: int = 10_000,
                      confidence: float = 0.95, rng: np.random.Generator):
    """``statistic(a) - statistic(b)`` for two independent groups of seeds and
    its percentile bootstrap CI (each group resampled separately).

    Returns ``(estimate, low, high)``.
    """
    return bootstrap_contrast_ci((a, b), (1, -1), statistic, n_resamples=n_resamples,
                                 confidence=confidence, rng=rng)


def area_under_curve(curves, steps):
    """Per-seed area under each curve (trapezoidal rule) divided by the span of
    ``steps``: the mean height of the curve over the run."""
    steps = np.asarray(steps, dtype=float)
    return np.trapezoid(np.asarray(curves, dtype=float), steps, axis=-1) / (steps[-1] - steps[0])


def bootstrap_contrast_ci(groups, weights, statistic: Statistic = np.mean, *,
                          n_resamples: int = 10_000, confidence: float = 0.95,
                          rng: np.random.Generator):
    """Σ_g weights[g] · statistic(groups[g]) over independent groups of seeds (e.g.
    a difference of differences with weights (1, −1, −1, 1)) and its percentile
    bootstrap CI, each group resampled separately. Returns ``(estimate, low, high)``."""
    _check_bootstrap(n_resamples, confidence)
    if len(groups) != len(weights):
        raise ValueError(f"{len(groups)} groups but {len(weights)} weights")
    groups = tuple(np.asarray(g, dtype=float) for g in groups)

    def contrast(*samples, axis=-1):
        return sum(w * statistic(x, axis=axis) for w, x in zip(weights, samples))

    result = _scipy_stats.bootstrap(groups, contrast, n_resamples=n_resamples,
                                    confidence_level=confidence, method="percentile",
                                    vectorized=True, paired=False, axis=0, rng=rng)
    ci = result.confidence_interval
    return float(contrast(*groups)), float(ci.low), float(ci.high)
