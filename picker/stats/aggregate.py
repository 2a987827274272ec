"""rliable aggregates over runs (seeds), made reproducible.

Every function takes scores shaped ``(num_runs, num_tasks)`` (runs = seeds, never episodes)
and calls rliable. rliable's bootstrap draws indices from the global ``np.random``, whatever
its ``random_state`` argument says; :func:`seeded_global_rng` seeds it for the call and restores
the caller's state afterwards, so the same seed gives the same interval and callers see no change.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping, Sequence

import numpy as np
from rliable import library as rly
from rliable import metrics

#: Metric names in the order :func:`aggregate_metrics` returns them.
METRICS = ("iqm", "median", "mean", "optimality_gap")


@contextlib.contextmanager
def seeded_global_rng(seed: int) -> Iterator[None]:
    """Seed the global ``np.random`` with ``seed`` inside the block; restore the caller's state after."""
    state = np.random.get_state()
    np.random.seed(int(seed) % (2**32))
    try:
        yield
    finally:
        np.random.set_state(state)


def _check_scores(scores: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(scores, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim < 2 or a.shape[0] < 1:
        raise ValueError(f"scores of {name!r} must be (num_runs >= 1, num_tasks), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"scores of {name!r} contain NaN or inf: {a.tolist()}")
    return a


def normalize(scores: np.ndarray, random_score: float, reference_score: float) -> np.ndarray:
    """``(score - random) / (reference - random)``: 0 = random policy, 1 = reference."""
    if not np.isfinite(random_score) or not np.isfinite(reference_score) or reference_score == random_score:
        raise ValueError(
            f"normalisation needs finite random ({random_score!r}) and reference ({reference_score!r}) scores that differ"
        )
    return (np.asarray(scores, dtype=np.float64) - random_score) / (reference_score - random_score)


def _all_metrics(scores: np.ndarray) -> np.ndarray:
    return np.array([
        metrics.aggregate_iqm(scores),
        metrics.aggregate_median(scores),
        metrics.aggregate_mean(scores),
        metrics.aggregate_optimality_gap(scores, gamma=1.0),
    ])


def aggregate_metrics(
    score_dict: Mapping[str, np.ndarray], reps: int = 2000, confidence: float = 0.95, seed: int = 0
) -> dict[str, dict[str, tuple[float, float, float]]]:
    """IQM, median, mean and optimality gap (gamma = 1, for normalised scores) with stratified-bootstrap intervals.

    ``score_dict``: label -> (num_runs, num_tasks). Returns label -> metric -> (estimate, low, high),
    percentile intervals over ``reps`` resamples of runs within each task. One run gives a
    zero-width interval: the bootstrap cannot show the spread a single seed hides.
    """
    checked = {k: _check_scores(v, k) for k, v in score_dict.items()}
    if not checked:
        return {}
    with seeded_global_rng(seed):
        points, intervals = rly.get_interval_estimates(
            checked, _all_metrics, reps=int(reps), confidence_interval_size=confidence
        )
    return {
        label: {m: (float(points[label][i]), float(intervals[label][0, i]), float(intervals[label][1, i]))
                for i, m in enumerate(METRICS)}
        for label in checked
    }


def probability_of_improvement(
    scores_x: np.ndarray, scores_y: np.ndarray, reps: int = 2000, confidence: float = 0.95, seed: int = 0
) -> tuple[float, float, float]:
    """P(X > Y) for a random run of X against a random run of Y (Mann-Whitney U / (n_x n_y), ties 1/2),

    averaged over tasks, with a stratified independent bootstrap interval (runs of X and of Y
    resampled separately). Shapes (n_x, num_tasks) and (n_y, num_tasks). Returns (estimate, low, high).
    """
    x, y = _check_scores(scores_x, "x"), _check_scores(scores_y, "y")
    with seeded_global_rng(seed):
        points, intervals = rly.get_interval_estimates(
            {"pair": [x, y]}, metrics.probability_of_improvement, reps=int(reps), confidence_interval_size=confidence
        )
    low, high = np.ravel(intervals["pair"])[:2]
    return float(points["pair"]), float(low), float(high)


def performance_profile(
    score_dict: Mapping[str, np.ndarray], taus: Sequence[float] | np.ndarray,
    reps: int = 2000, confidence: float = 0.95, seed: int = 0,
) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Score distributions: fraction of runs (over all tasks) scoring above each tau, with bootstrap intervals.

    Returns label -> (fraction (n_tau,), low (n_tau,), high (n_tau,)).
    """
    checked = {k: _check_scores(v, k) for k, v in score_dict.items()}
    if not checked:
        return {}
    taus = np.asarray(taus, dtype=np.float64)
    with seeded_global_rng(seed):
        profiles, cis = rly.create_performance_profile(
            checked, taus, reps=int(reps), confidence_interval_size=confidence
        )
    return {k: (np.asarray(profiles[k], float), np.asarray(cis[k][0], float), np.asarray(cis[k][1], float))
            for k in checked}


def sample_efficiency(
    curve_dict: Mapping[str, np.ndarray], reps: int = 2000, confidence: float = 0.95, seed: int = 0
) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """IQM over runs at every evaluation point: ``curve_dict`` label -> (num_runs, num_tasks, n_points).

    Returns label -> (iqm (n_points,), low (n_points,), high (n_points,)); runs resampled as whole
    curves, so the interval at each point is over seeds.
    """
    out = {}
    for label, curves in curve_dict.items():
        c = np.asarray(curves, dtype=np.float64)
        if c.ndim != 3 or not np.all(np.isfinite(c)):
            raise ValueError(f"curves of {label!r} must be finite (num_runs, num_tasks, n_points), got shape {c.shape}")
        n_points = c.shape[2]

        def iqm_per_point(scores: np.ndarray, n: int = n_points) -> np.ndarray:
            return np.array([metrics.aggregate_iqm(scores[..., j]) for j in range(n)])

        with seeded_global_rng(seed):
            points, intervals = rly.get_interval_estimates(
                {label: c}, iqm_per_point, reps=int(reps), confidence_interval_size=confidence
            )
        out[label] = (np.asarray(points[label], float), np.asarray(intervals[label][0], float),
                      np.asarray(intervals[label][1], float))
    return out
