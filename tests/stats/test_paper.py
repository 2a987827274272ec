"""The paper's statistics on hand-checkable numbers, and Figure 6 from the paper's own values."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from picker.stats import paper


def test_figure6_reproduced_to_the_printed_percent() -> None:
    rewards = list(paper.PAPER_SIMILAR_REWARDS.values())
    assert paper.thresholds(rewards) == pytest.approx((963.0, 980.6666667, 996.0))
    exact = 0
    for term, (mean, std, printed) in paper.PAPER_FIGURE6.items():
        row = paper.figure6_row(mean, std, rewards)
        for which, pct in zip(("min", "avg", "max"), printed):
            ours = 100 * row[f"conf_{which}"]
            exact += round(ours) == pct
            # the paper printed mean and std to 0.1: the printed percent must be reachable within that rounding
            box = [100 * paper.normal_confidence(row[f"threshold_{which}"], m, s)
                   for m, s in itertools.product((mean - 0.05, mean + 0.05), (std - 0.05, std + 0.05))]
            assert min(box) - 0.5 <= pct <= max(box) + 0.5, (term, which, ours, pct)
    assert exact == 17  # all but term 3 / min: 64.50% from the rounded 1024.3, printed 64%


def test_normal_confidence_hand_values() -> None:
    assert paper.normal_confidence(10.0, 10.0, 2.0) == pytest.approx(0.5)
    assert paper.normal_confidence(8.0, 10.0, 2.0) == pytest.approx(0.8413447, abs=1e-6)  # 1 - Phi(-1)
    assert paper.normal_confidence(5.0, 10.0, 0.0) == 1.0
    with pytest.raises(ValueError, match="std"):
        paper.normal_confidence(1.0, 0.0, -1.0)


def test_moving_average_hand_values_and_edges() -> None:
    assert paper.moving_average([1, 2, 3, 4, 5, 6], 3).tolist() == [1.0, 1.5, 2.0, 3.0, 4.0, 5.0]
    assert paper.moving_average([4.0], 5).tolist() == [4.0]
    assert paper.moving_average([2, 4, 6, 8, 10, 12], 5)[-1] == pytest.approx(8.0)  # (4+6+8+10+12)/5
    with pytest.raises(ValueError, match="window"):
        paper.moving_average([1, 2], 0)


def test_selection_ratios() -> None:
    assert paper.selection_ratios({"a": 1, "b": 3}) == {"a": 0.25, "b": 0.75}
    shares = paper.selection_ratios(paper.PAPER_FIGURE4_COUNTS[6])
    assert round(shares["ppo"], 2) == 0.96
    with pytest.raises(ValueError, match="sum to 0"):
        paper.selection_ratios({"a": 0, "b": 0})
    with pytest.raises(ValueError, match="'b'"):
        paper.selection_ratios({"a": 1, "b": -1})


def test_t_interval_and_prob_mean_exceeds() -> None:
    lo, hi = paper.t_interval([1.0, 3.0])  # mean 2, s = sqrt(2), se 1, t_{0.975,1} = 12.706
    assert (lo, hi) == pytest.approx((2 - 12.7062, 2 + 12.7062), abs=1e-3)
    assert all(np.isnan(paper.t_interval([5.0])))
    assert paper.prob_mean_exceeds([1.0, 3.0], 2.0) == pytest.approx(0.5)
    assert paper.prob_mean_exceeds([1.0, 3.0], 1.0) == pytest.approx(0.75)  # F_t1(1) = 1/2 + atan(1)/pi
    assert np.isnan(paper.prob_mean_exceeds([1.0], 0.0))


def test_bootstrap_mean_interval_is_reproducible_and_leaves_global_rng() -> None:
    state = np.random.get_state()[1].copy()
    a = paper.bootstrap_mean_interval([1.0, 2.0, 5.0], seed=3)
    assert a == paper.bootstrap_mean_interval([1.0, 2.0, 5.0], seed=3)
    assert 1.0 <= a[0] <= a[1] <= 5.0
    assert paper.bootstrap_mean_interval([4.0]) == (4.0, 4.0)
    assert (np.random.get_state()[1] == state).all()


finite = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(mean=finite, std=st.floats(0.1, 1e3), t1=finite, t2=finite)
def test_confidence_decreases_with_threshold(mean: float, std: float, t1: float, t2: float) -> None:
    lo, hi = sorted((t1, t2))
    assert paper.normal_confidence(lo, mean, std) >= paper.normal_confidence(hi, mean, std)


@settings(max_examples=50, deadline=None)
@given(values=st.lists(finite, min_size=1, max_size=30), window=st.integers(1, 8))
def test_moving_average_stays_within_range(values: list[float], window: int) -> None:
    out = paper.moving_average(values, window)
    assert out.shape == (len(values),)
    assert np.all(out >= min(values) - 1e-9) and np.all(out <= max(values) + 1e-9)
