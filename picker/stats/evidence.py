"""Evidence for a claim at one level, and how many runs (or episodes) would decide it.

Two levels of evidence, each with its own interval and verdict (claims.csv ``level``):

- **across runs**: one number per run (seed); a t interval over seeds. This is what a claim about
  the method needs: it includes seed-to-seed variation.
- **within run**: the episodes of a run's final evaluation (pooled when there are several runs),
  or the mean/std/n of its last curve point for sources that only publish curves (the original
  Picker CSVs); a t interval over episodes. It says nothing about seed-to-seed variation: it
  tells whether *this* trained picker (or these) did better than the bound on fresh episodes.

Every function here works on :class:`Sample` (mean, sd with ddof=1, n), so raw values and published
summaries go through the same formulas.

The number it would take (:func:`n_needed`) assumes the observed spread stays as observed and asks
for the smallest n at which the interval's half-width falls below the distance between the estimate
and the bound. One sample (``n`` runs or episodes)::

    half_width(n) = t_{1 - alpha/2, n - 1} * s / sqrt(n)

Two samples with ``n`` in each (Welch, Welch-Satterthwaite degrees of freedom)::

    half_width(n) = t_{1 - alpha/2, df} * sqrt((s_a^2 + s_b^2) / n),
    df = (n - 1) (s_a^2 + s_b^2)^2 / (s_a^4 + s_b^4)

Worked example (95%): estimate 1 above its bound, s = 2. n = 17: t_{16} = 2.120, 2.120 * 2 / sqrt(17)
= 1.028 >= 1; n = 18: t_{17} = 2.110, 2.110 * 2 / sqrt(18) = 0.995 < 1, so 18 runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

ACROSS = "across runs"
WITHIN = "within run"


@dataclass(frozen=True)
class Sample:
    """Summary of one sample: ``mean``, ``sd`` (ddof=1; NaN for n < 2) and ``n``."""

    mean: float
    sd: float
    n: int

    @classmethod
    def of(cls, values: Sequence[float] | np.ndarray) -> "Sample":
        """The sample of ``values`` (n,)."""
        a = np.asarray(values, dtype=np.float64).reshape(-1)
        if a.size == 0:
            raise ValueError("a sample needs at least one value")
        return cls(float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else math.nan, int(a.size))

    @classmethod
    def from_point(cls, mean: float, std_ddof0: float, n: int) -> "Sample":
        """A published point: ``mean`` and ``std`` (ddof=0, as SB3 and the original code compute it) over n episodes."""
        if n < 1:
            raise ValueError(f"a point over n={n} episodes has no sample")
        sd = float(std_ddof0) * math.sqrt(n / (n - 1)) if n > 1 else math.nan
        return cls(float(mean), sd, int(n))

    @classmethod
    def pooled(cls, samples: Iterable["Sample"]) -> "Sample":
        """The sample of all values of ``samples`` together (exact from their summaries)."""
        parts = list(samples)
        if not parts:
            raise ValueError("nothing to pool")
        n = sum(p.n for p in parts)
        mean = sum(p.n * p.mean for p in parts) / n
        if n < 2:
            return cls(mean, math.nan, n)
        squares = sum((p.n - 1) * (p.sd ** 2 if p.n > 1 else 0.0) + p.n * (p.mean - mean) ** 2 for p in parts)
        return cls(float(mean), float(math.sqrt(squares / (n - 1))), int(n))

    def affine(self, offset: float, scale: float = 1.0) -> "Sample":
        """The sample of ``(x - offset) * scale``."""
        return Sample((self.mean - offset) * scale, self.sd * abs(scale), self.n)


def t_quantile(confidence: float, df: float) -> float:
    """t_{1 - alpha/2, df} of a two-sided interval of coverage ``confidence``."""
    return float(sps.t.ppf(0.5 + confidence / 2, df=df))


def half_width(sd: float, n: int, confidence: float = 0.95) -> float:
    """Half-width of the t interval of a mean: ``t_{1 - alpha/2, n - 1} * sd / sqrt(n)``; NaN for n < 2."""
    if n < 2 or not np.isfinite(sd):
        return math.nan
    return t_quantile(confidence, n - 1) * sd / math.sqrt(n)


def welch_half_width(sd_a: float, sd_b: float, n: int, confidence: float = 0.95) -> float:
    """Half-width of the Welch interval of a difference of means with ``n`` in each sample (module docstring)."""
    if n < 2 or not (np.isfinite(sd_a) and np.isfinite(sd_b)):
        return math.nan
    va, vb = sd_a ** 2, sd_b ** 2
    if va + vb == 0:
        return 0.0
    df = (n - 1) * (va + vb) ** 2 / (va ** 2 + vb ** 2)
    return t_quantile(confidence, df) * math.sqrt((va + vb) / n)


def interval(sample: Sample, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided t interval of the mean; (nan, nan) without a spread estimate (n < 2); (mean, mean) for sd 0."""
    if sample.n < 2 or not np.isfinite(sample.sd):
        return math.nan, math.nan
    h = half_width(sample.sd, sample.n, confidence) if sample.sd > 0 else 0.0
    return sample.mean - h, sample.mean + h


def welch(a: Sample, b: Sample, confidence: float = 0.95) -> tuple[float, float, float]:
    """(mean_a - mean_b, low, high): Welch's interval of the difference; NaN bounds if either n < 2."""
    diff = a.mean - b.mean
    if a.n < 2 or b.n < 2 or not (np.isfinite(a.sd) and np.isfinite(b.sd)):
        return diff, math.nan, math.nan
    va, vb = a.sd ** 2 / a.n, b.sd ** 2 / b.n
    if va + vb == 0:
        return diff, diff, diff
    df = (va + vb) ** 2 / (va ** 2 / (a.n - 1) + vb ** 2 / (b.n - 1))
    h = t_quantile(confidence, df) * math.sqrt(va + vb)
    return diff, diff - h, diff + h


def n_needed(margin: float, half_width_at: Callable[[int], float], max_n: int) -> int | None:
    """Smallest n in 2..max_n with ``half_width_at(n) < margin``; None if there is none (or margin <= 0).

    ``half_width_at`` must not increase with n (true of both half-widths above: the t quantile and
    1/sqrt(n) both fall), so a bisection finds it.
    """
    if not (np.isfinite(margin) and margin > 0) or max_n < 2:
        return None
    last = half_width_at(max_n)
    if not np.isfinite(last) or last >= margin:
        return None
    low, high = 2, max_n  # half_width_at(high) < margin holds throughout
    while low < high:
        mid = (low + high) // 2
        if half_width_at(mid) < margin:
            high = mid
        else:
            low = mid + 1
    return low
