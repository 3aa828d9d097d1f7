"""Clopper-Pearson intervals against their closed forms and the binomial tails they invert."""

import math

import pytest

from sparsetrav.core.evaluate.binomial import clopper_pearson


def _at_least(k: int, n: int, p: float) -> float:
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k, n + 1))


def _at_most(k: int, n: int, p: float) -> float:
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k + 1))


@pytest.mark.parametrize("n", [1, 4, 128])
def test_no_success_and_all_successes_have_closed_forms(n):
    lo, hi = clopper_pearson(0, n)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-9)
    lo, hi = clopper_pearson(n, n)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** (1 / n), rel=1e-9)


def test_zero_of_128_is_below_three_percent():
    assert clopper_pearson(0, 128)[1] == pytest.approx(0.02841, abs=1e-5)


@pytest.mark.parametrize("k,n", [(1, 128), (17, 128), (64, 128), (127, 128), (3, 10)])
def test_bounds_invert_the_binomial_tails(k, n):
    lo, hi = clopper_pearson(k, n)
    assert 0.0 < lo < k / n < hi < 1.0
    assert _at_least(k, n, lo) == pytest.approx(0.025, rel=1e-6)
    assert _at_most(k, n, hi) == pytest.approx(0.025, rel=1e-6)


def test_a_wider_confidence_gives_a_wider_interval():
    lo95, hi95 = clopper_pearson(17, 128)
    lo99, hi99 = clopper_pearson(17, 128, confidence=0.99)
    assert lo99 < lo95 and hi99 > hi95


@pytest.mark.parametrize("k,n", [(5, 4), (-1, 4), (0, 0)])
def test_impossible_counts_are_refused(k, n):
    with pytest.raises(ValueError, match="successes <= trials"):
        clopper_pearson(k, n)
