"""Hypothesis tests across seeds: Welch t, Mann-Whitney U, Holm-Bonferroni, effect sizes.

Samples are one number per run (a seed's final mean return): episodes are never runs here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps


@dataclass(frozen=True)
class TestResult:
    """One two-sample comparison of ``a`` (n_a,) against ``b`` (n_b,).

    ``effect``: for Welch, mean(a) - mean(b) with its Welch t interval ``effect_ci``; for
    Mann-Whitney, P(a > b) = U / (n_a n_b) (ties 1/2) with a percentile bootstrap interval.
    ``effect_size``: Hedges' g (Welch) or the rank-biserial correlation 2 P(a > b) - 1 (Mann-Whitney).
    NaN where the sample sizes cannot support the quantity (e.g. n = 1 for a t test).
    """

    test: str
    statistic: float
    p_value: float
    effect: float
    effect_ci: tuple[float, float]
    effect_size: float
    n_a: int
    n_b: int


def _arr(x: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64).ravel()
    if a.size == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"sample {name!r} must be non-empty and finite, got {a.tolist()}")
    return a


def hedges_g(a: np.ndarray, b: np.ndarray) -> float:
    """Standardised mean difference (mean(a) - mean(b)) / pooled sd, small-sample corrected; NaN if undefined."""
    na, nb = a.size, b.size
    if na < 2 or nb < 2:
        return float("nan")
    pooled = np.sqrt(((na - 1) * a.var(ddof=1) + (nb - 1) * b.var(ddof=1)) / (na + nb - 2))
    if pooled == 0:
        return float("nan")
    correction = 1 - 3 / (4 * (na + nb) - 9)
    return float((a.mean() - b.mean()) / pooled * correction)


def welch_test(a: Sequence[float], b: Sequence[float], confidence: float = 0.95) -> TestResult:
    """Welch's unequal-variance t test, two-sided; effect = mean difference with its Welch interval."""
    x, y = _arr(a, "a"), _arr(b, "b")
    diff = float(x.mean() - y.mean())
    if x.size < 2 or y.size < 2 or (x.var() == 0 and y.var() == 0):
        return TestResult("welch_t", float("nan"), float("nan"), diff, (float("nan"), float("nan")),
                          hedges_g(x, y), x.size, y.size)
    res = sps.ttest_ind(x, y, equal_var=False)
    ci = res.confidence_interval(confidence_level=confidence)
    return TestResult("welch_t", float(res.statistic), float(res.pvalue), diff, (float(ci.low), float(ci.high)),
                      hedges_g(x, y), x.size, y.size)


def mann_whitney_test(
    a: Sequence[float], b: Sequence[float], confidence: float = 0.95, reps: int = 2000, seed: int = 0
) -> TestResult:
    """Mann-Whitney U, two-sided (exact p for small samples without ties); effect = U / (n_a n_b)."""
    x, y = _arr(a, "a"), _arr(b, "b")
    res = sps.mannwhitneyu(x, y, alternative="two-sided")
    prob = float(res.statistic) / (x.size * y.size)
    rng = np.random.default_rng(seed)
    xb = x[rng.integers(0, x.size, size=(int(reps), x.size))]
    yb = y[rng.integers(0, y.size, size=(int(reps), y.size))]
    wins = (xb[:, :, None] > yb[:, None, :]).mean(axis=(1, 2)) + 0.5 * (xb[:, :, None] == yb[:, None, :]).mean(axis=(1, 2))
    alpha = (1 - confidence) / 2
    ci = (float(np.quantile(wins, alpha)), float(np.quantile(wins, 1 - alpha)))
    return TestResult("mann_whitney_u", float(res.statistic), float(res.pvalue), prob, ci, 2 * prob - 1,
                      x.size, y.size)


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (step-down, monotone, capped at 1); NaN stays NaN and is not counted."""
    p = np.asarray(p_values, dtype=np.float64)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    m = ok.size
    if m == 0:
        return out
    order = ok[np.argsort(p[ok], kind="stable")]
    running = 0.0
    for rank, idx in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[idx]))
        out[idx] = running
    return out
