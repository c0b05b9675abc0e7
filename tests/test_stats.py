import numpy as np
import pytest

from devrl.verdicts import stats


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


def test_area_under_curve_is_mean_height():
    curves = np.array([[0.0, 1, 1], [1, 1, 1]])
    np.testing.assert_allclose(stats.area_under_curve(curves, [0, 1, 2]), [0.75, 1.0])


def test_interval_parameters_validated():
    with pytest.raises(ValueError, match="confidence"):
        stats.t_interval([1.0, 2.0], confidence=1.5)
    with pytest.raises(ValueError, match="successes"):
        stats.binomial_interval(11, 10)
