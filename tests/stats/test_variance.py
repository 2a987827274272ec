"""The variance split (picker/stats/variance.py): a hand-computed fixture, recovery of a known split on simulated
two-level data (unequal seeds a set), the ICC interval's coverage on normal data, and the degenerate designs. Its
coverage on the other shapes, at every size it meets: tests/stats/test_variance_coverage.py."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from picker import layout
from picker.stats.variance import (allocation, effective_n, icc_interval, mean_squares, optimal_seeds_per_set,
                                   variance_split, variance_split_table)


def test_a_hand_computed_unbalanced_split() -> None:
    # set A: 1, 3 (mean 2); set B: 4, 6, 8 (mean 6); N = 5, grand mean 22/5
    # SSB = 2 (2 - 4.4)^2 + 3 (6 - 4.4)^2 = 19.2 on 1 df; SSW = 2 + 8 = 10 on 3 df, MSW = 10/3
    # n0 = (5 - (4 + 9) / 5) / 1 = 12/5; between = (96/5 - 10/3) / (12/5) = 119/18; icc = 119 / (119 + 60)
    split = variance_split([[1, 3], [4, 6, 8]])
    assert split.msb == pytest.approx(19.2) and split.msw == pytest.approx(10 / 3)
    assert split.n0 == pytest.approx(12 / 5)
    assert split.between == pytest.approx(119 / 18) and split.within == pytest.approx(10 / 3)
    assert split.icc == pytest.approx(119 / 179)
    assert not split.truncated and split.note == ""
    assert (split.n_sets, split.n_runs) == (2, 5)


def test_a_negative_between_estimate_is_truncated_and_said() -> None:
    # equal set means: MSB = 0, MSW = (25 + 25 + 1 + 1) / 2 = 26, n0 = 2: raw between = -13
    split = variance_split([[0, 10], [4, 6]])
    assert split.between_raw == pytest.approx(-13) and split.between == 0.0 and split.truncated
    assert split.icc == 0.0 and "truncated at 0" in split.note


def test_effective_n_is_n_when_balanced_and_below_the_mean_when_not() -> None:
    assert effective_n([4, 4, 4]) == pytest.approx(4)
    assert effective_n([1, 2, 8, 9]) == pytest.approx((20 - 150 / 20) / 3)
    assert math.isnan(effective_n([5]))


def _simulate(rng: np.random.Generator, sizes: list[int], between: float, within: float) -> list[np.ndarray]:
    effects = rng.normal(0.0, math.sqrt(between), len(sizes))
    return [10.0 + a + rng.normal(0.0, math.sqrt(within), n) for a, n in zip(effects, sizes)]


def test_the_estimates_recover_a_known_split_on_average_with_unequal_sets() -> None:
    # 4 member sets of 1, 2, 8 and 9 picker seeds, sigma2_between 4, sigma2_within 1: the raw (untruncated) moment
    # estimates are unbiased, so their mean over R datasets is within 4 standard errors of the truth (the standard
    # error from the simulation's own spread; a correct estimator fails this about once in 16000 seeds)
    rng = np.random.default_rng(46)
    sizes, reps = [1, 2, 8, 9], 4000
    raw = np.array([(s.between_raw, s.within) for s in
                    (variance_split(_simulate(rng, sizes, 4.0, 1.0)) for _ in range(reps))])
    se = raw.std(axis=0, ddof=1) / math.sqrt(reps)
    assert abs(raw[:, 0].mean() - 4.0) < 4 * se[0]
    assert abs(raw[:, 1].mean() - 1.0) < 4 * se[1]
    # the balanced formula (dividing by the mean seeds a set, 5, not n0 = 4.17) is biased by a factor 4.17/5: the
    # same tolerance catches it, so the test above can fail
    naive = raw[:, 0] * effective_n(sizes) / np.mean(sizes)
    assert abs(naive.mean() - 4.0) > 4 * se[0]


def test_no_between_variance_gives_a_uniform_f_p_value_and_truncations() -> None:
    # sigma2_between = 0: the F test's p is uniform (exact for normal data, unequal sets too), so P(p <= 0.1) = 0.1
    # within 4 binomial standard errors over R datasets; about half the raw estimates are negative and truncated
    rng = np.random.default_rng(7)
    reps = 3000
    splits = [variance_split(_simulate(rng, [2, 3, 5], 0.0, 1.0)) for _ in range(reps)]
    rejected = np.mean([s.f_p_value <= 0.1 for s in splits])
    assert abs(rejected - 0.1) < 4 * math.sqrt(0.1 * 0.9 / reps)
    assert 0.3 < np.mean([s.truncated for s in splits]) < 0.8
    assert all(s.between >= 0 for s in splits)


def test_the_icc_interval_covers_as_promised_for_balanced_sets() -> None:
    # 5 sets x 4 seeds, true icc = 2 / (2 + 1): the 90% interval covers in 90% of datasets, within 4 binomial
    # standard errors over R datasets
    rng = np.random.default_rng(11)
    reps, truth = 2000, 2 / 3
    covered = []
    for _ in range(reps):
        low, high = icc_interval(variance_split(_simulate(rng, [4] * 5, 2.0, 1.0)), 0.9)
        covered.append(low <= truth <= high)
    assert abs(np.mean(covered) - 0.9) < 4 * math.sqrt(0.9 * 0.1 / reps)


def test_one_member_set_has_no_between_variance() -> None:
    split = variance_split([[1.0, 2.0, 4.0]])
    assert math.isnan(split.msb) and math.isnan(split.between) and math.isnan(split.icc)
    assert split.within == pytest.approx(7 / 3)
    assert "one member set" in split.note
    assert all(math.isnan(x) for x in icc_interval(split, 0.95))


def test_one_seed_a_set_confounds_the_levels() -> None:
    split = variance_split([[1.0], [2.0], [6.0]])
    assert split.msb == pytest.approx(7.0) and math.isnan(split.msw)
    assert math.isnan(split.between) and math.isnan(split.within) and math.isnan(split.icc)
    assert "one picker seed in every set" in split.note
    assert "not estimable" in allocation(split, 1, 10.0)[1]


def test_all_ties_have_nothing_to_split() -> None:
    split = variance_split([[3.0, 3.0], [3.0, 3.0, 3.0]])
    assert split.between == 0.0 and split.within == 0.0 and math.isnan(split.icc)
    assert math.isnan(split.f_p_value) and "every return equal" in split.note
    assert mean_squares([[3.0, 3.0], [3.0]]) == (0.0, 0.0)


def test_bad_input_names_the_set() -> None:
    with pytest.raises(ValueError, match="member set 1 has no runs"):
        variance_split([[1.0], []])
    with pytest.raises(ValueError, match="non-finite"):
        variance_split([[1.0, math.nan]])
    with pytest.raises(ValueError, match="no member sets"):
        variance_split([])
    with pytest.raises(ValueError, match="set_cost"):
        optimal_seeds_per_set(1.0, 1.0, -1.0)


def test_the_advice_follows_cochrans_optimum() -> None:
    # n_opt = sqrt(set_cost * within / between): 9 picker runs a set, within 4, between 1 -> 6 seeds a set
    assert optimal_seeds_per_set(1.0, 4.0, 9.0) == pytest.approx(6.0)
    assert optimal_seeds_per_set(0.0, 4.0, 9.0) == math.inf
    assert optimal_seeds_per_set(1.0, 0.0, 9.0) == 0.0
    split = variance_split([[1, 3], [4, 6, 8]])  # between 119/18, within 10/3
    n_opt, advice = allocation(split, 2.5, 100.0)
    assert n_opt == pytest.approx(math.sqrt(100 * (10 / 3) / (119 / 18)))
    assert advice.startswith("more picker seeds")
    assert allocation(split, 20, 1.0)[1].startswith("more member sets")
    tied_sets = variance_split([[1.0, 3.0], [3.0, 1.0]])  # equal set means: between truncated to 0
    assert allocation(tied_sets, 2, 5.0)[1].startswith("more picker seeds: no between-set variance")
    tied_seeds = variance_split([[1.0, 1.0], [3.0, 3.0]])  # no spread within a set
    assert allocation(tied_seeds, 2, 5.0) == (0.0, "more member sets: no within-set variance estimated (0), so "
                                                  "picker seeds of a set agree")


def test_the_table_has_one_row_a_family_variant_and_term() -> None:
    rows = [{"env": "E", "family": "similar", "member_set": s, "variant": "paper", "term": k, "seed": d,
             "score": v + (10 * k)}
            for k in (1, 6) for s, values in ((0, [1, 3]), (1, [4, 6, 8])) for d, v in enumerate(values)]
    table = variance_split_table(pd.DataFrame(rows), set_costs={("E", "similar"): 5.0}, confidence=0.9)
    assert list(table.columns) == list(layout.TABLES["variance_split"].columns)
    assert list(table.term) == [1, 6] and table.set_cost.tolist() == [5.0, 5.0]
    assert table.between.tolist() == pytest.approx([119 / 18] * 2)
    assert table.seeds_per_set.tolist() == [2.5, 2.5]
    assert table.icc_low.le(table.icc).all() and table.icc.le(table.icc_high).all()
    unknown = variance_split_table(pd.DataFrame(rows), set_costs={}, confidence=0.9)
    assert unknown.advice.str.startswith("not estimable: no cost of a member set").all()
    assert variance_split_table(pd.DataFrame(rows).iloc[:0], set_costs={}, confidence=0.9).empty
