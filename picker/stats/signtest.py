"""What most runs do: the exact sign test, at one look or group-sequential over the audit's planned looks.

Every headline verdict of claims.csv asks a question about *runs*: "is the fraction of runs beyond the
bound above one half?" (theta = P(a run lands strictly beyond the bound); ties at the bound count as not
beyond). ``k`` of ``n`` independent runs beyond the bound is Binomial(n, theta) whatever the distribution of
the returns or shares, so the tests here are exact for every shape at every n: minority collapses, long
tails and ties change theta, never the test's error rate.

- One look (a fixed design): supported when P(Bin(n, 1/2) >= k) <= alpha (the one-sided exact sign test,
  equivalently the one-sided Clopper-Pearson lower bound above 1/2); not supported when the count of runs
  *not* beyond passes the same test. For any truth at most one of the two verdicts is wrong, so the
  probability of a wrong verdict is at most alpha = 1 - confidence.
- Several looks (the sequential audit adds seeds in waves and may stop at any look): a boundary fixed in
  advance whose exact probability of ever crossing under theta = 1/2 is at most alpha (:func:`boundary`, by
  dynamic programming over the binomial paths); it spends alpha as early as it can, so agreeing runs decide
  at the first look where agreement is rare enough.
  Crossing is an increasing event in the runs' outcomes, so theta = 1/2 is the least favourable null.
  Stopping early (a decided claim, the CPU cap) only lowers the error. This is the construction of
  AdaStop (Mathieu et al., TMLR 2024): boundaries fixed in advance from the exact null distribution of the
  statistic at each interim look, family-wise over looks; here the statistic is a count, whose null
  distribution is known exactly, instead of a permutation distribution.
- Several parts (a claim over terms or members): supported only if every part is, each at alpha (an
  intersection-union test, Berger 1982: no correction needed); not supported if any part is, each part at
  alpha / parts (Bonferroni, which is also Holm's first step: the claim's verdict is the same under Holm).

References: Clopper & Pearson, Biometrika 1934; Berger, Technometrics 1982;
Holm, Scand. J. Statist. 1979; Lan & DeMets, Biometrika 1983 (alpha spending); Mathieu et al., "AdaStop", TMLR 2024.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import stats as sps

#: relative slack when comparing probabilities computed in floating point
_EPS = 1e-12


def tail(n: int, c: int) -> float:
    """P(Bin(n, 1/2) >= c): the one-sided exact sign test's p-value of c runs of n beyond the bound."""
    if c <= 0:
        return 1.0
    if c > n:
        return 0.0
    return float(sps.binom.sf(c - 1, n, 0.5))


def crossing_probability(looks: tuple[int, ...], counts: tuple[int | None, ...]) -> float:
    """P under theta = 1/2 that the count of runs beyond reaches ``counts[j]`` at some look ``looks[j]``.

    ``looks``: increasing cumulative numbers of runs; ``counts[j]`` None where look j cannot decide. Exact
    dynamic programming over the distribution of the count among the paths that have not crossed yet."""
    alive = np.array([1.0])  # P(count = i, not crossed) after the runs of the previous look
    done, crossed = 0, 0.0
    for n, c in zip(looks, counts):
        step = n - done
        if step < 0:
            raise ValueError(f"looks {looks}: the numbers of runs must increase")
        alive = np.convolve(alive, sps.binom.pmf(np.arange(step + 1), step, 0.5)) if step else alive
        done = n
        if c is not None and c <= n:
            crossed += float(alive[c:].sum())
            alive[c:] = 0.0
    return crossed


@lru_cache(maxsize=256)
def boundary(looks: tuple[int, ...], alpha: float) -> dict[int, int | None]:
    """Exact group-sequential boundary: {n: the count of runs beyond that decides at look n, None if n runs cannot}.

    Spends alpha as early as it can: at each planned look, in order, the smallest count that keeps the exact
    probability of ever crossing under theta = 1/2 (:func:`crossing_probability`) at most ``alpha``. So runs
    that agree decide at the first look where agreement is rare enough, and later looks use what is left.
    Fixed by the looks and alpha alone, before any result is seen. One look: the exact one-sided sign test.
    Worked example: looks (5,), alpha 0.05: 5 of 5 (p = 1/32); looks (4, ..., 12), alpha 0.05: none at 4, then
    5 of 5, 6 of 6, 7 of 7, 8 of 8, 8 of 9, ... (tests/stats/test_signtest.py)."""
    looks = tuple(sorted(set(int(n) for n in looks if n >= 1)))
    counts: list[int | None] = []
    for j, n in enumerate(looks):
        chosen = None
        for c in range(1, n + 1):
            if crossing_probability(looks[: j + 1], tuple(counts) + (c,)) <= alpha * (1 + _EPS):
                chosen = c
                break
        counts.append(chosen)
    return dict(zip(looks, counts))


@dataclass(frozen=True)
class SignVerdict:
    """The sign test's verdict on ``k`` of ``n`` runs beyond the bound.

    ``need_for`` / ``need_against``: the counts of runs beyond / not beyond that decide at this n (None: this
    n cannot decide that way); ``p_for`` / ``p_against``: the one-look p-values, for the record."""

    k: int
    n: int
    verdict: str
    need_for: int | None
    need_against: int | None
    p_for: float
    p_against: float


def _looks_with(looks: tuple[int, ...], n: int) -> tuple[int, ...]:
    """The planned looks up to ``n`` with ``n`` among them (a fixed design: ``n`` alone)."""
    return tuple(sorted({m for m in looks if m <= n} | {n})) if looks else (n,)


def sign_verdict(k: int, n: int, alpha: float, parts: int = 1, looks: tuple[int, ...] = ()) -> SignVerdict:
    """Supported if ``k`` of ``n`` runs beyond reach the boundary at ``alpha``; not supported if the ``n - k``
    runs not beyond reach it at ``alpha / parts``; else inconclusive. ``looks``: the audit's planned looks (the
    boundary is the group-sequential one over them); () for a fixed design."""
    if not 0 <= k <= n:
        raise ValueError(f"k={k} runs beyond of n={n}: k must lie in 0..n")
    if n == 0:
        return SignVerdict(0, 0, "inconclusive", None, None, 1.0, 1.0)
    schedule = _looks_with(looks, n)
    need_for = boundary(schedule, alpha)[n]
    need_against = boundary(schedule, alpha / max(parts, 1))[n]
    if need_for is not None and k >= need_for:
        verdict = "supported"
    elif need_against is not None and n - k >= need_against:
        verdict = "not supported"
    else:
        verdict = "inconclusive"
    return SignVerdict(k, n, verdict, need_for, need_against, tail(n, k), tail(n, n - k))


def agreeing_needed(k: int, n: int, alpha: float, parts: int = 1, looks: tuple[int, ...] = (),
                    max_n: int = 100) -> tuple[int, str] | None:
    """(total runs, side) at which the verdict would be reached if every further run agreed with the majority so
    far; None if the runs split evenly, or no n <= ``max_n`` (a planned look, in a sequential audit) would.

    "What would decide it" for a sign-test row: ``n' - n`` more agreeing seeds."""
    if n == 0 or 2 * k == n:
        return None
    side = "supported" if 2 * k > n else "not supported"
    candidates = [m for m in looks if n < m <= max_n] if looks else range(n + 1, max_n + 1)
    for m in candidates:
        schedule = _looks_with(looks, m)
        if side == "supported":
            need = boundary(schedule, alpha)[m]
            if need is not None and k + (m - n) >= need:
                return m, side
        else:
            need = boundary(schedule, alpha / max(parts, 1))[m]
            if need is not None and (n - k) + (m - n) >= need:
                return m, side
    return None


def fraction_interval(k: int, n: int, alpha_low: float, alpha_high: float) -> tuple[float, float]:
    """One-sided Clopper-Pearson bounds of the fraction of runs beyond: (lower at ``alpha_low``, upper at
    ``alpha_high``). Descriptive beside the sign test: at one look, lower > 1/2 exactly when the test at
    ``alpha_low`` says supported. (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    low = 0.0 if k == 0 else float(sps.beta.ppf(alpha_low, k, n - k + 1))
    high = 1.0 if k == n else float(sps.beta.ppf(1 - alpha_high, k + 1, n - k))
    return low, high


def count_beyond_from_moments(mean: float, std: float, n: int, bound: float, above: bool) -> int:
    """The fewest of ``n`` values with this ``mean`` and population ``std`` (ddof 0) that lie strictly beyond
    ``bound`` (above it if ``above``): for a source that publishes only a point's mean, std and n.

    Cantelli's inequality holds for the empirical distribution of the values themselves: the fraction at or
    below mean - t is at most std^2 / (std^2 + t^2) for t > 0. So at least n - floor(n std^2 / (std^2 + t^2))
    values are beyond a bound t below the mean (t the distance to the bound on the claim's side); 0 if the mean
    is not beyond the bound. Exact, no shape assumed: a count the values must have."""
    t = (mean - bound) if above else (bound - mean)
    if not (math.isfinite(t) and t > 0 and n > 0):
        return 0
    if std <= 0:
        return int(n)
    at_most_not_beyond = math.floor(n * std ** 2 / (std ** 2 + t ** 2) + _EPS)
    return int(n - at_most_not_beyond)
