"""The parts a claim's rows are judged on, from the values of one part: the exact sign test on the values beyond
the bound (what most runs do), the betting or Hoeffding interval of a mean of shares, the mean of returns as an
estimate only, and the counts a published point's mean, std and n allow."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np

from picker.stats.claims.verdicts import MOST, Bound, Part, judge
from picker.stats.evidence import ACROSS, WITHIN
from picker.stats.intervals import (BETTING, BETTING_CS, HOEFFDING, HOEFFDING_SEQ, NO_MEAN, SIGN, SIGN_SEQ, Method,
                                    betting_ci, betting_cs, betting_n_needed, bonferroni_level, hoeffding_half_width,
                                    hoeffding_interval)
from picker.stats.settings import Settings
from picker.stats.signtest import (agreeing_needed, count_beyond_from_moments, fraction_interval, sign_verdict,
                                   tail)


def affordable(s: Settings, level: str) -> int:
    """The most seeds (across runs) or episodes (within run) a "what would decide it" may ask for."""
    return s.affordable_seeds if level == ACROSS else s.affordable_episodes


def bounded_part(label: str, values: np.ndarray, bound: Bound, s: Settings, level: str,
                  bounds: tuple[float, float] = (0.0, 1.0), runs: int = 1) -> list[Part]:
    """The betting interval of a mean of values within ``bounds`` (selection shares): valid at every n. In a
    sequential audit the betting confidence sequence's row at this n: valid however the audit stops.

    ``runs`` > 1: the values are episodes pooled over that many runs, each run's with its own mean. The betting
    processes assume one common mean (fed one run's block after another, the sequence excludes the average),
    so these get Hoeffding's interval, which needs only independence: Bonferroni over the planned looks in a
    sequential audit."""
    if values.size == 0:
        return []
    sequential = bool(s.looks)
    max_n = affordable(s, level)
    if runs > 1:
        level_h = bonferroni_level(s.confidence, s.looks_valid(HOEFFDING.valid_from, int(values.size)))
        lo, hi = hoeffding_interval(values, bounds, level_h)
        return [judge(label, float(values.mean()), lo, hi, int(values.size), bound,
                      lambda n: hoeffding_half_width(n, bounds, level_h), max_n, HOEFFDING_SEQ if sequential else HOEFFDING)]
    lo, hi = betting_cs(values, bounds, s.confidence)[-1] if sequential else betting_ci(values, bounds, s.confidence)

    def needed() -> int | None:
        return betting_n_needed(values, bounds, lambda a, b: bound.verdict(a, b) != "inconclusive", max_n,
                                s.confidence, sequence=sequential)

    return [judge(label, float(values.mean()), lo, hi, int(values.size), bound, None, max_n,
                  BETTING_CS if sequential else BETTING, needed)]


def mean_parts(label: str, values: np.ndarray, bound: Bound) -> list[Part]:
    """The mean of returns (or of a ratio or difference of returns) as an estimate only: no valid interval exists
    for the mean of unbounded values at these n (:data:`picker.stats.intervals.NO_MEAN`), so the part is never decided."""
    if values.size == 0:
        return []
    mean = float(values.mean())
    margin, favourable = bound.margin(mean)
    return [Part(label, mean, math.nan, math.nan, int(values.size), "inconclusive", float(margin), bool(favourable),
                 None, False, NO_MEAN, bound)]


def beyond(values: np.ndarray, bound: Bound) -> np.ndarray:
    """Which values lie strictly on the claim's side of ``bound`` (a value at the bound is not beyond it)."""
    if bound.kind == "above":
        return values > bound.low
    if bound.kind == "below":
        return values < bound.high
    return (values > bound.low) & (values < bound.high)


@lru_cache(maxsize=4096)
def sign_counts(k_low: int, k_high: int, n: int, alpha: float, parts: int, looks: tuple[int, ...],
                max_n: int) -> tuple[str, float, float, int | None, bool]:
    """(verdict, lower, upper, n that would decide, favourable) of the sign test for a count of values beyond the
    bound known to lie in [k_low, k_high] of n (exact counts: k_low = k_high): supported only if k_low reaches
    the boundary, not supported only if n - k_high does. The interval is the one-sided Clopper-Pearson pair at the
    boundary's own levels, so lower > 1/2 exactly when supported and upper < 1/2 exactly when not supported.
    A function of counts alone, so cached: the claims sequence and the coverage suite meet the same counts often."""
    up = sign_verdict(k_low, n, alpha, parts, looks)
    down = sign_verdict(k_high, n, alpha, parts, looks)
    verdict = ("supported" if up.verdict == "supported" else
               "not supported" if down.verdict == "not supported" else "inconclusive")
    slack = 1 + 1e-9
    level_for = tail(n, up.need_for) * slack if up.need_for is not None else tail(n, n) / slack
    level_against = tail(n, down.need_against) * slack if down.need_against is not None else tail(n, n) / slack
    lo, _ = fraction_interval(k_low, n, level_for, level_against)
    _, hi = fraction_interval(k_high, n, level_for, level_against)
    favourable = k_low + k_high > n
    needed = None
    if verdict == "inconclusive" and k_low == k_high:
        found = agreeing_needed(k_low, n, alpha, parts, looks, max_n)
        if found is not None:
            needed, favourable = found[0], found[1] == "supported"
    return verdict, float(lo), float(hi), needed, bool(favourable)


def sign_from_counts(label: str, k_low: int, k_high: int, n: int, s: Settings, parts: int, looks: tuple[int, ...],
                      max_n: int, method: Method) -> Part:
    """The sign test's part for k_low..k_high of n values beyond the bound (:func:`sign_counts`)."""
    verdict, lo, hi, needed, favourable = sign_counts(k_low, k_high, n, 1 - s.confidence, parts, tuple(looks), max_n)
    estimate = (k_low + k_high) / 2 / n
    return Part(label, float(estimate), lo, hi, int(n), verdict, abs(estimate - 0.5), favourable, needed, True,
                method, MOST)


def sign_parts(label: str, values: np.ndarray, bound: Bound, s: Settings, parts: int, level: str = ACROSS) -> list[Part]:
    """Whether most runs (across runs: one value per seed, seeds in order) or most episodes of one run (within
    run) are beyond ``bound``: the exact sign test (:mod:`picker.stats.signtest`); group-sequential over the audit's looks
    across runs. Episodes pooled over several runs, whose rates of landing beyond differ, get Hoeffding's
    interval on the indicators instead (valid for independent values with different means)."""
    if values.size == 0:
        return []
    hits = beyond(values, bound)
    k, n = int(hits.sum()), int(hits.size)
    if level == ACROSS:
        part = sign_from_counts(label, k, k, n, s, parts, s.looks, s.affordable_seeds, SIGN_SEQ if s.looks else SIGN)
    else:
        part = sign_from_counts(label, k, k, n, s, parts, (), s.affordable_episodes, SIGN)
    return [replace(part, value_mean=float(values.mean()))]


def pooled_sign_parts(label: str, values: np.ndarray, runs: int, bound: Bound, s: Settings, parts: int) -> list[Part]:
    """Within run, episodes of ``runs`` runs pooled: one run's are the exact sign test's; several runs' get
    Hoeffding's interval on the fraction beyond (at 1 - 2 alpha / parts, so each verdict errs at most alpha)."""
    if runs <= 1:
        return sign_parts(label, values, bound, s, parts, WITHIN)
    if values.size == 0:
        return []
    hits = beyond(values, bound).astype(np.float64)
    level = replace(s, confidence=1 - 2 * (1 - s.confidence) / max(parts, 1))
    return [replace(p, value_mean=float(values.mean())) for p in bounded_part(label, hits, MOST, level, WITHIN, runs=runs)]


def count_bounds(mean: float, std: float, n: int, bound: Bound) -> tuple[int, int]:
    """(fewest, most) of n values with this mean and population std that can lie strictly beyond ``bound``
    (:func:`picker.stats.signtest.count_beyond_from_moments`, Cantelli on the values' own distribution)."""
    if bound.kind in ("above", "below"):
        edge = bound.low if bound.kind == "above" else bound.high
        above = bound.kind == "above"
        low = count_beyond_from_moments(mean, std, n, edge, above)
        high = n - count_beyond_from_moments(mean, std, n, edge, not above)
        return low, high
    outside_low = n - count_beyond_from_moments(mean, std, n, bound.low, True)  # at most this many at or below low
    outside_high = n - count_beyond_from_moments(mean, std, n, bound.high, False)  # at or above high
    low = max(0, n - outside_low - outside_high)
    surely_out = max(count_beyond_from_moments(mean, std, n, bound.low, False),
                     count_beyond_from_moments(mean, std, n, bound.high, True))
    return low, n - surely_out


def moments_parts(label: str, moments: list[tuple[float, float, int]], bound: Bound, s: Settings,
                   parts: int) -> list[Part]:
    """One run's episodes known only by their mean, std and n (a published curve point): the sign test on the
    range of counts beyond the bound those moments allow."""
    if len(moments) != 1:
        return []
    mean, std, n = moments[0]
    k_low, k_high = count_bounds(mean, std, n, bound)
    part = sign_from_counts(label, k_low, k_high, n, s, parts, (), s.affordable_episodes, SIGN)
    count = f"{k_low}" if k_low == k_high else f"{k_low}-{k_high}"
    words = (f"{label}: the published point (mean {mean:.4g}, std {std:.3g}, n = {n}) puts {count} of its {n} episodes "
             f"beyond the bound, too few to decide at alpha{f' / {parts}' if parts > 1 else ''}; its per-episode "
             f"returns, or more episodes, would")
    return [replace(part, value_mean=float(mean), words=words)]
