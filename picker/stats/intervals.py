"""Interval methods for the claims, each with what it assumes and the n from which it is valid.

Every claims row names the method behind its interval (:data:`METHODS`). A method is used for a
verdict only at an n at or above its ``valid_from``: the smallest n at which the coverage suite
(``tests/stats/test_coverage.py``) shows it covering at least nominal - 3 Monte Carlo standard
errors on every distribution shaped like picker results. Below that, the verdict is
"inconclusive: N runs is too few for a valid interval of this quantity; needs >= M".

- :func:`betting_ci` / :func:`betting_cs`: the mean of values with declared bounds (selection
  shares, condition match). Valid for *every* distribution on the bounds at *every* n; the price
  is width at small n. Waudby-Smith & Ramdas, "Estimating means of bounded random variables by
  betting", JRSS-B 2024, Sections 4-5 (hedged capital process, predictable plug-in bets).
- :func:`hoeffding_interval`: the mean of bounded values that need not share one mean: the within-run
  level's episodes pooled over several runs (each run's episodes have that run's own mean; the interval
  is for their average). The betting processes assume one common mean and, fed the runs one block after
  another, exclude the average (the coverage suite: the sequence covers 0.71 on 4 pooled runs, 0.59 on 12, for a
  promised 0.95).
  Hoeffding's bound needs only independence and the bounds. Hoeffding, JASA 1963, Theorem 2.
- :func:`clopper_pearson`: a fraction of runs (how many runs are beyond a bound). Exact binomial;
  valid at every n. Clopper & Pearson, Biometrika 1934.
- :func:`t_interval` / :func:`welch_interval`: means and differences of returns (unbounded). They assume the
  mean of runs is close to normal, and that fails on the shape picker seeds have: when 10% of seeds collapse,
  the calibrated t covers 0.64 at n = 10 (0.9^10 = 35% of 10-seed samples hold no failure, and then the interval
  sits wholly above the mean). No interval of the mean of unbounded values can hold for every shape at a fixed n
  (Bahadur & Savage 1956), so return claims are decided by what most runs do (:mod:`.signtest`), and the mean
  of returns is an estimate only (:data:`NO_MEAN`). These two stay to show why, in the coverage suite.

A floor no valid method escapes without assuming a shape: for values in [0, 1] that all equal 1,
the distribution with mass alpha^(1/n) at 1 and the rest at 0 is consistent with the data, so a
two-sided (1 - alpha) lower bound is at most (alpha/2)^(1/n). Clearing 0.9 with 95% takes n >= 36.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

from picker.stats.evidence import Sample, interval, welch

#: share of the requested alpha the t and Welch intervals spend: 0.6 * 0.05 = 0.03, a 97% quantile for 95%
T_ALPHA_SHARE = 0.6


def t_level(confidence: float, looks: int = 1) -> float:
    """The level whose t quantile a ``confidence`` interval of returns uses: 1 - 0.6 (1 - confidence) / looks
    (0.97 for 0.95 and one look).

    Why 0.6: skewed and bimodal returns make the plain t interval cover less than it says; spending 0.6 of alpha
    widens it toward what it says. Neither calibrated interval decides a verdict (:data:`T`, :data:`WELCH`).
    ``looks``: a sequential audit that may stop at any of ``looks`` planned looks spends alpha / looks at each
    (Bonferroni), so that every look's interval covers at once with probability >= ``confidence``."""
    return 1 - T_ALPHA_SHARE * (1 - confidence) / looks


def bonferroni_level(confidence: float, looks: int = 1) -> float:
    """1 - (1 - confidence) / looks: each look's level, so that all ``looks`` intervals cover at once."""
    return 1 - (1 - confidence) / looks


@dataclass(frozen=True)
class Method:
    """An interval method: its ``name`` (claims.csv ``method``), what it ``assumes`` and ``valid_from`` (n)."""

    name: str
    assumes: str
    valid_from: int
    reference: str

    def valid_at(self, n: int) -> bool:
        return n >= self.valid_from


BETTING = Method("betting CI", "independent runs with values within their declared bounds; no shape assumed", 1,
                 "Waudby-Smith & Ramdas 2024")
BETTING_CS = Method("betting CS", "independent runs with values within their declared bounds; no shape assumed; "
                    "valid at every number of runs at once (the audit may stop on what it sees)", 1,
                    "Waudby-Smith & Ramdas 2024")
HOEFFDING = Method("Hoeffding", "independent episodes with values within their declared bounds, pooled over runs "
                   "whose means may differ (the interval is for their average); no shape assumed", 1, "Hoeffding 1963")
HOEFFDING_SEQ = Method("Hoeffding (Bonferroni over looks)", f"{HOEFFDING.assumes}; alpha divided among the audit's "
                       "planned looks", 1, f"{HOEFFDING.reference}; Bonferroni over planned looks")
CLOPPER_PEARSON = Method("Clopper-Pearson", "independent runs; counts the runs beyond the bound (exact binomial)", 1,
                         "Clopper & Pearson 1934")
#: t and Welch intervals of a mean of returns: valid for no n on every shape the claims meet (the coverage suite:
#: 0.64 and 0.68 at n = 10 when 10% of seeds collapse), so no verdict rests on them; kept to show why
T = Method("t (calibrated)", "assumes the mean of runs is close to normal; fails when a minority of seeds collapse "
           "(covers 0.64 for 0.95 at n = 10 with 10% collapsed), so it decides nothing", 10 ** 9, "Student 1908")
WELCH = Method("Welch (calibrated)", "assumes each sample's mean is close to normal; fails when a minority of seeds "
               "collapse (0.68 at n = 10), so it decides nothing", 10 ** 9, "Welch 1947")
#: the headline rows' method (picker/stats/signtest.py): exact for every distribution at every n
SIGN = Method("sign test (exact)", "independent runs; counts the runs strictly beyond the bound (ties count as not beyond), "
              "so no shape is assumed; one-sided at alpha each way (at most one verdict can be wrong); a claim over "
              "parts is supported only if every part is (intersection-union), not supported if any part is at "
              "alpha / parts (Bonferroni, Holm's first step)", 1, "Clopper & Pearson 1934; Berger 1982; Holm 1979")
SIGN_SEQ = Method("sign test (exact, group-sequential)", f"{SIGN.assumes}; the boundary is fixed in advance over the "
                  "audit's planned looks, its exact probability of ever crossing at most alpha", 1,
                  f"{SIGN.reference}; Lan & DeMets 1983; as AdaStop (Mathieu et al. 2024)")
#: returns and their differences are unbounded: no interval of their mean passes the coverage suite on every shape
NO_MEAN = Method("no valid interval for the mean", "returns are unbounded: no interval of their mean holds on every "
                 "shape at these n (the calibrated t covers 0.64 at n = 10 when 10% of seeds collapse, 0.46 when 5% do; "
                 "tests/stats/test_coverage.py), so the mean is an estimate only and no verdict rests on it",
                 10 ** 9, "Bahadur & Savage 1956")
METHODS = {m.name: m for m in (BETTING, BETTING_CS, HOEFFDING, HOEFFDING_SEQ, CLOPPER_PEARSON, T, WELCH, SIGN, SIGN_SEQ,
                               NO_MEAN)}


def _check(x: Sequence[float] | np.ndarray, bounds: tuple[float, float]) -> np.ndarray:
    lo, hi = float(bounds[0]), float(bounds[1])
    if not hi > lo:
        raise ValueError(f"bounds {bounds}: the upper bound must exceed the lower")
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    outside = a[(a < lo - 1e-12) | (a > hi + 1e-12) | ~np.isfinite(a)]
    if outside.size:
        raise ValueError(f"values {outside[:5].tolist()} lie outside the declared bounds [{lo:g}, {hi:g}]")
    return np.clip((a - lo) / (hi - lo), 0.0, 1.0)


def _bets(z: np.ndarray, alpha: float, fixed_n: int | None) -> np.ndarray:
    """Predictable plug-in bets lambda_t (t = 1..n), each from z_1..z_{t-1} only (W-S & R 2024, eq. 26-27).

    mu_t = (1/2 + sum_{i<=t} z_i) / (t + 1), sigma2_t = (1/4 + sum_{i<=t} (z_i - mu_i)^2) / (t + 1);
    lambda_t = sqrt(2 log(2/alpha) / (sigma2_{t-1} t log(1 + t))) for a sequence, or
    sqrt(2 log(2/alpha) / (n sigma2_{t-1})) for an interval at a fixed n."""
    t = np.arange(1, z.size + 1, dtype=np.float64)
    mu = (0.5 + np.cumsum(z)) / (t + 1)
    sigma2 = (0.25 + np.cumsum((z - mu) ** 2)) / (t + 1)
    sigma2_before = np.concatenate([[0.25], sigma2[:-1]])
    scale = fixed_n if fixed_n is not None else t * np.log1p(t)
    return np.sqrt(2 * math.log(2 / alpha) / (scale * sigma2_before))


def capital(z: np.ndarray, m: np.ndarray, alpha: float, fixed_n: int | None = None, c: float = 0.75,
            theta: float = 0.5) -> np.ndarray:
    """Hedged capital K_t(m) for every t and every candidate mean: ``z`` (n,) in [0, 1], ``m`` (g,) in (0, 1).

    K_t(m) = max(theta K+_t(m), (1 - theta) K-_t(m)), K+_t = prod_{i<=t} (1 + min(lambda_i, c/m) (z_i - m)),
    K-_t = prod_{i<=t} (1 - min(lambda_i, c/(1-m)) (z_i - m)). Under the true mean both products are
    nonnegative martingales, so by Ville's inequality P(sup_t K_t >= 1/alpha) <= alpha. ``c`` = 3/4, the upper
    end of the range the paper recommends ([1/2, 3/4]): near a bound (shares close to 1) the truncation binds,
    and 3/4 clears 0.9 on all-perfect runs at 47 runs (the floor of any method is 36).
    Returns (n, g)."""
    lam = _bets(z, alpha, fixed_n)[:, None]
    m = np.asarray(m, dtype=np.float64)[None, :]
    dz = z[:, None] - m
    with np.errstate(divide="ignore"):
        up = np.cumsum(np.log1p(np.minimum(lam, c / m) * dz), axis=0)
        down = np.cumsum(np.log1p(-np.minimum(lam, c / (1 - m)) * dz), axis=0)
    return np.maximum(theta * np.exp(up), (1 - theta) * np.exp(down))


def _edges(reject, coarse: int = 201, fine: int = 501) -> tuple[float, float]:
    """The set {m in (0, 1) : not reject(m)} as (low, high): a coarse grid, then a fine grid between each edge's
    last kept and first rejected point. Each edge is moved outward to the first rejected fine point, so the
    reported interval contains the exact one (to within 1e-5 of [0, 1]) and never under-covers by rounding."""
    grid = np.linspace(0.0, 1.0, coarse)[1:-1]
    keep = ~reject(grid)
    if not keep.any():  # cannot happen for the hedged process (the sample mean is never rejected); be safe
        return math.nan, math.nan
    inside = np.flatnonzero(keep)
    i, j = inside[0], inside[-1]
    if i == 0:
        low = 0.0
    else:
        between = np.linspace(grid[i - 1], grid[i], fine)
        low = float(between[max(int(np.flatnonzero(~reject(between))[0]) - 1, 0)])
    if j == grid.size - 1:
        high = 1.0
    else:
        between = np.linspace(grid[j], grid[j + 1], fine)
        high = float(between[min(int(np.flatnonzero(~reject(between))[-1]) + 1, fine - 1)])
    return low, high


def betting_ci(x: Sequence[float] | np.ndarray, bounds: tuple[float, float] = (0.0, 1.0),
               confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided betting confidence interval for the mean of ``x`` (n,) whose values lie in ``bounds``.

    Method: the hedged capital process with bets tuned for this n (Waudby-Smith & Ramdas 2024,
    Theorem 3 and Section 5.1): {m : K_n(m) < 1 / alpha}. Assumes only independent values with a
    common mean, each within ``bounds``; valid at every n for every such distribution. The values
    are taken in the order given (seeds in order): the interval is deterministic.
    Returns (low, high) in the units of ``bounds``; (lo, hi) of the bounds for an empty sample."""
    z = _check(x, bounds)
    lo, hi = float(bounds[0]), float(bounds[1])
    if z.size == 0:
        return lo, hi
    alpha = 1 - confidence
    n = z.size
    low, high = _edges(lambda m: capital(z, m, alpha, fixed_n=n)[-1] >= 1 / alpha)
    return lo + (hi - lo) * low, lo + (hi - lo) * high


def betting_cs(x: Sequence[float] | np.ndarray, bounds: tuple[float, float] = (0.0, 1.0),
               confidence: float = 0.95) -> np.ndarray:
    """Betting confidence sequence for the mean: (n, 2), row t the interval after the first t + 1 values.

    Method: the hedged capital process with predictable plug-in bets for a sequence (Waudby-Smith
    & Ramdas 2024, Theorem 3, eq. 26), and the running intersection of its sets. Valid uniformly
    over t: P(the mean leaves some row) <= 1 - confidence, so seeds may be added in waves and the
    audit stopped on what it sees. Same assumptions as :func:`betting_ci`."""
    z = _check(x, bounds)
    lo, hi = float(bounds[0]), float(bounds[1])
    alpha = 1 - confidence
    grid = np.linspace(0.0, 1.0, 4001)[1:-1]
    # the sequence's bets do not depend on n, so one capital array serves every t; a mean once rejected stays out
    rejected = np.maximum.accumulate(capital(z, grid, alpha) >= 1 / alpha, axis=0)
    out = np.empty((z.size, 2))
    step = grid[1] - grid[0]
    for t, row in enumerate(~rejected):
        kept = np.flatnonzero(row)
        if kept.size == 0:
            out[t] = math.nan, math.nan
            continue
        # one grid step outward, so the reported interval contains the exact set
        out[t] = max(grid[kept[0]] - step, 0.0), min(grid[kept[-1]] + step, 1.0)
    return lo + (hi - lo) * out


def hoeffding_half_width(n: int, bounds: tuple[float, float] = (0.0, 1.0), confidence: float = 0.95) -> float:
    """Half-width of :func:`hoeffding_interval` at n values: (hi - lo) sqrt(log(2 / alpha) / (2 n))."""
    if n < 1:
        return math.inf
    return (float(bounds[1]) - float(bounds[0])) * math.sqrt(math.log(2 / (1 - confidence)) / (2 * n))


def hoeffding_interval(x: Sequence[float] | np.ndarray, bounds: tuple[float, float] = (0.0, 1.0),
                       confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided Hoeffding interval for the average of the means of independent values within ``bounds``.

    Method: Hoeffding's inequality, P(|mean - E mean| >= h) <= 2 exp(-2 n h^2 / (hi - lo)^2) for independent
    values in [lo, hi] (Hoeffding 1963, Theorem 2); it does not need the values to share one mean, so it holds
    for episodes pooled over runs whose means differ, in any order. The mean +- h, clipped to the bounds.
    Returns (lo, hi) of the bounds for an empty sample."""
    z = _check(x, bounds)
    lo, hi = float(bounds[0]), float(bounds[1])
    if z.size == 0:
        return lo, hi
    mean = lo + (hi - lo) * float(z.mean())
    h = hoeffding_half_width(z.size, bounds, confidence)
    return max(lo, mean - h), min(hi, mean + h)


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact two-sided binomial interval for a fraction from ``k`` successes in ``n`` runs (Clopper & Pearson 1934).

    Assumes independent runs; valid at every n (coverage >= nominal for every true fraction).
    Worked example: 6 of 6 runs, 95%: low = 0.025^(1/6) = 0.541. (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    if not 0 <= k <= n:
        raise ValueError(f"k={k} successes out of n={n} runs: k must lie in 0..n")
    ci = sps.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return float(ci.low), float(ci.high)


def t_interval(x: Sequence[float] | np.ndarray, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided t interval of the mean of ``x`` (n,): mean +- t_{1-alpha'/2, n-1} s / sqrt(n); NaN for n < 2.

    The quantile is taken at :func:`t_level` (``confidence`` 0.95: t_{0.985, n-1}). Assumes the mean of the
    values is close to normal: not used for verdicts (:data:`T`)."""
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    if a.size < 2:
        return math.nan, math.nan
    return interval(Sample.of(a), t_level(confidence))  # the claims' own formula (evidence.py), calibrated


def welch_interval(a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray,
                   confidence: float = 0.95) -> tuple[float, float]:
    """Welch's two-sided interval of mean(a) - mean(b), Welch-Satterthwaite df; NaN if either has n < 2.

    Quantile at :func:`t_level`, as :func:`t_interval`. Assumes each sample's mean is close to normal: not used
    for verdicts (:data:`WELCH`)."""
    a, b = np.asarray(a, dtype=np.float64).reshape(-1), np.asarray(b, dtype=np.float64).reshape(-1)
    if a.size < 2 or b.size < 2:
        return math.nan, math.nan
    _, low, high = welch(Sample.of(a), Sample.of(b), t_level(confidence))  # evidence.py's, calibrated
    return low, high


def betting_n_needed(x: Sequence[float] | np.ndarray, bounds: tuple[float, float], decided, max_n: int,
                     confidence: float = 0.95, sequence: bool = False) -> int | None:
    """Smallest n <= ``max_n`` at which the betting CI of ``x`` repeated in order up to n satisfies ``decided``.

    "What would decide it" for a bounded quantity: if further runs look like these, in the same order,
    how many runs until the interval clears the bound. ``decided(low, high) -> bool``. None if none does.
    ``sequence``: the betting confidence sequence's row at n instead (a sequential audit's interval)."""
    a = np.asarray(x, dtype=np.float64).reshape(-1)
    if a.size == 0:
        return None

    def at(n: int) -> bool:
        z = np.resize(a, n)
        return bool(decided(*(betting_cs(z, bounds, confidence)[-1] if sequence else betting_ci(z, bounds, confidence))))

    if not at(max_n):
        return None
    low, high = 1, max_n
    while low < high:  # the interval shrinks with n for a repeated pattern; a bisection finds the first n
        mid = (low + high) // 2
        if at(mid):
            high = mid
        else:
            low = mid + 1
    return low
