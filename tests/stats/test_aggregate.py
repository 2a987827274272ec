"""rliable wrappers: hand-checkable values, reproducibility, the caller's np.random untouched."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from picker.stats import aggregate as agg
from picker.stats import significance as sig


def test_metrics_hand_values() -> None:
    """Four metrics, four different values: swapping any two of them fails."""
    # 4 runs (rows) x 3 tasks (columns). rliable's median and mean are over the per-task means,
    # IQM and optimality gap over all 12 scores.
    scores = np.array([[0.0, 0.2, 0.6],
                       [0.0, 0.2, 0.6],
                       [0.0, 0.2, 0.6],
                       [0.4, 0.2, 1.8]])
    # per-task means: 0.4/4 = 0.1, 0.8/4 = 0.2, (0.6*3 + 1.8)/4 = 3.6/4 = 0.9
    # mean   = (0.1 + 0.2 + 0.9) / 3 = 1.2 / 3 = 0.4
    # median = middle of 0.1, 0.2, 0.9 = 0.2
    # IQM: sorted 0 0 0 | 0.2 0.2 0.2 0.2 0.4 0.6 | 0.6 0.6 1.8, drop 3 (25%) at each end:
    #        (0.2 * 4 + 0.4 + 0.6) / 6 = 1.8 / 6 = 0.3
    # optimality gap (gamma 1): 1 - mean(min(score, 1)) = 1 - (4.8 - 0.8) / 12 = 1 - 4 / 12 = 2/3
    #   (1.8 clipped to 1; without the clip it would be 1 - 4.8 / 12 = 0.6)
    out = agg.aggregate_metrics({"a": scores}, reps=200, seed=1)["a"]
    assert out["mean"][0] == pytest.approx(0.4)
    assert out["median"][0] == pytest.approx(0.2)
    assert out["iqm"][0] == pytest.approx(0.3)
    assert out["optimality_gap"][0] == pytest.approx(2 / 3)
    for est, lo, hi in out.values():
        assert lo <= est <= hi


def test_single_run_gives_zero_width_interval() -> None:
    out = agg.aggregate_metrics({"one": np.array([[0.7]])}, reps=50, seed=0)["one"]
    assert out["iqm"] == pytest.approx((0.7, 0.7, 0.7))


def test_same_seed_same_interval_and_global_state_restored() -> None:
    scores = {"a": np.array([[0.1], [0.5], [0.9], [0.4], [0.3]])}
    np.random.seed(99)
    before = np.random.get_state()
    first = agg.aggregate_metrics(scores, reps=300, seed=5)
    after = np.random.get_state()
    assert before[0] == after[0] and (before[1] == after[1]).all() and before[2:] == after[2:]
    assert agg.aggregate_metrics(scores, reps=300, seed=5) == first
    assert agg.aggregate_metrics(scores, reps=300, seed=6)["a"]["iqm"] != first["a"]["iqm"]


def test_probability_of_improvement_hand_value() -> None:
    x, y = np.array([[1.0], [3.0]]), np.array([[2.0], [0.0]])  # 3 of 4 pairs x > y
    p, lo, hi = agg.probability_of_improvement(x, y, reps=200, seed=0)
    assert p == pytest.approx(0.75) and lo <= p <= hi


def test_profile_and_efficiency_hand_values() -> None:
    prof = agg.performance_profile({"a": np.array([[0.0], [1.0]])}, [-1.0, 0.5, 2.0], reps=100)["a"]
    assert prof[0].tolist() == [1.0, 0.5, 0.0]
    curves = np.array([[[0.0, 1.0]], [[2.0, 3.0]]])
    iqm, lo, hi = agg.sample_efficiency({"a": curves}, reps=100)["a"]
    assert iqm.tolist() == pytest.approx([1.0, 2.0])
    assert np.all(lo <= iqm) and np.all(iqm <= hi)


def test_normalize_and_bad_input() -> None:
    assert agg.normalize(np.array([300.0, 3500.0]), 300, 3500).tolist() == [0.0, 1.0]
    with pytest.raises(ValueError, match="differ"):
        agg.normalize(np.array([1.0]), 5, 5)
    with pytest.raises(ValueError, match="'bad'"):
        agg.aggregate_metrics({"bad": np.array([[np.nan]])})


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-100, 100, allow_nan=False), min_size=1, max_size=8))
def test_iqm_between_min_and_max_and_interval_contains_it(values: list[float]) -> None:
    est, lo, hi = agg.aggregate_metrics({"a": np.array(values)[:, None]}, reps=50, seed=0)["a"]["iqm"]
    assert min(values) - 1e-9 <= est <= max(values) + 1e-9
    assert lo - 1e-9 <= est <= hi + 1e-9


def test_welch_mann_whitney_holm() -> None:
    a, b = [10.0, 12.0, 11.0], [1.0, 2.0, 3.0]
    w = sig.welch_test(a, b)
    assert w.effect == pytest.approx(9.0) and w.effect_ci[0] < 9.0 < w.effect_ci[1] and w.p_value < 0.01
    m = sig.mann_whitney_test(a, b, reps=100)
    assert m.statistic == 9.0 and m.effect == 1.0 and m.p_value == pytest.approx(0.1)  # exact, 2 / C(6,3)
    # 2 vs 2 seeds: the smallest exact two-sided p is 2 / C(4,2) = 1/3, so it cannot reject at 5% (picker/stats/__init__.py)
    assert sig.mann_whitney_test([3.0, 4.0], [1.0, 2.0], reps=100).p_value == pytest.approx(1 / 3)
    one = sig.welch_test([1.0], [2.0, 3.0])
    assert np.isnan(one.p_value) and one.effect == pytest.approx(-1.5)
    assert sig.holm([0.01, 0.04, 0.03]).tolist() == pytest.approx([0.03, 0.06, 0.06])
    assert np.isnan(sig.holm([np.nan, 0.2])[0]) and sig.holm([np.nan, 0.2])[1] == pytest.approx(0.2)
