"""The paper's own statistics, and the sound versions of the questions they meant to ask.

Everything here is a small pure function over arrays. Shapes are given in each docstring.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from scipy import stats as sps

#: The paper's Figure 6 ("similar" scenario), as printed: term -> (final reward, std, conf min/avg/max in %).
PAPER_FIGURE6: dict[int, tuple[float, float, tuple[int, int, int]]] = {
    1: (962.8, 82.1, (50, 41, 34)),
    3: (1024.3, 164.8, (64, 60, 57)),
    6: (1026.0, 151.9, (66, 62, 58)),
    9: (1016.2, 148.6, (64, 59, 55)),
    12: (923.4, 67.8, (28, 20, 14)),
    15: (1015.5, 147.5, (64, 59, 55)),
}
#: Sub-policy rewards of the paper's "similar" scenario (Figure 6's thresholds come from these).
PAPER_SIMILAR_REWARDS: dict[str, float] = {"ppo": 996.0, "trpo": 963.0, "sac": 983.0}
#: Sub-policy rewards of the paper's "differ" scenario (Figure 4).
PAPER_DIFFER_REWARDS: dict[str, float] = {"ppo": 2024.0, "trpo": 1000.0, "sac": 557.0}
#: Figure 4: term -> member -> environment-step selection counts over training, and the final reward.
PAPER_FIGURE4_COUNTS: dict[int, dict[str, int]] = {
    1: {"ppo": 223_000, "trpo": 60_000, "sac": 210_641},
    6: {"ppo": 480_000, "trpo": 15_000, "sac": 4_257},
}
PAPER_FIGURE4_SHARES_PRINTED: dict[int, dict[str, float]] = {
    1: {"ppo": 0.45, "trpo": 0.12, "sac": 0.43},
    6: {"ppo": 0.96, "trpo": 0.03, "sac": 0.01},
}
PAPER_FIGURE4_FINAL: dict[int, float] = {1: 2006.0, 6: 2031.0}
#: Figure 5: selection ratio of the "similar" scenario at term 1 (PPO, TRPO, SAC as the text lists them).
PAPER_FIGURE5_SHARES: dict[str, float] = {"ppo": 0.39, "trpo": 0.25, "sac": 0.35}


def moving_average(values: Sequence[float] | np.ndarray, window: int = 5) -> np.ndarray:
    """Trailing moving average over curve points, as the paper's figures (window 5).

    ``values``: (n_points,). Point ``i`` is the mean of points ``max(0, i - window + 1) .. i``:
    the first ``window - 1`` points average over the points available so far (a shrinking
    window at the start, no padding, no look-ahead), so the output has the input's length and
    its first value is the first input value. NaN inputs propagate into every window they fall in.
    """
    if int(window) != window or window < 1:
        raise ValueError(f"moving-average window {window!r} must be a positive integer")
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"moving_average expects a 1-d array of curve points, got shape {x.shape}")
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = x[max(0, i - int(window) + 1): i + 1].mean()
    return out


def selection_ratios(counts: Mapping[str, float]) -> dict[str, float]:
    """Share of each member in ``counts`` (member -> env steps or decisions); shares sum to 1.

    All-zero counts have no ratio: raises ValueError rather than dividing by zero.
    """
    values = {k: float(v) for k, v in counts.items()}
    for k, v in values.items():
        if not np.isfinite(v) or v < 0:
            raise ValueError(f"selection count of {k!r} is {v!r}; counts must be finite and >= 0")
    total = sum(values.values())
    if total <= 0:
        raise ValueError(f"selection counts {values} sum to 0; no ratio is defined")
    return {k: v / total for k, v in values.items()}


def thresholds(rewards: Sequence[float]) -> tuple[float, float, float]:
    """(min, average, max) of the sub-policy rewards: the paper's Figure 6 thresholds."""
    r = np.asarray(rewards, dtype=np.float64)
    if r.size == 0 or not np.all(np.isfinite(r)):
        raise ValueError(f"sub-policy rewards {list(r)} must be a non-empty list of finite numbers")
    return float(r.min()), float(r.mean()), float(r.max())


def normal_confidence(threshold: float | np.ndarray, mean: float, std: float) -> float | np.ndarray:
    """The paper's "Normal dist. Confidence": ``1 - Phi((threshold - mean) / std)``.

    The probability that ONE draw from N(mean, std) exceeds ``threshold``: a statement about
    single episodes, not about the picker's mean return. ``std`` 0 gives 1 above the
    threshold, 0 below and 0.5 at it.
    """
    if std < 0 or not np.isfinite(std):
        raise ValueError(f"std {std!r} must be finite and >= 0")
    t = np.asarray(threshold, dtype=np.float64)
    if std == 0:
        out = np.where(mean > t, 1.0, np.where(mean < t, 0.0, 0.5))
    else:
        out = sps.norm.sf((t - mean) / std)
    return float(out) if np.ndim(out) == 0 else out


def t_interval(x: Sequence[float] | np.ndarray, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided Student-t interval for the mean of ``x`` (n,): mean +- t_{n-1} * s / sqrt(n), s with ddof=1.

    n = 1 has no spread estimate: returns (nan, nan). Zero spread returns (mean, mean).
    """
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        raise ValueError("t_interval of an empty sample")
    m = float(a.mean())
    if a.size < 2:
        return float("nan"), float("nan")
    se = float(a.std(ddof=1)) / np.sqrt(a.size)
    if se == 0:
        return m, m
    half = float(sps.t.ppf(0.5 + confidence / 2, df=a.size - 1)) * se
    return m - half, m + half


def prob_mean_exceeds(x: Sequence[float] | np.ndarray, threshold: float) -> float:
    """Confidence that the MEAN of the population behind ``x`` (n,) exceeds ``threshold``.

    ``F_{t, n-1}((mean - threshold) / (s / sqrt(n)))``: one minus the p-value of the one-sided
    t-test of H0 "mean <= threshold" (equivalently, the posterior P(mu > threshold) under a flat
    prior). This is the question Figure 6 meant to ask; it shrinks to 0 or 1 as episodes grow,
    unlike the paper's single-draw confidence. n = 1 gives nan; zero spread gives 1, 0 or 0.5.
    """
    a = np.asarray(x, dtype=np.float64)
    if a.size < 2:
        return float("nan")
    m, se = float(a.mean()), float(a.std(ddof=1)) / np.sqrt(a.size)
    if se == 0:
        return 1.0 if m > threshold else 0.0 if m < threshold else 0.5
    return float(sps.t.cdf((m - threshold) / se, df=a.size - 1))


def bootstrap_mean_interval(
    x: Sequence[float] | np.ndarray, confidence: float = 0.95, reps: int = 2000, seed: int = 0
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``x`` (n_seeds,), resampling seeds with replacement.

    Uses its own ``np.random.Generator(seed)``: reproducible, and no global state is touched.
    With n = 1 the interval is the single value (a bootstrap cannot show what one run hides).
    """
    a = np.asarray(x, dtype=np.float64)
    if a.size == 0:
        raise ValueError("bootstrap of an empty sample")
    rng = np.random.default_rng(seed)
    means = a[rng.integers(0, a.size, size=(int(reps), a.size))].mean(axis=1)
    alpha = (1 - confidence) / 2
    return float(np.quantile(means, alpha)), float(np.quantile(means, 1 - alpha))


def figure6_row(mean: float, std: float, rewards: Sequence[float]) -> dict[str, float]:
    """One paper-style Figure 6 row: the normal confidence against min, average and max of ``rewards``."""
    lo, avg, hi = thresholds(rewards)
    return {
        "final_reward": float(mean),
        "std": float(std),
        "threshold_min": lo,
        "threshold_avg": avg,
        "threshold_max": hi,
        "conf_min": normal_confidence(lo, mean, std),
        "conf_avg": normal_confidence(avg, mean, std),
        "conf_max": normal_confidence(hi, mean, std),
    }
