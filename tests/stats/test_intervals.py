"""The interval methods on cases a reader can check on paper (coverage lives in test_coverage.py).

Betting interval, all n values equal to 1, 95%: the bets lambda_t = sqrt(2 log 40 / (n sigma2_{t-1})) all exceed
c/m = 0.75/m at the lower end, so K+_n(m) = (1 + 0.75 (1 - m) / m)^n and the lower end solves
0.5 K+_n(m) = 20: m = 0.75 / (40^(1/n) - 0.25). n = 4: 0.75 / (2.5149 - 0.25) = 0.3311; n = 10: 0.6270.
(Check of the premise at n = 4: lambda_1 = sqrt(7.378 / (4 x 0.25)) = 2.716 >= 0.75 / 0.3311 = 2.265.)
"""

from __future__ import annotations

import numpy as np
import pytest

from picker.stats.intervals import (BETTING, CLOPPER_PEARSON, T, betting_ci, betting_cs, betting_n_needed,
                                    clopper_pearson, t_interval, t_level, welch_interval)


@pytest.mark.parametrize("n", [4, 6, 10])
def test_betting_ci_of_perfect_runs_by_hand(n: int) -> None:
    low, high = betting_ci(np.ones(n))
    assert low == pytest.approx(0.75 / (40 ** (1 / n) - 0.25), abs=2e-5) and high == 1.0
    # the mirror image: all zeros
    low0, high0 = betting_ci(np.zeros(n))
    assert (low0, high0) == pytest.approx((0.0, 1 - low), abs=2e-5)


def test_betting_ci_with_one_or_two_runs_is_the_whole_range() -> None:
    # n = 1: lambda_1 = sqrt(2 log 40 / 0.25) = 5.43, so K+ <= 1 + 5.43 < 40 for every m: nothing is rejected
    assert betting_ci([1.0]) == (0.0, 1.0)
    assert betting_ci([0.3, 0.7]) == (0.0, 1.0)


def test_betting_ci_follows_the_declared_bounds() -> None:
    x = np.array([0.2, 0.9, 0.95, 0.6, 0.99, 0.85])
    low, high = betting_ci(x)
    assert low < x.mean() < high
    assert betting_ci(10 * x - 5, bounds=(-5.0, 5.0)) == pytest.approx((10 * low - 5, 10 * high - 5))
    with pytest.raises(ValueError, match=r"outside the declared bounds \[0, 1\]"):
        betting_ci([0.5, 1.2])


def test_betting_cs_shrinks_and_contains_the_fixed_n_floor() -> None:
    cs = betting_cs(np.ones(30))
    assert np.all(np.diff(cs[:, 0]) >= 0) and np.all(cs[:, 1] == 1.0)  # running intersection: never widens
    # valid uniformly over n, so at each n it is at least as wide as the interval tuned for that n alone
    assert cs[9, 0] <= betting_ci(np.ones(10))[0] + 1e-9


def test_betting_n_needed_for_perfect_runs() -> None:
    # 0.75 / (40^(1/n) - 0.25) > 0.9 first at n = 47 by the formula above; the floor of any method is 36
    assert betting_n_needed(np.ones(4), (0, 1), lambda lo, hi: lo > 0.9, 100) == 47
    assert betting_n_needed(np.ones(4), (0, 1), lambda lo, hi: lo > 0.9, 40) is None
    # the floor: a lower bound of all-perfect runs is at most (alpha/2)^(1/n), above 0.9 first at n = 36
    assert min(n for n in range(1, 100) if 0.025 ** (1 / n) > 0.9) == 36


def test_clopper_pearson_by_hand() -> None:
    # all n successes: low = (alpha/2)^(1/n); 6 of 6 -> 0.025^(1/6) = 0.5407, above 0.5 (p = 0.5^6 = 0.016)
    assert clopper_pearson(6, 6)[0] == pytest.approx(0.025 ** (1 / 6))
    assert clopper_pearson(5, 5)[0] == pytest.approx(0.025 ** (1 / 5)) and 0.025 ** (1 / 5) < 0.5
    assert clopper_pearson(0, 4) == pytest.approx((0.0, 1 - 0.025 ** (1 / 4)))
    with pytest.raises(ValueError, match="k=5 successes out of n=4"):
        clopper_pearson(5, 4)


def test_calibrated_t_and_welch_by_hand() -> None:
    # values 1, 2, 4, 7: mean 3.5, s = 2.6458, s / 2 = 1.3229; t_{0.985, 3} = 3.8960 (the 97% quantile a 95%
    # interval uses): half = 5.154
    assert t_level(0.95) == pytest.approx(0.97)
    assert t_interval([1.0, 2.0, 4.0, 7.0]) == pytest.approx((3.5 - 5.154, 3.5 + 5.154), abs=1e-3)
    # means 10 and 7, s = 2.3094 each, n = 4 each: se = sqrt(2 x 5.3333 / 4) = 1.6330, df = 6,
    # t_{0.985, 6} = 2.8289: half = 4.6196
    assert welch_interval([8.0, 8.0, 12.0, 12.0], [5.0, 5.0, 9.0, 9.0]) == pytest.approx((3 - 4.6196, 3 + 4.6196),
                                                                                        abs=1e-3)


def test_every_method_says_what_it_assumes_and_from_which_n() -> None:
    from picker.stats.intervals import NO_MEAN, SIGN, SIGN_SEQ

    assert BETTING.valid_from == CLOPPER_PEARSON.valid_from == SIGN.valid_from == SIGN_SEQ.valid_from == 1
    assert "close to normal" in T.assumes and "no shape assumed" in BETTING.assumes
    assert "no shape is assumed" in SIGN.assumes and "fixed in advance" in SIGN_SEQ.assumes
    # t and the mean of returns decide nothing at any n: they fail the coverage suite on minority collapses
    assert not T.valid_at(4) and not T.valid_at(10) and not T.valid_at(1000) and not NO_MEAN.valid_at(1000)
