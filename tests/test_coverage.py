"""Coverage of the intervals behind the verdicts, simulated at the book's sample
sizes (4, 10, 30): every (interval, kind) that ``devrl.verdicts.stats.CALIBRATED``
allows keeps its nominal 95% within ±3 points from its smallest allowed n on;
the percentile bootstrap used before does not at 4 and 10 seeds, and neither
does the t interval on 0/1 outcomes at n = 4 or on skewed data."""

import numpy as np
import pytest
from scipy import stats as scipy_stats

from devrl.verdicts import stats

#: Not in `make unit`: it simulates the intervals' coverage over thousands of samples.
pytestmark = pytest.mark.slow

REPS = 2000  # coverage's standard error ≈ 0.005: the ±0.03 band is 6 of them
BAND = (0.92, 0.98)


#: The distributions each kind of value is simulated as (:data:`devrl.verdicts.stats.CALIBRATED`):
#: an interval is allowed for a kind only where it covers on every one of them.
DISTRIBUTIONS = {"continuous": ("normal",), "rate": ("rate",), "binary": ("binary",),
                 "skewed": ("lognormal",), "tied": ("zero_inflated", "mass_at_1"),
                 "near_bound": ("beta_near_0",), "censored": ("exponential",)}


def _draw(dist, rng, n, shift=0.0, scale=1.0):
    """n values of the distribution ``dist`` and their true mean."""
    if dist == "normal":
        return rng.normal(shift, scale, n), shift
    if dist == "rate":
        p = 0.2 + 0.1 * shift
        return rng.binomial(10, p, n) / 10, p
    if dist == "binary":
        p = 0.3 + 0.1 * shift
        return (rng.random(n) < p).astype(float), p
    if dist == "lognormal":
        return rng.lognormal(shift, 1.0, n), np.exp(shift + 0.5)
    if dist == "zero_inflated":  # 0 in 75% of seeds (an object never learnt), else gamma
        return rng.gamma(2.0, 1.0 + shift, n) * (rng.random(n) < 0.25), 0.25 * 2.0 * (1.0 + shift)
    if dist == "mass_at_1":  # a share that reaches 1 in 60% of runs, else Beta(5, 2)
        top = 0.6 - 0.1 * shift
        return np.where(rng.random(n) < top, 1.0, rng.beta(5, 2, n)), top + (1 - top) * 5 / 7
    if dist == "beta_near_0":  # mean 0.077, sd 0.09: closer to 0 than one sd
        a = 0.5 + 0.2 * shift
        return rng.beta(a, 6, n), a / (a + 6)
    raise ValueError(dist)


def _median(dist):
    """The true median of ``_draw(dist, ...)`` at shift 0."""
    if dist == "beta_near_0":
        return scipy_stats.beta.median(0.5, 6)
    return {"normal": 0.0, "rate": 0.2, "lognormal": 1.0, "zero_inflated": 0.0,
            "mass_at_1": 1.0}[dist]


def _zero_inflated(rng, n, rate):
    """Counts that are mostly 0 (objects mastered early, say): Poisson in 30% of seeds."""
    return rng.poisson(rate, n) * (rng.random(n) < 0.3)


#: P(a > b | a ≠ b) for the zero-inflated counts above, from a million draws.
_SIGN_TRUTH = (lambda a, b: (a > b).sum() / (a != b).sum())(
    _zero_inflated(np.random.default_rng(99), 1_000_000, 1.0),
    _zero_inflated(np.random.default_rng(98), 1_000_000, 0.5))


def _intervals(interval, dist, n, confidence=0.95, seed=0):
    """REPS intervals of ``interval`` at ``confidence`` on simulated values of
    ``dist``, each with the truth it estimates: (low, high, truth)."""
    rng = np.random.default_rng(seed)
    for _ in range(REPS):
        if interval == "t":
            x, truth = _draw(dist, rng, n)
            _, low, high = stats.t_interval(x, confidence)
        elif interval == "paired_t":
            common = rng.normal(0, 1, n)  # the seed's own luck, shared by both settings
            a, ta = _draw(dist, rng, n, shift=1.0)
            b, tb = _draw(dist, rng, n)
            if dist == "normal":
                a, b = a + common, b + common
            elif dist == "binary":  # the seed's luck moves both outcomes together
                a = np.maximum(a, b * (rng.random(n) < 0.5))
                ta = ta + (1 - ta) * tb * 0.5
            _, low, high = stats.paired_t_interval(a, b, confidence)
            truth = ta - tb
        elif interval == "median" and dist == "exponential":
            # times to an event, exponential of mean 600, censored at 2000
            x = np.minimum(rng.exponential(600, n), 2000.0)
            _, low, high = stats.median_interval_censored(x, 2000.0, confidence)
            truth = 600 * np.log(2)
        elif interval == "median":
            x, _ = _draw(dist, rng, n)
            _, low, high = stats.median_interval(x, confidence)
            truth = _median(dist)
        elif interval == "binomial":
            x, truth = _draw(dist, rng, n)
            _, low, high = stats.binomial_interval(int(x.sum()), n, confidence)
        elif interval == "welch":
            a, ta = _draw(dist, rng, n, shift=1.0, scale=3.0)
            b, tb = _draw(dist, rng, n)
            _, low, high = stats.welch_interval(a, b, confidence)
            truth = ta - tb
        elif interval == "paired_sd_ratio" and dist == "beta_near_0":
            a, b = rng.beta(0.5, 6, n), rng.beta(0.5, 3, n)
            _, low, high = stats.paired_sd_ratio_interval(a, b, confidence)
            truth = scipy_stats.beta.std(0.5, 6) / scipy_stats.beta.std(0.5, 3)
        elif interval == "paired_sd_ratio" and dist == "rate":
            # success rates of 10 trials at p = 0.5 and 0.1: sds √(0.025) and √(0.009)
            a, b = rng.binomial(10, 0.5, n) / 10, rng.binomial(10, 0.1, n) / 10
            _, low, high = stats.paired_sd_ratio_interval(a, b, confidence)
            truth = np.sqrt(0.25 / 0.09)
        elif interval == "paired_sd_ratio":
            common = rng.normal(0, 1, n)
            a, b = 2.0 * (common + rng.normal(0, 1, n)), common + rng.normal(0, 1, n)
            _, low, high = stats.paired_sd_ratio_interval(a, b, confidence)
            truth = 2.0
        elif interval == "first_event":
            # paired times to an event, exponential with means 600 and 1200, censored
            # at 2000: a's event comes first with probability (1/600) / (1/600 + 1/1200)
            a, b = rng.exponential(600, n), rng.exponential(1200, n)
            (_, low, high), _, _ = stats.paired_first_event(np.minimum(a, 2000),
                                                            np.minimum(b, 2000), 2000,
                                                            confidence)
            truth = 2 / 3
        elif interval == "sign":
            a, b = _zero_inflated(rng, n, 1.0), _zero_inflated(rng, n, 0.5)
            (_, low, high), _ = stats.paired_sign_interval(a, b, confidence)
            truth = _SIGN_TRUTH
        elif interval == "sd_ratio":
            a, b = rng.normal(0, 2.0, n), rng.normal(0, 1.0, n)
            _, low, high = stats.sd_ratio_interval(a, b, confidence)
            truth = 2.0
        yield low, high, truth


def _coverage(interval, dist, n):
    return sum(low <= truth <= high for low, high, truth in _intervals(interval, dist, n)) / REPS


CASES = [(interval, dist, n) for (interval, kind), smallest in stats.CALIBRATED.items()
         for dist in DISTRIBUTIONS[kind] for n in stats.SAMPLE_SIZES if n >= smallest]


@pytest.mark.parametrize("interval, dist, n", CASES)
def test_allowed_intervals_cover_95_percent_at_the_books_sample_sizes(interval, dist, n):
    coverage = _coverage(interval, dist, n)
    assert BAND[0] <= coverage  # the exact intervals may cover more than 95%: never less
    assert interval in stats.CONSERVATIVE or coverage <= BAND[1]


#: The most often the two one-sided tests may call a true effect at the edge of
#: the equivalence band equivalent: their 5%, within 3 standard errors at REPS.
TOST_SIZE = 0.05 + 3 * np.sqrt(0.05 * 0.95 / REPS)


TOST_CASES = [(interval, dist, n) for (interval, kind), smallest in stats.TOST_CALIBRATED.items()
              for dist in DISTRIBUTIONS[kind] for n in stats.SAMPLE_SIZES if n >= smallest]


def _called_equivalent(interval, dist, n, side) -> float:
    """How often the two one-sided tests (:func:`devrl.verdicts.claims.tost`) call the truth
    equivalent to a band whose upper (``side`` 1) or lower (-1) edge it lies on.
    The band is 2048 wide, so only that edge can stop them; the intervals are
    shifted by the truth so that the edge is exactly 0."""
    from devrl.verdicts.decision import EQUIVALENT, tost

    return sum(tost(lambda confidence, low=low - truth, high=high - truth: (None, low, high),
                    -side * 1024.0, 1024.0) == EQUIVALENT
               for low, high, truth in _intervals(interval, dist, n, confidence=0.90)) / REPS


@pytest.mark.parametrize("interval, dist, n", TOST_CASES)
def test_two_one_sided_tests_call_an_effect_on_the_bands_edge_equivalent_at_most_5_percent(
        interval, dist, n):
    """TOST declares equivalence within boundary ± δ when the claim's 90% interval
    lies inside: with the truth on either edge of the band, that happens at most
    5% of the time for every interval and kind :data:`devrl.verdicts.stats.TOST_CALIBRATED`
    allows at n = 4, 10, 30 (each side of its 90% interval misses at most 5%)."""
    for side in (1, -1):
        assert _called_equivalent(interval, dist, n, side) <= TOST_SIZE, side


@pytest.mark.parametrize("interval, kind, dist, n", [
    ("t", "rate", "rate", 4), ("t", "binary", "binary", 10), ("t", "binary", "binary", 30),
    ("paired_t", "tied", "zero_inflated", 30)])
def test_two_one_sided_tests_are_not_allowed_where_one_side_of_the_interval_leans(
        interval, kind, dist, n):
    """Intervals whose 95% covers (:data:`devrl.verdicts.stats.CALIBRATED`) but whose 90%
    misses above 8–14% of the time: a TOST on them would call an effect on the
    band's edge equivalent too often, so a claim there gets no TOST verdict."""
    assert _called_equivalent(interval, dist, n, 1) > TOST_SIZE
    assert stats.calibrated(interval, kind, n) and not stats.calibrated(
        interval, kind, n, stats.TOST_CALIBRATED)


def test_two_one_sided_tests_show_a_null_effect_equivalent_when_the_data_allow():
    """The other side of the test: 30 normal paired differences of sd 1 around 0,
    against ±1, are shown equivalent nearly always (the 90% interval's half-width
    ≈ 0.31), and never against ±0.1."""
    from devrl.verdicts.decision import EQUIVALENT, tost

    rng = np.random.default_rng(3)
    draws = [rng.normal(0, 1, 30) for _ in range(200)]
    wide = [tost(lambda c, x=x: stats.t_interval(x, c), 0.0, 1.0) for x in draws]
    narrow = [tost(lambda c, x=x: stats.t_interval(x, c), 0.0, 0.1) for x in draws]
    assert wide.count(EQUIVALENT) >= 195 and EQUIVALENT not in narrow


def test_the_median_interval_refuses_below_6_values_and_is_exact_by_hand():
    assert np.isnan(stats.median_interval([1.0, 2.0, 3.0, 4.0, 5.0])[1])
    # n = 10: P(B ≤ 1) = 11/1024 ≤ 0.025 < P(B ≤ 2): the 2nd and 9th order statistics
    assert stats.median_interval(np.arange(10.0)[::-1]) == (4.5, 1.0, 8.0)
    # Clopper–Pearson for 3 of 10: the Beta(3, 8) 2.5% and Beta(4, 7) 97.5% quantiles
    share, low, high = stats.binomial_interval(3, 10)
    assert share == 0.3 and low == pytest.approx(0.06674, abs=1e-5)
    assert high == pytest.approx(0.65245, abs=1e-5)


@pytest.mark.parametrize("interval, kind, dist, n", [
    ("t", "binary", "binary", 4), ("t", "skewed", "lognormal", 10),
    ("t", "skewed", "lognormal", 30), ("t", "tied", "zero_inflated", 10),
    ("t", "tied", "zero_inflated", 30), ("t", "near_bound", "beta_near_0", 10),
    ("t", "near_bound", "beta_near_0", 30), ("t", "tied", "mass_at_1", 4),
    ("paired_sd_ratio", "near_bound", "beta_near_0", 10),
    ("paired_sd_ratio", "near_bound", "beta_near_0", 30)])
def test_normal_theory_intervals_are_not_allowed_where_they_undercover(interval, kind, dist, n):
    """Where the t or Pitman–Morgan interval covers less than 92%: counts mostly 0,
    shares near a bound (Pitman–Morgan: ≈ 74% at n = 10 and 30), skewed values."""
    assert _coverage(interval, dist, n) < BAND[0]
    assert not stats.calibrated(interval, kind, n)


@pytest.mark.parametrize("n", [4, 10])
def test_the_percentile_bootstrap_undercovers_at_4_and_10_seeds(n):
    rng, covered, reps = np.random.default_rng(1), 0, 1000
    for _ in range(reps):
        ci = scipy_stats.bootstrap((rng.normal(0, 1, n),), np.mean, n_resamples=1000,
                                   method="percentile", rng=rng).confidence_interval
        low, high = ci.low, ci.high
        covered += low <= 0.0 <= high
    assert covered / reps < BAND[0]  # ≈ 0.78 at n = 4, ≈ 0.89 at n = 10


def test_paired_and_unpaired_intervals_disagree_where_seeds_share_their_luck():
    """Two settings on the same 4 seeds: each seed's luck (±10) dwarfs the
    setting's effect (+1, the same on every seed). Paired, the effect is clear;
    treated as independent groups, it drowns in the seeds' spread."""
    luck = np.array([-10.0, -3.0, 4.0, 9.0])
    a, b = luck + 1.0 + np.array([0.1, -0.1, 0.05, -0.05]), luck
    _, low, high = stats.paired_t_interval(a, b)
    assert 0 < low < 1 < high < 2
    _, low, high = stats.welch_interval(a, b)
    assert low < 0 < high


def test_t_interval_by_hand():
    # [1, 2, 2, 3]: mean 2, sd sqrt(2/3); half-width t(0.975, 3) · sd / sqrt(4)
    mean, low, high = stats.t_interval([1.0, 2.0, 2.0, 3.0])
    half = 3.182446 * np.sqrt(2 / 3) / 2
    assert mean == 2.0 and low == pytest.approx(2 - half, rel=1e-6) and high == pytest.approx(2 + half)


def test_sd_ratio_interval_by_hand():
    # sd 2 over sd 1, 4 and 4 values: ratio 2 / sqrt(F(0.975; 3, 3)) .. 2 / sqrt(F(0.025; 3, 3))
    ratio, low, high = stats.sd_ratio_interval([-2.0, -2.0, 2.0, 2.0], [-1.0, -1.0, 1.0, 1.0])
    assert ratio == 2.0
    assert low == pytest.approx(2 / np.sqrt(15.439), rel=1e-4)
    assert high == pytest.approx(2 * np.sqrt(15.439), rel=1e-4)
