"""Coverage and error rates of every method the claims use, at the numbers of runs it is used at.

Seeded simulations of data shaped like picker results. An interval passes at n if its two-sided 95% interval
covers the true mean at least ``nominal - 3 * MCSE`` of the time (MCSE = sqrt(p (1 - p) / sims) at p = nominal);
a test passes if it errs at most ``alpha + 3 * MCSE`` of the time.

What it shows:
- the calibrated t and Welch intervals of a mean of returns fail at n = 10 when 10% of seeds collapse (0.64 and
  0.68 for a promised 0.95), so no return verdict rests on them (``NO_MEAN``), and t fails on shares at n = 4;
- the headline's exact sign test (:mod:`picker.stats.signtest`, through picker.stats.claims) errs at most alpha on every
  shape at every n it is used at; the group-sequential boundary over the audit's looks and the split over a
  claim's parts hold the family-wise error; looking at every wave without the split does not;
- the counts a published mean/std/n allows (Cantelli) always hold the true count;
- the betting interval and sequence cover bounded shares at every n; Hoeffding covers episodes pooled over runs
  whose means differ, where the betting sequence does not.

Shapes (``SHAPES``): minority collapses of 5, 10, 20 and 30% of seeds (N(900, 30) or N(150, 50)); ``bimodal``
(30% never learn: N(1000, 100) or N(200, 60)); ``heavy`` (500 + 100 t_3); ``long_tail`` (900 minus a lognormal);
``ties`` (half the seeds return exactly 42, the step they all fall at; else 700 or 900); ``shares`` (75% Beta(30, 1),
25% Beta(10, 10): mean 0.851); ``discrete_shares`` (ties at 0.9 and 1.0).

Sizes keep the suite to a few minutes: 500-1,000 draws for methods called one sample at a time, 4,000 for t and
Welch, 20,000 for the vectorised family-wise simulations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from picker.stats.intervals import (BETTING, HOEFFDING, T, WELCH, betting_ci, betting_cs, clopper_pearson,
                                    hoeffding_interval, t_interval, welch_interval)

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


# ---------------- returns: why no interval of the mean decides a return claim ----------------
def collapse(rate: float, low: float = 150.0):
    """A minority of seeds collapse: N(900, 30) w.p. 1 - rate, N(low, 50) w.p. rate (the default run's shape)."""
    def draw(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
        fails = rng.random(size) < rate
        return np.where(fails, rng.normal(low, 50, size), rng.normal(900, 30, size))
    return draw, (1 - rate) * 900 + rate * low


def test_calibrated_t_fails_at_ten_runs_on_a_minority_collapse() -> None:
    # 10% of seeds collapse: 35% of 10-seed samples hold no failure, and then the interval sits above the mean
    sims = 4000
    draw, mean = collapse(0.10)
    cov = t_coverage(draw, mean, 10, sims, seed=21)
    assert cov < floor(sims) and cov < 0.75, f"t at n=10 on a 10% collapse covered {cov:.3f}"
    assert abs(cov - 0.64) < 0.01  # the figure picker/stats/intervals.py quotes (T, NO_MEAN)
    draw, mean = collapse(0.05)
    assert abs(t_coverage(draw, mean, 10, sims, seed=23) - 0.46) < 0.01  # 5% collapsed: NO_MEAN quotes 0.46
    assert not T.valid_at(10)  # so no verdict rests on it


def test_calibrated_welch_fails_at_ten_runs_on_a_minority_collapse() -> None:
    sims = 4000
    draw, mean = collapse(0.10)
    rng = np.random.default_rng(22)
    a, b = draw(rng, (sims, 10)), rng.normal(800, 50, (sims, 10))
    cov = float(np.mean([lo <= mean - 800 <= hi for lo, hi in (welch_interval(x, y) for x, y in zip(a, b))]))
    assert cov < floor(sims) and cov < 0.75, f"Welch at n=10 on a 10% collapse covered {cov:.3f}"
    assert abs(cov - 0.68) < 0.01  # the figure picker/stats/intervals.py quotes (WELCH)
    assert not WELCH.valid_at(10)


# ---------------- what most runs do: the exact sign test, on every shape ----------------
def long_tail(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    """A long lower tail: 900 minus a lognormal (median 55, a few seeds hundreds below)."""
    return 900 - rng.lognormal(4, 1.2, size)


def ties(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    """Discrete returns with ties: half the seeds fall at the same step (return exactly 42), the rest 700 or 900."""
    return rng.choice(np.array([42.0, 700.0, 900.0]), size=size, p=[0.5, 0.2, 0.3])


def discrete_shares(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    """Greedy shares of a 1000-step evaluation, many runs tied at exactly 1.0 or 0.9."""
    return rng.choice(np.array([0.9, 1.0, 0.6, 0.33]), size=size, p=[0.3, 0.2, 0.3, 0.2])


#: every shape the suite meets, as draw(rng, size): minority collapses at 5-30%, bimodal, heavy and long tails, ties
SHAPES = {**{f"collapse{round(100 * r):02d}": collapse(r)[0] for r in (0.05, 0.10, 0.20, 0.30)},
          "bimodal": bimodal, "heavy": heavy, "long_tail": long_tail, "ties": ties, "shares": shares,
          "discrete_shares": discrete_shares}


def least_favourable_bound(draw) -> float:
    """A bound with P(a run strictly above it) as close to 1/2 as the shape allows, from above (<= 1/2): the
    shape's median (at a tie, the atom itself, so ties count as not beyond)."""
    return float(np.median(draw(np.random.default_rng(0), (400_001,))))


#: numbers of runs the sign test is used at: one look of a fixed design (the default's first wave is 4, paper.yaml 5)
#: and the audit's looks up to 12 (default), 20 (paper configs)
SIGN_NS = (1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 15, 20)
ALPHA = 1 - NOMINAL


def _supported_rate(values: np.ndarray, bound, parts: int = 1, looks: tuple[int, ...] = ()) -> float:
    """How often the claims' own typical-run part says "supported" on each row of ``values`` (sims, n)."""
    from dataclasses import replace as _replace

    from picker.stats import claims
    from picker.stats.tables import Settings

    s = _replace(Settings(), looks=looks)
    return float(np.mean([claims.sign_parts("x", row, bound, s, parts)[0].verdict == "supported" for row in values]))


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_sign_test_holds_its_level_on_every_shape_at_every_n(shape: str) -> None:
    # the claim "most runs above b" with b at the median (false, or at the edge): a wrong "supported" <= alpha,
    # and its mirror "most runs below b" likewise; by simulation through picker.stats.claims, and exactly from the binomial
    from picker.stats.claims import Bound
    from picker.stats.signtest import boundary

    draw = SHAPES[shape]
    b = least_favourable_bound(draw)
    rng = np.random.default_rng(31)
    sims = 1000
    x = draw(rng, (sims, max(SIGN_NS)))
    theta_up = float(np.mean(draw(np.random.default_rng(1), (400_000,)) > b))
    theta_down = float(np.mean(draw(np.random.default_rng(1), (400_000,)) < b))
    assert theta_up <= 0.5 + 3e-3 and theta_down <= 0.5 + 3e-3
    ceiling = ALPHA + 3 * math.sqrt(ALPHA * (1 - ALPHA) / sims)
    for n in SIGN_NS:
        for bound, theta in ((Bound("above", low=b), theta_up), (Bound("below", high=b), theta_down)):
            rate = _supported_rate(x[:, :n], bound)
            c = boundary((n,), ALPHA)[n]
            exact = 0.0 if c is None else float(sps.binom.sf(c - 1, n, min(theta, 0.5)))
            assert exact <= ALPHA + 1e-12
            assert rate <= ceiling, f"sign test on {shape} at n={n} ({bound.kind}): wrong 'supported' {rate:.3f}"


def test_sign_test_on_ties_counts_a_tie_as_not_beyond() -> None:
    # half the runs exactly at the bound: were a tie counted as beyond, every sample would say "supported"
    from picker.stats.claims import Bound

    x = ties(np.random.default_rng(32), (400, 12))
    assert _supported_rate(x, Bound("above", low=42.0)) <= 0.05 + 3 * math.sqrt(0.05 * 0.95 / 400)
    assert _supported_rate(x, Bound("above", low=41.9)) == 1.0  # every run beyond 41.9: 12 of 12 always decide


@pytest.mark.parametrize("shape", ["collapse10", "collapse30", "ties", "shares"])
def test_sign_test_decides_when_most_runs_agree(shape: str) -> None:
    # power, so the test can fail: with the bound far below the bulk, 6 seeds decide "supported" nearly always,
    # where 10% collapses give 6 of 6 with probability 0.9^6 = 0.53
    from picker.stats.claims import Bound

    draw = SHAPES[shape]
    low = float(np.quantile(draw(np.random.default_rng(0), (100_000,)), 0.02)) - 1e-9
    x = draw(np.random.default_rng(33), (500, 6))
    rate = _supported_rate(x, Bound("above", low=low))
    assert rate >= 0.8, f"{shape}: 6 seeds decided only {rate:.2f} of the time"


#: the audit's planned looks: the default's (first wave 4, one seed a wave, to 12), the paper configs' (5 to 12), and
#: a longer audit (waves of one seed to 20)
SIGN_SCHEDULES = {"default": tuple(range(4, 13)), "paper": tuple(range(5, 13)), "long": tuple(range(5, 21))}


@pytest.mark.parametrize("schedule", sorted(SIGN_SCHEDULES))
@pytest.mark.parametrize("parts", [1, 3, 6])
def test_family_wise_error_over_parts_and_looks(schedule: str, parts: int) -> None:
    # the audit looks after every wave and stops a claim at its first verdict. Two ways to be wrong:
    # - "supported" while one part is false (theta = 1/2 exactly there, every other part always beyond);
    # - "not supported" while every part is true (theta just above 1/2 in each, independent parts: the worst case
    #   for a union). Each must happen in at most alpha of audits, over all parts and looks at once.
    from picker.stats.signtest import boundary

    looks = SIGN_SCHEDULES[schedule]
    sims = 20_000
    rng = np.random.default_rng(40 + parts)
    beyond = rng.random((sims, parts, looks[-1])) < 0.5
    counts = np.cumsum(beyond, axis=2)
    need_for = boundary(looks, ALPHA)
    need_against = boundary(looks, ALPHA / parts)
    wrong_support = np.zeros(sims, dtype=bool)
    wrong_reject = np.zeros(sims, dtype=bool)
    decided = np.zeros(sims, dtype=bool)
    for n in looks:
        k = counts[:, :, n - 1]
        support = need_for[n] is not None and (k[:, 0] >= need_for[n])  # the false part; the others always pass
        reject = need_against[n] is not None and ((n - k) >= need_against[n]).any(axis=1)
        support = np.asarray(support, dtype=bool) & ~decided
        reject = np.asarray(reject, dtype=bool) & ~decided
        wrong_support |= support
        wrong_reject |= reject
        decided |= support | reject
    ceiling = ALPHA + 3 * math.sqrt(ALPHA * (1 - ALPHA) / sims)
    assert wrong_support.mean() <= ceiling, f"{schedule}, {parts} parts: wrong 'supported' {wrong_support.mean():.4f}"
    assert wrong_reject.mean() <= ceiling, f"{schedule}, {parts} parts: wrong 'not supported' {wrong_reject.mean():.4f}"


def test_the_same_boundary_at_every_look_without_a_split_errs_more() -> None:
    # the fixed-design sign test applied at each of a long audit's looks and stopped on what it sees: > alpha
    from picker.stats.signtest import boundary

    looks = SIGN_SCHEDULES["long"]
    sims = 20_000
    counts = np.cumsum(np.random.default_rng(41).random((sims, looks[-1])) < 0.5, axis=1)
    crossed = np.zeros(sims, dtype=bool)
    for n in looks:
        c = boundary((n,), ALPHA)[n]
        if c is not None:
            crossed |= counts[:, n - 1] >= c
    assert crossed.mean() > ALPHA + 3 * math.sqrt(ALPHA * (1 - ALPHA) / sims), f"naive looks erred {crossed.mean():.3f}"


@pytest.mark.parametrize("shape", sorted(SHAPES))
def test_counts_from_moments_always_hold_the_true_count(shape: str) -> None:
    # a published point gives mean, std (ddof 0) and n of its episodes; the counts Cantelli allows must contain
    # the episodes' true count beyond the bound, every time (it is an inequality about the values themselves)
    from picker.stats.claims import Bound, beyond, count_bounds

    draw = SHAPES[shape]
    rng = np.random.default_rng(51)
    centre = least_favourable_bound(draw)
    for n in (3, 5, 10):
        x = draw(rng, (500, n))
        for edge in (centre, 0.5 * centre, 1.2 * centre):
            for bound in (Bound("above", low=edge), Bound("below", high=edge), Bound("within", 0.8 * edge, 1.2 * edge)):
                for row in x:
                    k = int(beyond(row, bound).sum())
                    low, high = count_bounds(float(row.mean()), float(row.std()), n, bound)
                    assert low <= k <= high, f"{shape} n={n} {bound}: {k} beyond, moments allow [{low}, {high}]"


# ---------------- within run: episodes pooled over runs whose means differ ----------------
#: runs pooled at the within-run level, 10 final episodes each: 2, the default's first wave (4), its later looks
POOLED_RUNS = (2, 4, 7, 12)
EPISODES = 10


def pooled_shares(rng: np.random.Generator, sims: int, runs: int) -> tuple[np.ndarray, np.ndarray]:
    """(sims, runs * EPISODES) episode shares, run after run as picker.stats.claims pools them, and each draw's target: the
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
    assert cov == pytest.approx({4: 0.71, 12: 0.59}[runs])  # the figures picker/stats/intervals.py quotes
