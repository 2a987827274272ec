"""Coverage of every interval method the claims use, at the numbers of runs it is used at.

Seeded simulations of data shaped like picker results. A method passes at n if its two-sided 95%
interval covers the true mean at least ``nominal - 3 * MCSE`` of the time, MCSE = sqrt(p (1 - p) / sims)
at p = nominal. The suite shows the t interval failing on selection shares at n = 4 (what the claims
used before), and the methods now in use passing wherever :mod:`picker.stats.intervals` lets a verdict
rest on them (``Method.valid_from``).

Shapes:
- ``shares``: bounded and skewed with a failure mode. 75% of runs pick the best member almost always
  (Beta(30, 1), mean 0.968), 25% are torn between two (Beta(10, 10), mean 0.5). True mean 0.851.
- ``bimodal``: returns where 30% of seeds never learn: N(1000, 100) w.p. 0.7, N(200, 60) w.p. 0.3.
- ``heavy``: heavy-tailed returns, 500 + 100 * Student-t with 3 degrees of freedom.
- ``pooled``: the within-run level's episodes, pooled over runs whose means differ. Each run's mean is
  drawn from ``shares`` (or ``bimodal`` for returns) and its 10 episodes scatter around it; the target is
  the average of the runs' means, for the runs at hand.

Simulation sizes: 500 samples per case for the betting methods (direct calls; they cover 0.99+), 4,000
for t and Welch. The plain t interval's shortfall on bimodal returns is small but real (0.943 at n = 10,
20 and 30 with 40,000 simulations), so the t and Welch intervals in use are calibrated
(:func:`picker.stats.intervals.t_level`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from picker.stats.intervals import (BETTING, HOEFFDING, T, T_VALID_FROM, WELCH, betting_ci, betting_cs,
                                    clopper_pearson, hoeffding_interval, t_interval, welch_interval)

NS = (3, 4, 5, 7, 10, 20, 30)
NOMINAL = 0.95


def floor(sims: int) -> float:
    """nominal - 3 Monte Carlo standard errors at ``sims`` simulations."""
    return NOMINAL - 3 * math.sqrt(NOMINAL * (1 - NOMINAL) / sims)


def shares(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    good = rng.random(size) < 0.75
    return np.where(good, rng.beta(30, 1, size), rng.beta(10, 10, size))


SHARES_MEAN = 0.75 * 30 / 31 + 0.25 * 0.5


def bimodal(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    learns = rng.random(size) < 0.7
    return np.where(learns, rng.normal(1000, 100, size), rng.normal(200, 60, size))


BIMODAL_MEAN = 0.7 * 1000 + 0.3 * 200


def heavy(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    return 500 + 100 * rng.standard_t(3, size)


RETURNS = {"bimodal": (bimodal, BIMODAL_MEAN), "heavy": (heavy, 500.0)}


def t_coverage(draw, mean: float, n: int, sims: int, seed: int) -> float:
    """Coverage of :func:`t_interval` by direct calls, for ``sims`` samples of size n."""
    x = draw(np.random.default_rng(seed), (sims, n))
    hits = [lo <= mean <= hi for lo, hi in (t_interval(row) for row in x)]
    return float(np.mean(hits))


# ---------------- the old method fails where it was used ----------------
def test_t_interval_on_shares_fails_at_four_runs() -> None:
    sims = 4000
    cov = t_coverage(shares, SHARES_MEAN, 4, sims, seed=1)
    assert cov < floor(sims), f"t on shares at n=4 covered {cov:.3f}"
    assert cov < 0.80  # measured 0.69: far below the 0.95 it promises


# ---------------- bounded quantities: betting ----------------
@pytest.mark.parametrize("n", NS)
def test_betting_ci_covers_shares(n: int) -> None:
    sims = 500
    x = shares(np.random.default_rng(100 + n), (sims, n))
    cov = float(np.mean([lo <= SHARES_MEAN <= hi for lo, hi in (betting_ci(row) for row in x)]))
    assert BETTING.valid_at(n)
    assert cov >= floor(sims), f"betting CI at n={n} covered {cov:.3f} < {floor(sims):.3f}"


@pytest.mark.parametrize("n", NS)
def test_betting_ci_covers_a_two_point_distribution(n: int) -> None:
    # the least favourable shape for a bounded mean: all mass at the two bounds (mean 0.9)
    sims = 500
    x = (np.random.default_rng(200 + n).random((sims, n)) < 0.9).astype(float)
    cov = float(np.mean([lo <= 0.9 <= hi for lo, hi in (betting_ci(row) for row in x)]))
    assert cov >= floor(sims), f"betting CI at n={n} covered {cov:.3f}"


def test_betting_cs_covers_uniformly_over_runs() -> None:
    # time-uniform: the mean must lie in EVERY row from 1 to 30 runs at once
    sims, n = 400, max(NS)
    x = shares(np.random.default_rng(7), (sims, n))
    cov = float(np.mean([np.all((cs[:, 0] <= SHARES_MEAN) & (SHARES_MEAN <= cs[:, 1])) for cs in map(betting_cs, x)]))
    assert cov >= floor(sims), f"betting CS covered {cov:.3f} uniformly over 1..{n} runs"


# ---------------- a fraction of runs: Clopper-Pearson (exact, no simulation) ----------------
@pytest.mark.parametrize("n", NS)
def test_clopper_pearson_exact_coverage(n: int) -> None:
    # P(a run's share > 0.9) of the shares shape, and a few others; coverage summed over every outcome k
    p_beyond = 0.75 * sps.beta(30, 1).sf(0.9) + 0.25 * sps.beta(10, 10).sf(0.9)
    for p in (p_beyond, 0.05, 0.5, 0.97):
        cov = sum(sps.binom.pmf(k, n, p) for k in range(n + 1) if clopper_pearson(k, n)[0] <= p <= clopper_pearson(k, n)[1])
        assert cov >= NOMINAL - 1e-9, f"Clopper-Pearson at n={n}, p={p:.3f}: coverage {cov:.4f}"


# ---------------- returns: t and Welch, only from T_VALID_FROM ----------------
@pytest.mark.parametrize("n", [n for n in NS if n >= T_VALID_FROM])
@pytest.mark.parametrize("shape", sorted(RETURNS))
def test_t_covers_returns_from_valid_from(n: int, shape: str) -> None:
    sims = 4000
    draw, mean = RETURNS[shape]
    cov = t_coverage(draw, mean, n, sims, seed=300 + n)
    assert T.valid_at(n)
    assert cov >= floor(sims), f"t on {shape} returns at n={n} covered {cov:.3f} < {floor(sims):.3f}"


def test_t_fails_on_bimodal_returns_below_valid_from() -> None:
    # why T_VALID_FROM is not lower: at the largest tested n below it, a shape the claims meet breaks t
    sims = 4000
    below = max(n for n in NS if n < T_VALID_FROM)
    cov = t_coverage(bimodal, BIMODAL_MEAN, below, sims, seed=11)
    assert not T.valid_at(below)
    assert cov < floor(sims), f"t on bimodal returns at n={below} covered {cov:.3f}"


def welch_coverage(n: int, sims: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    a, b = bimodal(rng, (sims, n)), rng.normal(800, 50, (sims, n))
    truth = BIMODAL_MEAN - 800
    return float(np.mean([lo <= truth <= hi for lo, hi in (welch_interval(x, y) for x, y in zip(a, b))]))


@pytest.mark.parametrize("n", [n for n in NS if n >= T_VALID_FROM])
def test_welch_covers_bimodal_differences_from_valid_from(n: int) -> None:
    sims = 4000
    cov = welch_coverage(n, sims, seed=400 + n)
    assert WELCH.valid_at(n)
    assert cov >= floor(sims), f"Welch at n={n} covered {cov:.3f}"


def test_welch_fails_at_four_runs() -> None:
    sims = 4000
    cov = welch_coverage(4, sims, seed=12)
    assert not WELCH.valid_at(4)
    assert cov < floor(sims), f"Welch at n=4 covered {cov:.3f}"



# ---------------- the sequential audit: every look's interval covers at once ----------------
#: planned looks of a sequential audit (audit.looks): the default config's (first wave 4, waves of 1, up to 12)
#: and a long one (waves of 2 up to 30); t decides only at looks with n >= T_VALID_FROM
SCHEDULES = {"default": tuple(range(4, 13)), "long": tuple(range(4, 31, 2))}


@pytest.mark.parametrize("schedule", sorted(SCHEDULES))
@pytest.mark.parametrize("shape", sorted(RETURNS))
def test_sequential_t_covers_at_every_look_at_once(schedule: str, shape: str) -> None:
    # the audit may stop at any look on what it sees, so what must hold is P(some valid look misses) <= 5%:
    # each valid look's interval is the calibrated t at alpha / (number of valid looks) (t_level(c, looks))
    from picker.stats.evidence import Sample, interval
    from picker.stats.intervals import t_level

    draw, mean = RETURNS[shape]
    valid = [n for n in SCHEDULES[schedule] if n >= T_VALID_FROM]
    level = t_level(NOMINAL, len(valid))
    sims = 2000
    x = draw(np.random.default_rng(11), (sims, max(valid)))
    covered = np.ones(sims, dtype=bool)
    for n in valid:
        for i in range(sims):
            if covered[i]:
                lo, hi = interval(Sample.of(x[i, :n]), level)
                covered[i] = lo <= mean <= hi
    cov = float(covered.mean())
    assert cov >= floor(sims), f"sequential t ({schedule}, {shape}, {len(valid)} looks) covered {cov:.3f} at once"


def test_fixed_level_t_at_every_look_does_not_cover_at_once() -> None:
    # without the split, looking at 10, 12, ..., 30 and stopping on what one sees misses more than 5% of the time
    from picker.stats.evidence import Sample, interval
    from picker.stats.intervals import t_level

    valid = [n for n in SCHEDULES["long"] if n >= T_VALID_FROM]
    sims = 2000
    x = bimodal(np.random.default_rng(12), (sims, max(valid)))
    missed = np.zeros(sims, dtype=bool)
    for n in valid:
        for i in range(sims):
            if not missed[i]:
                lo, hi = interval(Sample.of(x[i, :n]), t_level(NOMINAL))
                missed[i] = not lo <= BIMODAL_MEAN <= hi
    assert missed.mean() > 1 - floor(sims), f"fixed-level t over {len(valid)} looks missed only {missed.mean():.3f}"


# ---------------- within run: episodes pooled over runs whose means differ ----------------
#: runs pooled at the within-run level, 10 final episodes each: 2, the default's first wave (4), its later looks
POOLED_RUNS = (2, 4, 7, 12)
EPISODES = 10


def pooled_shares(rng: np.random.Generator, sims: int, runs: int) -> tuple[np.ndarray, np.ndarray]:
    """(sims, runs * EPISODES) episode shares, run after run as claims.py pools them, and each draw's target: the
    average of its runs' means. A run's mean is a ``shares`` draw; its episodes are Beta around it (40 in all)."""
    mu = np.clip(shares(rng, (sims, runs)), 1e-3, 1 - 1e-3)
    x = rng.beta(40 * mu[..., None], 40 * (1 - mu[..., None]), (sims, runs, EPISODES))
    return x.reshape(sims, -1), mu.mean(axis=1)


@pytest.mark.parametrize("runs", POOLED_RUNS)
def test_hoeffding_covers_pooled_shares(runs: int) -> None:
    sims = 4000
    x, target = pooled_shares(np.random.default_rng(500 + runs), sims, runs)
    cov = float(np.mean([lo <= m <= hi for (lo, hi), m in zip(map(hoeffding_interval, x), target)]))
    assert HOEFFDING.valid_at(runs * EPISODES)
    assert cov >= floor(sims), f"Hoeffding on {runs} pooled runs covered {cov:.3f}"


@pytest.mark.parametrize("runs", POOLED_RUNS)
def test_hoeffding_covers_pooled_two_point_episodes(runs: int) -> None:
    # each episode all or nothing (share 1 or 0) with its run's own probability: the bounds' least favourable shape
    sims = 4000
    rng = np.random.default_rng(600 + runs)
    p = shares(rng, (sims, runs))
    x = (rng.random((sims, runs, EPISODES)) < p[..., None]).astype(float).reshape(sims, -1)
    cov = float(np.mean([lo <= m <= hi for (lo, hi), m in zip(map(hoeffding_interval, x), p.mean(axis=1))]))
    assert cov >= floor(sims), f"Hoeffding on {runs} pooled two-point runs covered {cov:.3f}"


@pytest.mark.parametrize("runs", (4, 12))
def test_betting_cs_fails_on_pooled_runs(runs: int) -> None:
    # the method the within-run level used before: the sequence assumes one common mean, and fed one run's block
    # after another it excludes their average (100 draws: covered 0.71 at 4 runs, 0.59 at 12)
    sims = 100
    x, target = pooled_shares(np.random.default_rng(700 + runs), sims, runs)
    cov = float(np.mean([cs[-1, 0] <= m <= cs[-1, 1] for cs, m in zip(map(betting_cs, x), target)]))
    assert cov < floor(sims), f"the betting CS on {runs} pooled runs covered {cov:.3f}"


@pytest.mark.parametrize("runs", POOLED_RUNS)
def test_t_and_welch_cover_pooled_returns(runs: int) -> None:
    # within-run returns: each run's mean a bimodal draw (some seeds never learn), its episodes N(mean, 50); the
    # pooled sd holds the runs' spread too, so t errs wide, not narrow. Welch: against a member's pooled episodes
    sims = 2000
    rng = np.random.default_rng(800 + runs)
    mu = bimodal(rng, (sims, runs))
    x = rng.normal(mu[..., None], 50, (sims, runs, EPISODES)).reshape(sims, -1)
    base = rng.normal(800, 20, (sims, runs))
    y = rng.normal(base[..., None], 50, (sims, runs, EPISODES)).reshape(sims, -1)
    assert T.valid_at(runs * EPISODES) and WELCH.valid_at(runs * EPISODES)
    cov_t = float(np.mean([lo <= m <= hi for (lo, hi), m in zip(map(t_interval, x), mu.mean(axis=1))]))
    cov_w = float(np.mean([lo <= d <= hi for (lo, hi), d in
                           zip(map(welch_interval, x, y), mu.mean(axis=1) - base.mean(axis=1))]))
    assert cov_t >= floor(sims), f"t on {runs} pooled runs' returns covered {cov_t:.3f}"
    assert cov_w >= floor(sims), f"Welch on {runs} pooled runs' returns covered {cov_w:.3f}"
