"""The paper's claims, each asked as what most runs do and decided by an exact method (claims.csv).

The paper reports one run per configuration, and each claim says what *a run* does. Several seeds answer
whether **most runs do it**: the headline row of every claim (``role`` typical, ``question`` in words, e.g.
"most runs beat ppo-mlp on the same episodes, at every term") counts the runs strictly beyond the claim's
bound and asks whether that fraction is above one half, by the exact sign test (:mod:`.signtest`). That holds
for every distribution at every n: a minority of collapsed seeds, a long tail or ties change the fraction,
never the test's error rate. ``supported`` if the count of runs beyond reaches the boundary, ``not supported``
if the count of runs not beyond does, else ``inconclusive``; each way one-sided at alpha = 1 - confidence (at
most one verdict can be wrong for any truth). In a sequential audit the boundary is group-sequential over the
planned looks. A claim over several parts (terms, members) is supported only if every part is (an
intersection-union test) and not supported if any part is at alpha / parts (Bonferroni, Holm's first step).

Comparisons are paired where the design pairs them: a picker of run seed s and its baselines of seed s share
their final-evaluation episodes, so C4, C6 and C8 take per seed the picker's score minus the member's, C7 the
twin variant's minus this one's, and C5 per seed the mean of its long-term runs minus the mean of its
synergy-range runs. Within run the same differences are taken episode by episode.

The mean stays beside the headline as the estimate (column ``mean``) and on rows of its own (``role`` claim):
a selection share's mean gets the betting interval (valid at every n for any distribution on [0, 1]; episodes
pooled over several runs, whose means differ, Hoeffding's); a return's mean gets none (``NO_MEAN``): returns are
unbounded, and the calibrated t interval covers 0.64 for 0.95 at 10 seeds when 10% of them collapse
(tests/stats/test_coverage.py), so no verdict rests on a mean of returns.

Levels (:mod:`.evidence`): *across runs* (one value per seed) and *within run* (the episodes of the final
evaluations: one run's take the same sign test, several runs' pooled take Hoeffding's interval on the fraction
beyond; a published curve point known only by its mean, std and n gives the range of counts beyond that
Cantelli's inequality allows). Each (claim, env, scenario, variant) has one ``headline`` row: the typical-run
row across runs wherever every configuration it uses has >= 2 seeds, within run otherwise.

Selection claims (C2, C3) are measured on two quantities: the *greedy share* (the final greedy evaluation:
what the trained picker chooses) and the *training share* (all training decisions, the paper's Figure 4
quantity, which includes epsilon-greedy exploration). The headline uses the greedy share wherever the source
has one. Training counts have no within-run interval: consecutive decisions are correlated.

Beside every open verdict, ``n_needed`` is the number of seeds (or episodes) at which the sign test would
decide if every further one agreed with the majority so far, and ``needed`` says it in words ("+2 agreeing
seeds (beyond the bound) would decide it: supported at 6"), or that the seeds split, or that the picker
curves still rise ("train longer"). For the shares' mean rows it is the betting interval's n at the observed
spread (:func:`.intervals.betting_n_needed`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

from picker.stats.collect import Collection
from picker.stats.evidence import ACROSS, WITHIN, n_needed
from picker.stats.intervals import (BETTING, BETTING_CS, HOEFFDING, HOEFFDING_SEQ, NO_MEAN, SIGN, SIGN_SEQ, T, Method,
                                    betting_ci, betting_cs, betting_n_needed, bonferroni_level, hoeffding_half_width,
                                    hoeffding_interval)
from picker.stats.signtest import (agreeing_needed, count_beyond_from_moments, fraction_interval, sign_verdict,
                                   tail)
from picker.stats.ingest import Run
from picker.stats.tables import COLUMNS, Settings, best_member, per_seed_shares, run_score, scenario_rewards

CLAIMS = {
    "C1": "The picker's return is within +-20% of its sub-policies' returns",
    "C2": "With picking term 1 the picker picks its sub-policies nearly evenly",
    "C3": "With picking term 6 the picker picks the best sub-policy more than 90% of the time when sub-policies differ",
    "C4": "With picking terms 3 to 9 the picker beats the best sub-policy when sub-policies are similar",
    "C5": "A picking term that is too long (> 10 steps) hurts the picker's return",
    "C6": "When the right sub-policy changes within an episode (the switching task), the picker beats every "
          "sub-policy alone and reaches at least 80% of the oracle that picks by the condition",
    "C7": "On the switching task a picker that cannot see the current observation (observe: reset) does worse "
          "than one that can",
    "C8": "Skills that are each incomplete (a front-lame and a hind-lame ant) together beat each alone on the healthy ant",
}
GREEDY, TRAINING = "greedy share", "training share"
ONE_RUN = "one run: says nothing about seed-to-seed variation"
NO_TRAIN_INTERVAL = ("no honest within-run interval from training counts: consecutive decisions share state and "
                     "Q-network, so they are not independent samples")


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
    at their n say so first: "4 seeds is too few for a valid interval of this quantity (...); needs >= 10"."""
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


# ---------------- a configuration's runs ----------------
def affordable(s: Settings, level: str) -> int:
    """The most seeds (across runs) or episodes (within run) a "what would decide it" may ask for."""
    return s.affordable_seeds if level == ACROSS else s.affordable_episodes


def score_quantity(runs: list[Run]) -> str:
    return "final return" if all(r.final_returns is not None for r in runs) else "last curve point return"


def random_decision_fraction(decisions: float) -> float:
    """Expected fraction of ``decisions`` training decisions drawn at random by the learner's epsilon schedule."""
    from picker.pickers.learner import PickerArgs, epsilon

    d = int(decisions)
    if d <= 0:
        return math.nan
    args = PickerArgs()
    return float(np.mean([epsilon(i, args) for i in range(d)]))


def training_decisions(run: Run) -> float:
    """All training decisions of a picker run (its last cumulative training block); NaN if not recorded."""
    if run.selections is None:
        return math.nan
    train = run.selections[run.selections.phase == "train"]
    if train.empty:
        return math.nan
    steps = train["step"].fillna(-1)
    return float(train[steps == steps.max()]["decisions"].sum(min_count=1))


def _mean_of(part: Part | None, measurement: float) -> float:
    """The estimate a row reports as ``mean``: a typical-run part's mean of its values, else the measurement."""
    return part.value_mean if part is not None and math.isfinite(part.value_mean) else measurement


@dataclass
class _Rows:
    rows: list[dict[str, Any]]
    s: Settings

    def add(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
            measurement: float, lo: float, hi: float, detail: str, note: str = "", runs_unit: str = "seeds",
            role: str = "claim", rising: str = "", question: str = "") -> None:
        """One ``role`` row (claim | typical) from ``parts``, showing the deciding part's interval, and with
        several parts one ``part`` row each. ``measurement``/``lo``/``hi`` are used only when there are no parts."""
        env, scenario, variant = key
        unit = runs_unit if level == ACROSS else "episodes"
        shown = deciding(parts)
        if shown is not None:
            measurement, lo, hi = shown.estimate, shown.lo, shown.hi
            if len(parts) > 1:
                detail += f"; the interval shown is {shown.label}'s, the part that decided the verdict"
        methods = list(dict.fromkeys(p.method for p in parts)) or ([shown.method] if shown else [])
        self._append(cid, key, level, quantity, parts, measurement, lo, hi, detail, note, unit, role,
                     shown.label if shown else "", methods, shown.bound if shown else None, rising, question,
                     _mean_of(shown, measurement))
        if len(parts) > 1:
            for p in parts:
                self._append(cid, key, level, quantity, [p], p.estimate, p.lo, p.hi,
                             f"part {p.label} of {cid} ({level}, {quantity})", "", unit, "part", p.label, [p.method],
                             p.bound, question=question, mean=_mean_of(p, p.estimate))

    def _append(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
                measurement: float, lo: float, hi: float, detail: str, note: str, unit: str, role: str, part: str,
                methods: list[Method], bound: Bound | None, rising: str = "", question: str = "",
                mean: float = math.nan) -> None:
        env, scenario, variant = key
        needed_n, needed = what_decides(parts, unit, affordable(self.s, level))
        if rising and parts and all(p.method is NO_MEAN for p in parts):
            rising = ""  # said on the typical row, which is the one that can be decided
        if rising and combine([p.verdict for p in parts]) == "inconclusive":
            needed = f"{rising}; {needed}" if needed else rising
        if note and not parts:
            needed = note
        elif note:
            needed = f"{note}; {needed}" if needed else note
        self.rows.append({"claim_id": cid, "claim": CLAIMS[cid], "scenario": scenario, "measurement": measurement,
                          "ci_low": lo, "ci_high": hi, "verdict": combine([p.verdict for p in parts]),
                          "detail": detail, "env": env, "variant": variant, "level": level, "quantity": quantity,
                          "n": min((p.n for p in parts), default=0), "unit": unit, "headline": False,
                          "n_needed": needed_n, "needed": needed, "role": role, "part": part,
                          "method": "; ".join(m.name for m in methods),
                          "assumes": "; ".join(f"{m.name}: {m.assumes}" for m in methods),
                          "bound_kind": bound.kind if bound else "", "bound_low": bound.low if bound else math.nan,
                          "bound_high": bound.high if bound else math.nan, "wave": 0,
                          "question": question or CLAIMS[cid], "mean": mean})


def _bounded_part(label: str, values: np.ndarray, bound: Bound, s: Settings, level: str,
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


def _mean_parts(label: str, values: np.ndarray, bound: Bound) -> list[Part]:
    """The mean of returns (or of a ratio or difference of returns) as an estimate only: no valid interval exists
    for the mean of unbounded values at these n (:data:`.intervals.NO_MEAN`), so the part is never decided."""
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


MOST = Bound("above", low=0.5)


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


def _sign_from_counts(label: str, k_low: int, k_high: int, n: int, s: Settings, parts: int, looks: tuple[int, ...],
                      max_n: int, method: Method) -> Part:
    """The sign test's part for k_low..k_high of n values beyond the bound (:func:`sign_counts`)."""
    verdict, lo, hi, needed, favourable = sign_counts(k_low, k_high, n, 1 - s.confidence, parts, tuple(looks), max_n)
    estimate = (k_low + k_high) / 2 / n
    return Part(label, float(estimate), lo, hi, int(n), verdict, abs(estimate - 0.5), favourable, needed, True,
                method, MOST)


def _sign_parts(label: str, values: np.ndarray, bound: Bound, s: Settings, parts: int, level: str = ACROSS) -> list[Part]:
    """Whether most runs (across runs: one value per seed, seeds in order) or most episodes of one run (within
    run) are beyond ``bound``: the exact sign test (:mod:`.signtest`); group-sequential over the audit's looks
    across runs. Episodes pooled over several runs, whose rates of landing beyond differ, get Hoeffding's
    interval on the indicators instead (valid for independent values with different means)."""
    if values.size == 0:
        return []
    hits = beyond(values, bound)
    k, n = int(hits.sum()), int(hits.size)
    if level == ACROSS:
        part = _sign_from_counts(label, k, k, n, s, parts, s.looks, s.affordable_seeds, SIGN_SEQ if s.looks else SIGN)
    else:
        part = _sign_from_counts(label, k, k, n, s, parts, (), s.affordable_episodes, SIGN)
    return [replace(part, value_mean=float(values.mean()))]


def _pooled_sign_parts(label: str, values: np.ndarray, runs: int, bound: Bound, s: Settings, parts: int) -> list[Part]:
    """Within run, episodes of ``runs`` runs pooled: one run's are the exact sign test's; several runs' get
    Hoeffding's interval on the fraction beyond (at 1 - 2 alpha / parts, so each verdict errs at most alpha)."""
    if runs <= 1:
        return _sign_parts(label, values, bound, s, parts, WITHIN)
    if values.size == 0:
        return []
    hits = beyond(values, bound).astype(np.float64)
    level = replace(s, confidence=1 - 2 * (1 - s.confidence) / max(parts, 1))
    return [replace(p, value_mean=float(values.mean())) for p in _bounded_part(label, hits, MOST, level, WITHIN, runs=runs)]


def count_bounds(mean: float, std: float, n: int, bound: Bound) -> tuple[int, int]:
    """(fewest, most) of n values with this mean and population std that can lie strictly beyond ``bound``
    (:func:`.signtest.count_beyond_from_moments`, Cantelli on the values' own distribution)."""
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


def _moments_parts(label: str, moments: list[tuple[float, float, int]], bound: Bound, s: Settings,
                   parts: int) -> list[Part]:
    """One run's episodes known only by their mean, std and n (a published curve point): the sign test on the
    range of counts beyond the bound those moments allow."""
    if len(moments) != 1:
        return []
    mean, std, n = moments[0]
    k_low, k_high = count_bounds(mean, std, n, bound)
    part = _sign_from_counts(label, k_low, k_high, n, s, parts, (), s.affordable_episodes, SIGN)
    count = f"{k_low}" if k_low == k_high else f"{k_low}-{k_high}"
    words = (f"{label}: the published point (mean {mean:.4g}, std {std:.3g}, n = {n}) puts {count} of its {n} episodes "
             f"beyond the bound, too few to decide at alpha{f' / {parts}' if parts > 1 else ''}; its per-episode "
             f"returns, or more episodes, would")
    return [replace(part, value_mean=float(mean), words=words)]


@dataclass(frozen=True)
class Values:
    """One part's values: ``seeds`` {seed: value} (across runs), ``episodes`` the per-episode values of the same
    runs pooled, paired by episode where two sides are compared, from ``runs`` runs (None where some run has
    none), and ``moments`` [(mean, std ddof 0, n)] for runs known only by a curve point's moments."""

    seeds: dict[int, float]
    episodes: np.ndarray | None
    runs: int
    moments: list[tuple[float, float, int]]

    def across(self) -> np.ndarray:
        return np.array([self.seeds[k] for k in sorted(self.seeds)], dtype=np.float64)


def _seeded(runs: list[Run]) -> dict[int, Run]:
    return {int(r.seed) if r.seed is not None else -1: r for r in runs}


def paired_values(a: list[list[Run]], b: list[list[Run]] | None = None, ref: float = 0.0, b_scale: float = 1.0,
                  shift: float = 0.0, scale: float = 1.0) -> Values:
    """shift + scale * (mean over the groups ``a`` - b_scale * (mean over the groups ``b``, or ``ref``)), per seed
    that every group has (a picker seed s and its baselines of seed s share their final-evaluation episodes),
    and per episode of those seeds, episode i with episode i."""
    groups = [_seeded(g) for g in a] + [_seeded(g) for g in (b or [])]
    na = len(a)
    common = sorted(set.intersection(*(set(g) for g in groups))) if groups else []

    def value(parts: list) -> Any:
        first = sum(parts[:na]) / na
        second = sum(parts[na:]) / (len(parts) - na) if b else ref
        return shift + scale * (first - b_scale * second)

    seeds: dict[int, float] = {}
    episodes: list[np.ndarray] = []
    moments: list[tuple[float, float, int]] = []
    complete = True
    for seed in common:
        runs = [g[seed] for g in groups]
        scores = [run_score(r) for r in runs]
        if not all(np.isfinite(scores)):
            continue
        seeds[seed] = float(value(scores))
        finals = [r.final_returns for r in runs]
        if all(f is not None for f in finals) and len({f.size for f in finals}) == 1:
            episodes.append(np.asarray(value([np.asarray(f, dtype=np.float64) for f in finals])))
        elif not b and na == 1 and runs[0].final_returns is None and runs[0].curve and runs[0].curve[-1].n_episodes:
            point = runs[0].curve[-1]
            if point.returns is not None:
                episodes.append(np.asarray(value([np.asarray(point.returns, dtype=np.float64)])))
            else:
                moments.append((float(value([point.mean])), abs(scale) * float(point.std), int(point.n_episodes)))
        else:
            complete = False
    pooled = np.concatenate(episodes) if episodes and complete and not moments else None
    return Values(seeds, pooled, len(episodes), moments)


def parts_have_moments(parts: list[tuple[str, Values]]) -> bool:
    """Whether some part's runs are known only by curve points' moments (no final episodes)."""
    return any(v.moments or (v.episodes is None and v.seeds) for _, v in parts)


def return_rows(rows: "_Rows", cid: str, key: tuple[str, str, str], quantity: str, parts: list[tuple[str, Values]],
                bound: Bound, question: str, detail: str, rising: str = "", runs_unit: str = "seeds",
                missing: str = "") -> None:
    """A return claim's rows at both levels: the mean (an estimate, no interval: :data:`.intervals.NO_MEAN`) and
    the typical run (``question``: the sign test over seeds, or over one run's episodes), the headline's.
    No ``parts`` (a baseline the claim needs was not run): one empty row per level, saying ``missing``."""
    if not parts:
        for level in (ACROSS, WITHIN):
            rows.add(cid, key, level, quantity, [], math.nan, math.nan, math.nan, missing, note=missing)
        return
    m = len(parts)
    for level in (ACROSS, WITHIN):
        means, typical = [], []
        for label, v in parts:
            if level == ACROSS:
                means += _mean_parts(label, v.across(), bound)
                typical += _sign_parts(label, v.across(), bound, rows.s, m)
            elif v.episodes is not None:
                means += _mean_parts(label, v.episodes, bound)
                typical += _pooled_sign_parts(label, v.episodes, v.runs, bound, rows.s, m)
            elif v.moments:
                mean, _, n = v.moments[0]
                means += _mean_parts(label, np.full(n, mean), bound)
                typical += _moments_parts(label, v.moments, bound, rows.s, m)
        over = "seeds" if level == ACROSS else "episodes"
        rows.add(cid, key, level, quantity, means, math.nan, math.nan, math.nan, rising=rising, runs_unit=runs_unit,
                 detail=f"mean of {detail}, over {over}; an estimate only: {NO_MEAN.assumes}")
        who = "seeds" if level == ACROSS else "episodes (of one run: the sign test; of several pooled: Hoeffding)"
        note = "" if typical or level == ACROSS else (
            "no per-episode values to pair (the source gives only each run's mean, std and n)" if parts_have_moments(parts)
            else "no per-episode values recorded")
        rows.add(cid, key, level, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan, rising=rising,
                 note=note,
                 role="typical", question=question if level == ACROSS else question.replace("runs", "episodes"),
                 detail=f"fraction of {who} whose {detail} is beyond the bound; supported if most are (exact sign test"
                 f"{', group-sequential over the audit looks' if rows.s.looks and level == ACROSS else ''}); "
                 f"{m} part(s): supported only if every part is, not supported if any part is at alpha / {m}")


# ---------------- is the picker still learning? ----------------
#: the share of training at the end whose curve slope says whether the picker is still learning
LATE_SHARE = 0.2


def late_slope(runs: list[Run], confidence: float) -> tuple[float, float, float, int] | None:
    """(slope, low, high, points) per 10k env steps of the curve over the last 20% of training, or None.

    Least squares of each curve point's mean return on its step, over every point at or past 80% of the last
    step of every run with a curve (the curve seeds), with the usual OLS interval (t, points - 2 df). Points of
    one run are correlated in time, so this interval is descriptive: it says "still rising", not a verdict."""
    points = [(p.step, p.mean) for r in runs if r.curve for p in r.curve]
    if not points:
        return None
    last = max(step for step, _ in points)
    late = np.array([(step, mean) for step, mean in points if step >= (1 - LATE_SHARE) * last], dtype=np.float64)
    if len(late) < 3 or np.ptp(late[:, 0]) == 0:
        return None
    fit = sps.linregress(late[:, 0] / 10_000, late[:, 1])
    half = sps.t.ppf(0.5 + confidence / 2, len(late) - 2) * fit.stderr
    return float(fit.slope), float(fit.slope - half), float(fit.slope + half), int(len(late))


def rising_note(by_term: dict[int, list[Run]], terms: list[int], confidence: float) -> str:
    """"train longer (...)" when the curve of some term in ``terms`` still rises over the last 20% of training."""
    rising = []
    for t in terms:
        slope = late_slope(by_term.get(t, []), confidence)
        if slope is not None and slope[1] > 0:
            rising.append(f"k{t} slope {slope[0]:.3g} [{slope[1]:.3g}, {slope[2]:.3g}] per 10k steps over the last "
                          f"{LATE_SHARE:.0%} ({slope[3]} curve points)")
    if not rising:
        return ""
    return "train longer (the curve still rises: " + "; ".join(rising) + ")"


# ---------------- what one more seed costs ----------------
def seed_seconds(run: Run, final_eval_estimate: float) -> float:
    """Seconds one more seed of ``run``'s configuration costs: a picker's training and final evaluation (an added
    seed runs no curve evaluations), a baseline's final evaluation estimated as the pickers' (the same episodes
    and env; baselines record no timing, so that their final.json stays a pure result)."""
    if run.kind == "picker":
        if run.phase_seconds is None:
            return math.nan
        return run.phase_seconds["train"] + run.phase_seconds["final_eval"]
    return final_eval_estimate


def cost_per_seed(uses: list[Run], final_eval_estimate: float) -> tuple[int, float]:
    """(configurations, seconds) one more seed of a claim costs: the mean over each configuration's runs, summed."""
    by_label: dict[str, list[float]] = {}
    for run in uses:
        by_label.setdefault(f"{run.kind}:{run.label}", []).append(seed_seconds(run, final_eval_estimate))
    return len(by_label), float(sum(np.nanmean(v) if np.isfinite(v).any() else math.nan for v in by_label.values()))


# ---------------- the table ----------------
def _rule(c: Collection, env: str, scenario: str, scenario_rules: dict[str, str]) -> str:
    """The paper's scenario (differ, similar) that ``scenario`` stands for: the rule that built it, or for a
    ``fixed`` scenario the role the config gives it (``scenario_rules``)."""
    record = c.scenarios.get(env, {}).get(scenario) or {}
    rule = str(record.get("rule") or "")
    if rule in ("", "fixed"):
        return str(scenario_rules.get(scenario) or rule or scenario)
    return rule


def _member_runs(c: Collection, env: str, scenario: str) -> dict[str, list[Run]]:
    out: dict[str, list[Run]] = {}
    for run in c.runs:
        if run.kind == "member" and run.env == env and run.scenario == scenario and run.final_returns is not None:
            out.setdefault(run.member, []).append(run)
    return out


def _share_claim(rows: _Rows, cid: str, key: tuple[str, str, str], term: int, runs: list[Run],
                 shares: pd.DataFrame, member: str | None, bound: Bound, what: str) -> None:
    """C2 / C3 rows: the share of ``member`` at ``term`` (None: of each run's most-picked member, whichever it
    is), on the greedy final evaluation and on training, across runs (one share per seed) and within run
    (one share per final-evaluation episode)."""
    env, scenario, variant = key
    s = rows.s
    mine = shares[(shares.env == env) & (shares.scenario == scenario) & (shares.variant == variant)
                  & (shares.term == term)] if not shares.empty else shares
    decisions = [d for d in (training_decisions(r) for r in runs) if np.isfinite(d) and d > 0]
    exploring = float(np.mean([random_decision_fraction(d) for d in decisions])) if decisions else math.nan
    phases = [(q, p) for q, p in ((GREEDY, "final"), (TRAINING, "train"))
              if not mine.empty and (mine.phase == p).any()]
    if not phases:
        for level in (ACROSS, WITHIN):
            rows.add(cid, key, level, TRAINING, [], math.nan, math.nan, math.nan,
                     f"no selection counts at term {term}", note="no selection counts in this source")
        return
    for quantity, phase in phases:
        sh = mine[mine.phase == phase].dropna(subset=["share"])
        # each run's share of the named member, or (C2) of the member that run picked most: evenness is per run
        if member is not None:
            tops = {seed: member for seed in sh.seed.unique()}
        else:
            tops = {seed: str(g.loc[g["share"].idxmax(), "member"]) for seed, g in sh.groupby("seed")}
        values = np.array([float(g[g.member == tops[seed]]["share"].sum()) for seed, g in sh.groupby("seed")])
        named = sorted(set(tops.values()))
        top = member if member is not None else (
            "each run's most-picked member (" + ", ".join(f"{m} in {list(tops.values()).count(m)}" for m in named) + ")")
        why = (f"the greedy evaluation's share is what the trained picker chooses; the training share mixes in "
               f"epsilon-greedy exploration ({exploring:.0%} of these runs' training decisions were drawn at random)"
               if np.isfinite(exploring) else "the greedy evaluation's share is what the trained picker chooses")
        base = (f"{'share of the final greedy evaluation' if phase == 'final' else 'share of all training'} env "
                f"steps of {top}{what} at term {term}; bound {bound.kind} "
                f"{bound.low if bound.kind == 'above' else bound.high:.3f}")
        if phase == "final":
            base += f"; {why}"
        # across runs: one share per seed, seeds in order (the betting interval reads them in sequence)
        parts = _bounded_part(f"k{term}", values, bound, s, ACROSS)
        rows.add(cid, key, ACROSS, quantity, parts, float(values.mean()) if values.size else math.nan,
                 math.nan, math.nan, f"{base}; betting interval over {values.size} seeds (shares lie in [0, 1])")
        # the typical run, the headline's question: is the share beyond the bound in most runs?
        edge = bound.low if bound.kind == "above" else bound.high
        question = (f"most runs pick {member if member else 'their most-picked member'} "
                    f"{'more than' if bound.kind == 'above' else 'at most'} {edge:.0%} of the time at term {term}"
                    f"{'' if phase == 'final' else ' (over all training)'}")
        typical = _sign_parts(f"k{term}", values, bound, s, 1)
        rows.add(cid, key, ACROSS, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan,
                 f"fraction of seeds whose {base.split(';')[0]} is beyond the bound; supported if most runs are "
                 f"(exact sign test{', group-sequential over the audit looks' if s.looks else ''})",
                 role="typical", question=question)
        # within run: greedy per-episode shares; none for training counts
        if phase == "train":
            rows.add(cid, key, WITHIN, quantity, [], float(values.mean()) if values.size else math.nan, math.nan,
                     math.nan, f"{base}; no interval", note=NO_TRAIN_INTERVAL)
            continue
        episodes = [(r.final_episode_selections, tops[r.seed]) for r in runs if r.final_episode_selections is not None
                    and r.seed in tops and tops[r.seed] in r.final_episode_selections.columns]
        if episodes:
            per_episode = np.concatenate([
                (frame[who].to_numpy(np.float64) / frame.sum(axis=1).to_numpy(np.float64))[frame.sum(axis=1) > 0]
                for frame, who in episodes])
            parts = _bounded_part(f"k{term}", per_episode, bound, s, WITHIN, runs=len(episodes))
            how = "Hoeffding interval" if len(episodes) > 1 else "betting interval"
            rows.add(cid, key, WITHIN, quantity, parts, parts[0].estimate, parts[0].lo, parts[0].hi,
                     f"{base}; {how} over {per_episode.size} final-evaluation episodes of {len(episodes)} "
                     f"run(s) pooled (each episode's share is one sample)")
            typical = _pooled_sign_parts(f"k{term}", per_episode, len(episodes), bound, s, 1)
            rows.add(cid, key, WITHIN, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan,
                     f"fraction of final-evaluation episodes whose share is beyond the bound ({len(episodes)} run(s); "
                     f"one run: exact sign test, several pooled: Hoeffding on the fraction)", role="typical",
                     question=question.replace("most runs", "most episodes"))
        else:
            rows.add(cid, key, WITHIN, quantity, [], float(values.mean()) if values.size else math.nan, math.nan,
                     math.nan, f"{base}; no per-episode selections recorded",
                     note="no per-episode selections in this source")


def _oracle_runs(c: Collection, env: str, scenario: str) -> list[Run]:
    return [r for r in c.runs if r.kind == "oracle" and r.env == env and r.scenario == scenario
            and r.final_returns is not None]


def _beats_parts(by_term: dict[int, list[Run]], terms: list[int],
                 member_runs: dict[str, list[Run]]) -> list[tuple[str, Values]]:
    """picker minus each member alone, paired by seed and episode, at every term."""
    return [(f"k{t} - {member}", paired_values([by_term[t]], [runs])) for t in terms
            for member, runs in sorted(member_runs.items())]


def claims_table(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str],
                 variants: dict[str, dict[str, str]] | None = None,
                 uses_out: dict[tuple[str, str, str, str], list[Run]] | None = None) -> pd.DataFrame:
    """One row per claim, (env, scenario, variant), level and quantity; ``headline`` marks the row each verdict rests on.

    ``variants``: config ``picker.variants`` ({name: {update, observe}}), for C7's pairs of variants.
    ``uses_out``: if given, filled with (claim, env, scenario, variant) -> the runs the claim is computed from
    (what the sequential audit runs more seeds of)."""
    rows = _Rows([], s)
    pickers: dict[tuple[str, str, str], dict[int, list[Run]]] = {}
    for run in c.runs:
        if run.kind == "picker" and np.isfinite(run_score(run)):
            pickers.setdefault((run.env, run.scenario, run.variant), {}).setdefault(int(run.term), []).append(run)
    shares = per_seed_shares(selections)
    timed = [r.phase_seconds["final_eval"] for runs in pickers.values() for rs in runs.values() for r in rs
             if r.phase_seconds is not None]
    final_eval_estimate = float(np.mean(timed)) if timed else math.nan
    for key, by_term in sorted(pickers.items()):
        env, scenario, variant = key
        first = len(rows.rows)
        rule = _rule(c, env, scenario, scenario_rules)
        rewards = scenario_rewards(c, env, scenario)
        terms = sorted(by_term)
        quantity = score_quantity([r for t in terms for r in by_term[t]])
        rising = rising_note(by_term, terms, s.confidence)  # return claims: is more training what would decide it?
        uses: dict[str, list[Run]] = {}  # claim -> the runs (configurations) it is computed from

        # C1: 1 + (picker - base) / |base| within [1 - w, 1 + w] at every term
        if rewards:
            base = float(np.mean(list(rewards.values())))
            bound = Bound("within", 1 - s.within, 1 + s.within)
            parts = [(f"k{t}", paired_values([by_term[t]], ref=base, shift=1.0, scale=1 / abs(base))) for t in terms]
            uses["C1"] = [r for t in terms for r in by_term[t]]
            return_rows(rows, "C1", key, quantity, parts, bound, rising=rising,
                        question=f"most runs within +-{s.within:.0%} of the sub-policies' average reward, at every term",
                        detail=f"1 + (picker - base) / |base|, base = sub-policies' average reward {base:.1f}; bounds "
                        f"[{1 - s.within:g}, {1 + s.within:g}]; terms {terms}")

        # C2: term 1, the largest share at most 1/M + tolerance
        if 1 in by_term:
            members = rewards or {}
            n_members = len(members) or int(shares[(shares.env == env) & (shares.scenario == scenario)].member.nunique()
                                             if not shares.empty else 0)
            if n_members:
                bound = Bound("below", high=1 / n_members + s.even_tolerance)
                uses["C2"] = by_term[1]
                _share_claim(rows, "C2", key, 1, by_term[1], shares, None, bound,
                             f"; nearly even means at most 1/{n_members} + {s.even_tolerance:g}")

        # C3: differ scenarios, term 6: share of the best member above greedy_share
        if rule == "differ" and 6 in by_term and rewards:
            best = max(rewards, key=rewards.get)
            uses["C3"] = by_term[6]
            _share_claim(rows, "C3", key, 6, by_term[6], shares, best, Bound("above", low=s.greedy_share),
                         f" (the best member, scenario reward {rewards[best]:.1f})")

        # C4: similar scenarios, every term in the synergy range beats the best member, paired by seed
        low_t, high_t = s.synergy_terms
        mid_terms = [t for t in terms if low_t <= t <= high_t]
        if rule == "similar" and mid_terms:
            member_runs = _member_runs(c, env, scenario)
            name, _ = best_member(c, env, scenario)
            ref = max(rewards.values()) if rewards else None
            if name or ref is not None:
                against = (f"the best member baseline {name} of the same seed, on the same episodes (paired)" if name
                           else f"the best scenario member's reward {ref:.1f} (a constant)")
                parts = [(f"k{t}", paired_values([by_term[t]], [member_runs[name]]) if name
                          else paired_values([by_term[t]], ref=float(ref))) for t in mid_terms]
                uses["C4"] = [r for t in mid_terms for r in by_term[t]] + (member_runs.get(name, []) if name else [])
                return_rows(rows, "C4", key, quantity, parts, Bound("above", low=0.0), rising=rising,
                            question=f"most runs beat {name or 'the best member'} on the same episodes, at every term "
                            f"{mid_terms[0]}-{mid_terms[-1]}",
                            detail=f"picker minus {against}; terms {mid_terms}; above 0")

        # C5: per seed, the mean return of its long-term runs minus that of its synergy-range runs, below 0
        long_terms = [t for t in terms if t > s.long_term]
        if long_terms and mid_terms:
            uses["C5"] = [r for t in long_terms + mid_terms for r in by_term[t]]
            values = paired_values([by_term[t] for t in long_terms], [by_term[t] for t in mid_terms])
            return_rows(rows, "C5", key, quantity, [("long - mid", values)], Bound("below", high=0.0), rising=rising,
                        question=f"in most seeds the terms {long_terms} do worse than the terms {mid_terms}",
                        detail=f"per seed, mean return of its runs with terms {long_terms} minus its runs with terms "
                        f"{mid_terms} (the same seed's runs share their final-evaluation episodes: paired); below 0")

        # C6: switching scenarios: every term beats every member alone and reaches oracle_share of the oracle
        if rule == "switching":
            member_runs, oracle_runs = _member_runs(c, env, scenario), _oracle_runs(c, env, scenario)
            parts = []
            if oracle_runs:  # without the oracle half of the claim is unmeasured: no parts, inconclusive
                parts = _beats_parts(by_term, terms, member_runs)
                parts += [(f"k{t} - {s.oracle_share:g} oracle", paired_values([by_term[t]], [oracle_runs],
                                                                               b_scale=s.oracle_share)) for t in terms]
            uses["C6"] = ([r for t in terms for r in by_term[t]] + [r for v in member_runs.values() for r in v]
                          + oracle_runs)
            return_rows(rows, "C6", key, quantity, parts, Bound("above", low=0.0), rising=rising,
                        question=f"most runs beat every member alone and reach {s.oracle_share:.0%} of the "
                        f"oracle, at every term",
                        detail=f"picker minus each member alone and picker minus {s.oracle_share:g} x the oracle, "
                        f"each of the same seed on the same episodes (paired); terms {terms}; above 0",
                        missing="no oracle baseline: set oracle: true on the scenario")

        # C7: switching scenarios: a variant that observes the current observation minus its observe-reset twin
        if rule == "switching" and variants and variant in variants and variants[variant]["observe"] == "reset":
            update = variants[variant]["update"]
            twins = [v for v, spec in variants.items() if spec["observe"] == "current"
                     and spec["update"] == update and (env, scenario, v) in pickers]
            for twin in twins:
                current = pickers[(env, scenario, twin)]
                parts = [(f"k{t}: {twin} - {variant}", paired_values([current[t]], [by_term[t]]))
                         for t in terms if t in current]
                uses["C7"] = [r for t in terms for r in by_term[t] + current.get(t, [])]
                return_rows(rows, "C7", key, quantity, parts, Bound("above", low=0.0), rising=rising,
                            question=f"in most seeds {twin} (observe: current) beats {variant} (observe: reset), at "
                            f"every term",
                            detail=f"variant {twin} (observe: current) minus {variant} (observe: reset), same update "
                            f"{update!r}, same seed and episodes (paired); terms {terms}; above 0")

        # C8: synergy scenarios: every term beats each member alone
        if rule == "synergy":
            member_runs = _member_runs(c, env, scenario)
            uses["C8"] = [r for t in terms for r in by_term[t]] + [r for v in member_runs.values() for r in v]
            parts = _beats_parts(by_term, terms, member_runs)
            return_rows(rows, "C8", key, quantity, parts, Bound("above", low=0.0), rising=rising,
                        question="most runs beat each member alone on the same episodes, at every term",
                        detail=f"picker minus each member alone, same seed and episodes (paired); terms {terms}; "
                        f"above 0", missing="no member baselines")

        # headline: across runs where every configuration has >= 2 seeds; greedy share where the source has one
        min_seeds = min(len(v) for v in by_term.values())
        level = ACROSS if min_seeds >= 2 else WITHIN
        mine = rows.rows[first:]
        for r in mine:  # what one more seed of this claim's configurations costs
            r["configurations"], r["seed_cost_seconds"] = cost_per_seed(uses.get(r["claim_id"], []), final_eval_estimate)
        if uses_out is not None:
            uses_out.update({(cid, env, scenario, variant): runs for cid, runs in uses.items()})
        for cid in dict.fromkeys(r["claim_id"] for r in mine):
            candidates = [r for r in mine if r["claim_id"] == cid and r["level"] == level and r["role"] == "typical"]
            candidates = candidates or [r for r in mine if r["claim_id"] == cid and r["level"] == level
                                        and r["role"] == "claim"]
            greedy = [r for r in candidates if r["quantity"].startswith(GREEDY) and r["n"] > 0]
            chosen = greedy or [r for r in candidates if not r["quantity"].startswith(GREEDY)] or candidates
            chosen[0]["headline"] = True
            if level == WITHIN:
                chosen[0]["detail"] += f"; headline at the within-run level: {ONE_RUN}"
    # seed_cost_seconds, a timing, rides along for run.py to split into claim_cost.csv: claims.csv stays a pure result
    frame = pd.DataFrame(rows.rows, columns=COLUMNS["claims"] + ["seed_cost_seconds"])
    frame["headline"] = frame["headline"].astype(bool)
    return frame


#: run kinds whose seeds are the picker seeds (the runs of every claim across runs); sub-policy seeds are not
SEEDED_KINDS = ("picker", "member", "random_picker", "random_actions", "oracle")


def claims_sequence(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str],
                    variants: dict[str, dict[str, str]] | None = None) -> pd.DataFrame:
    """The across-runs claim and typical rows recomputed on the first n picker seeds, n = 2 .. all (claim_sequence.csv).

    Seeds are taken in order (0, 1, 2, ...), never chosen: row n uses exactly the n smallest seeds. It shows how
    each verdict was reached as seeds were added; each row's interval is the fixed-n interval of its method."""
    seeds = sorted({int(r.seed) for r in c.runs if r.kind in SEEDED_KINDS and r.seed is not None})
    frames = []
    for n in range(2, len(seeds) + 1):
        keep = set(seeds[:n])
        sub = Collection(runs=[r for r in c.runs if r.kind not in SEEDED_KINDS or r.seed in keep],
                         scenarios=c.scenarios, files=c.files, imports=c.imports, failed=c.failed)
        chosen = selections[selections.seed.isin(keep)] if not selections.empty else selections
        table = claims_table(sub, chosen, replace(s, n_seeds=n) if s.looks else s, scenario_rules, variants)
        table = table[(table.level == ACROSS) & table.role.isin(["claim", "typical"])].copy()
        table["n_seeds"] = n
        table["seeds"] = " ".join(str(x) for x in seeds[:n])
        frames.append(table)
    columns = list(COLUMNS["claim_sequence"])
    if not frames:
        return pd.DataFrame(columns=columns)
    return pd.concat(frames, ignore_index=True)[columns]
