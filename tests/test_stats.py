import numpy as np
import pytest

from devrl import stats


def test_median_iqr_by_hand():
    median, q25, q75 = stats.median_iqr([[1.0, 10], [2, 20], [3, 30], [4, 40], [5, 50]])
    np.testing.assert_allclose(median, [3, 30])
    np.testing.assert_allclose(q25, [2, 20])
    np.testing.assert_allclose(q75, [4, 40])


def test_median_iqr_interpolates():
    median, q25, q75 = stats.median_iqr([0.0, 1, 2, 3])  # positions 0.75, 1.5, 2.25
    assert (median, q25, q75) == (1.5, 0.75, 2.25)


def test_mean_std_by_hand():
    mean, std = stats.mean_std([2.0, 4, 4, 4, 5, 5, 7, 9], ddof=0)
    assert (mean, std) == (5.0, 2.0)
    _, sample_std = stats.mean_std([1.0, 3])
    assert sample_std == pytest.approx(np.sqrt(2))


def test_bootstrap_of_constant_is_degenerate():
    est, low, high = stats.bootstrap_ci([2.0, 2, 2, 2], rng=np.random.default_rng(0))
    assert (est, low, high) == (2.0, 2.0, 2.0)


def test_bootstrap_two_points_by_hand():
    # Resampled means of [0, 1] are 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4:
    # the central 40% interval is [0.5, 0.5], the central 95% one is [0, 1].
    rng = np.random.default_rng(0)
    est, low, high = stats.bootstrap_ci([0.0, 1.0], confidence=0.4, rng=rng)
    assert (est, low, high) == (0.5, 0.5, 0.5)
    _, low, high = stats.bootstrap_ci([0.0, 1.0], confidence=0.95, rng=rng)
    assert (low, high) == (0.0, 1.0)


def test_bootstrap_diff_by_hand():
    # b is constant, so the difference's resamples are a's resampled means minus 3.
    rng = np.random.default_rng(1)
    est, low, high = stats.bootstrap_diff_ci([0.0, 1.0], [3.0, 3.0, 3.0], confidence=0.4,
                                             rng=rng)
    assert (est, low, high) == (-2.5, -2.5, -2.5)


def test_bootstrap_ci_covers_mean_of_normal_sample():
    x = np.random.default_rng(2).normal(10.0, 1.0, size=200)
    est, low, high = stats.bootstrap_ci(x, rng=np.random.default_rng(3))
    assert low < est < high and low < 10.0 < high and high - low < 0.5


def test_bootstrap_median_statistic():
    est, low, high = stats.bootstrap_ci([1.0, 2, 3, 4, 100], statistic=np.median,
                                        rng=np.random.default_rng(0))
    assert est == 3.0 and low >= 1.0 and high <= 100.0


def test_area_under_curve_is_mean_height():
    curves = np.array([[0.0, 1, 1], [1, 1, 1]])
    np.testing.assert_allclose(stats.area_under_curve(curves, [0, 1, 2]), [0.75, 1.0])


def test_bootstrap_parameters_validated():
    with pytest.raises(ValueError, match="confidence"):
        stats.bootstrap_ci([1.0, 2.0], confidence=1.5, rng=np.random.default_rng(0))


def test_contrast_of_constant_groups_is_exact():
    est, low, high = stats.bootstrap_contrast_ci(([1.0, 1.0], [2.0, 2.0], [5.0, 5.0], [3.0, 3.0]),
                                                 (1, -1, -1, 1), rng=np.random.default_rng(0))
    assert (est, low, high) == (-3.0, -3.0, -3.0)
    with pytest.raises(ValueError, match="2 groups but 1 weights"):
        stats.bootstrap_contrast_ci(([1.0], [2.0]), (1,), rng=np.random.default_rng(0))
