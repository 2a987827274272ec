"""A claim's parts and their verdicts: the bound a claim names, one part's verdict, and what would decide an
open claim. A claim over several parts is supported only if every part is, not supported if any part is."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from picker.stats.evidence import n_needed
from picker.stats.intervals import NO_MEAN, SIGN, SIGN_SEQ, T, Method


def side_verdict(low: float, high: float, bound: float, above: bool) -> str:
    """``supported`` if [low, high] is wholly above (``above``) / below the bound, ``not supported`` if wholly on the other side."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return "inconclusive"
    if (above and low > bound) or (not above and high < bound):
        return "supported"
    if (above and high <= bound) or (not above and low >= bound):
        return "not supported"
    return "inconclusive"


def combine(verdicts: list[str]) -> str:
    """All parts supported -> supported; any part not supported -> not supported; else inconclusive."""
    if verdicts and all(v == "supported" for v in verdicts):
        return "supported"
    if any(v == "not supported" for v in verdicts):
        return "not supported"
    return "inconclusive"


@dataclass(frozen=True)
class Bound:
    """The side a claim names: ``above`` low, ``below`` high, or ``within`` [low, high]."""

    kind: str
    low: float = math.nan
    high: float = math.nan

    def verdict(self, lo: float, hi: float) -> str:
        if self.kind == "above":
            return side_verdict(lo, hi, self.low, True)
        if self.kind == "below":
            return side_verdict(lo, hi, self.high, False)
        return combine([side_verdict(lo, hi, self.low, True), side_verdict(lo, hi, self.high, False)])

    def margin(self, estimate: float) -> tuple[float, bool]:
        """(distance from ``estimate`` to the bound that would decide it, whether it is on the claim's side)."""
        if self.kind == "above":
            return abs(estimate - self.low), estimate > self.low
        if self.kind == "below":
            return abs(estimate - self.high), estimate < self.high
        if self.low < estimate < self.high:
            return min(estimate - self.low, self.high - estimate), True
        return (self.low - estimate if estimate <= self.low else estimate - self.high), False


#: the typical-run rows' bound: most runs (a fraction above one half) are beyond the claim's bound
MOST = Bound("above", low=0.5)


@dataclass(frozen=True)
class Part:
    """One part of a claim at one level (a picking term, or the claim's single comparison).

    ``verdict`` already accounts for ``method`` being valid at ``n``; ``needed`` is the smallest n at which
    the part would be decided (a valid method and an interval clear of the bound at the observed spread),
    None when no affordable n would."""

    label: str
    estimate: float
    lo: float
    hi: float
    n: int
    verdict: str
    margin: float
    favourable: bool
    needed: int | None
    has_spread: bool
    method: Method = T
    bound: Bound = Bound("above", low=0.0)
    #: a typical-run part's mean of the values it counts (the estimate beside the fraction beyond)
    value_mean: float = math.nan
    #: what would decide an open part, where the n-based words do not apply (a published point's moments)
    words: str = ""

    @property
    def valid(self) -> bool:
        return self.method.valid_at(self.n)


def judge(label: str, estimate: float, lo: float, hi: float, n: int, bound: Bound,
          half_at: Callable[[int], float] | None, max_n: int, method: Method = T,
          needed_at: Callable[[], int | None] | None = None) -> Part:
    """A part's verdict and the n that would decide it.

    The verdict is the bound's on [lo, hi] only if ``method`` is valid at n, else inconclusive. The n: for t
    and Welch the smallest n at which an interval of the observed spread (``half_at(n)``) would clear the
    bound, and at least the method's ``valid_from``; for a method without a closed-form half-width,
    ``needed_at()`` (the betting interval of the observed values, repeated)."""
    margin, favourable = bound.margin(estimate)
    valid = method.valid_at(n)
    if needed_at is not None:  # one value says nothing of the spread to extrapolate from, whatever its interval
        has_spread = n >= 2 and np.isfinite(lo) and np.isfinite(hi)
        needed = needed_at() if has_spread else None
    else:
        has_spread = half_at is not None and np.isfinite(half_at(max(n, 2)))
        needed = n_needed(margin, half_at, max_n) if has_spread else None
    if needed is not None:
        needed = max(needed, method.valid_from)
        if needed > max_n:
            needed = None
    verdict = bound.verdict(lo, hi) if valid else "inconclusive"
    return Part(label, float(estimate), float(lo), float(hi), int(n), verdict, float(margin),
                bool(favourable), needed, bool(has_spread), method, bound)


def deciding(parts: list[Part]) -> Part | None:
    """The part a claim's verdict rests on: the first part not supported; if all are supported, the one closest
    to its bound; if undecided, the undecided part closest to its bound (invalid-at-n parts first)."""
    if not parts:
        return None
    verdict = combine([p.verdict for p in parts])
    if verdict == "not supported":
        return next(p for p in parts if p.verdict == "not supported")
    if verdict == "supported":
        return min(parts, key=lambda p: p.margin)
    open_parts = [p for p in parts if p.verdict == "inconclusive"]
    invalid = [p for p in open_parts if not p.valid]
    return min(invalid or open_parts, key=lambda p: (p.margin if p.favourable else -p.margin))


def _too_few(parts: list[Part], unit: str) -> str:
    invalid = [p for p in parts if not p.valid]
    if not invalid:
        return ""
    p = min(invalid, key=lambda q: q.n)
    return (f"{p.n} {unit} is too few for a valid interval of this quantity ({p.method.name} is valid from "
            f"{p.method.valid_from})")


def what_decides(parts: list[Part], unit: str, max_n: int) -> tuple[float, str]:
    """(n_needed, words) beside an inconclusive claim: when the claim would be decided at the observed spread.

    A claim is not supported as soon as one part is, so a part on the wrong side decides it at its own n;
    otherwise every part must clear its bound, at the largest n among them. Parts whose method is not valid
    at their n say so first: "<n> seeds is too few for a valid interval of this quantity (...); needs >= <m>"."""
    verdict = combine([p.verdict for p in parts])
    if verdict != "inconclusive":
        return math.nan, ""
    if not parts:
        return math.nan, "no data for this claim"
    if all(p.method is NO_MEAN for p in parts):
        return math.nan, (f"no valid interval for the mean at n = {min(p.n for p in parts)} (returns are unbounded); "
                          f"the typical-run row decides")
    if all(p.method in (SIGN, SIGN_SEQ) for p in parts):
        return sign_what_decides(parts, unit)
    too_few = _too_few(parts, unit)
    if not all(p.has_spread for p in parts):
        if unit == "seeds":
            return math.nan, "one run per configuration: no spread across seeds to extrapolate from; needs >= 2 seeds"
        return math.nan, "no spread over episodes recorded: the source gives no per-episode spread for this quantity"

    def said(n: int, side: str) -> str:
        if too_few:
            return f"inconclusive: {too_few}; needs >= {n} {unit} ({side} at the observed spread)"
        return f"{n} {unit} would decide it ({side}) at the observed spread"

    def unaffordable(closest: Part) -> str:
        words = (f"no affordable number of {unit} (<= {max_n}) decides this; the effect is within "
                 f"{closest.margin:.3g} of the bound ({closest.label})")
        return f"inconclusive: {too_few}; {words}" if too_few else words

    against = [p for p in parts if not p.favourable]
    if against:
        deciding_against = [p for p in against if p.needed is not None]
        if deciding_against:
            n = min(p.needed for p in deciding_against)
            return float(n), said(n, "not supported")
        return math.nan, unaffordable(min(against, key=lambda p: p.margin))
    if all(p.needed is not None for p in parts):
        n = max(p.needed for p in parts)
        return float(n), said(n, "supported")
    return math.nan, unaffordable(min((p for p in parts if p.needed is None), key=lambda p: p.margin))


def sign_what_decides(parts: list[Part], unit: str) -> tuple[float, str]:
    """(total n, words) beside an open sign-test claim: how many more agreeing seeds (or episodes) would decide it.

    A claim is not supported as soon as one part is, so the part whose majority is against the claim and needs
    the fewest decides that way; otherwise every part must reach its boundary, the largest n among them."""
    n_now = min(p.n for p in parts)
    said = [p.words for p in parts if p.words and p.verdict == "inconclusive"]
    if said:
        return math.nan, "; ".join(said)
    against = [p for p in parts if not p.favourable and p.needed is not None]
    if against:
        p = min(against, key=lambda q: q.needed)
        return float(p.needed), (f"+{p.needed - p.n} {unit} not beyond the bound ({p.label}) would decide it: "
                                 f"not supported at {p.needed}")
    if all(p.favourable and p.needed is not None for p in parts):
        n = max(p.needed for p in parts)
        return float(n), f"+{n - n_now} agreeing {unit} (beyond the bound) would decide it: supported at {n}"
    split = [p for p in parts if p.needed is None]
    p = min(split, key=lambda q: q.margin) if split else parts[0]
    beyond = f"{p.label}: {round(p.estimate * p.n)} of {p.n} beyond"
    if 2 * round(p.estimate * p.n) == p.n:
        return math.nan, f"the {unit} so far split evenly ({beyond}): no majority for further {unit} to agree with"
    return math.nan, (f"the {unit} so far lean one way ({beyond}), but no affordable number of {unit} agreeing "
                      f"with them reaches the boundary")
