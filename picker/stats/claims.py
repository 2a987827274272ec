"""The paper's claims, each judged from intervals at two levels of evidence (claims.csv).

Verdict rule, for every claim and level: the claim names a side of a bound. ``supported`` if the
whole interval lies on the claim's side, ``not supported`` if the whole interval lies on the other
side, else ``inconclusive`` (also when there is no interval). The interval must come from a method
that is valid at the n in hand (:mod:`.intervals`: ``Method.valid_from``, shown by the coverage
suite); otherwise the part is inconclusive: "N runs is too few for a valid interval of this
quantity; needs >= M". A claim over several terms is supported only if every term is, not supported
if any term is.

Methods (claims.csv ``method`` and ``assumes``): bounded quantities (selection shares) get the betting
interval (valid at every n for any distribution on [0, 1]), except episodes pooled over several runs
(within run), whose means differ from run to run: those get Hoeffding's interval; returns and their differences get t /
Welch intervals, calibrated and valid from 10 runs per sample. Each claim row shows the interval of the
part that decided its verdict (``part``; ``role`` claim); with several parts (terms, members) each part
is a row of its own (``role`` part). For C2 and C3 a ``role`` typical row asks the other question,
"in most runs the share is beyond the bound" (Clopper-Pearson on the fraction of runs beyond it); it
never replaces the paper's claim, which is about the mean.

Levels (:mod:`.evidence`): *across runs* (seeds as samples) and *within run* (the
episodes of the final evaluations, or a published last curve point's mean/std/n; says nothing about
seed-to-seed variation). Each (claim, env, scenario, variant) has one ``headline`` row: across runs
wherever every configuration it uses has >= 2 seeds, within run otherwise.

Selection claims (C2, C3) are measured on two quantities: the *greedy share* (the final greedy
evaluation: what the trained picker chooses) and the *training share* (all training decisions, the
paper's Figure 4 quantity, which includes epsilon-greedy exploration). The headline uses the greedy
share wherever the source has one: at small budgets exploration dominates the training share. At the
paper's 500k steps the two nearly agree. Training counts have no within-run interval: consecutive
decisions are correlated, so they are not independent samples.

Beside every inconclusive verdict, ``n_needed`` is the number of seeds (across runs) or episodes
(within run) at which a valid interval of the observed spread would clear the bound
(:func:`.evidence.n_needed` for t/Welch, :func:`.intervals.betting_n_needed` for shares; never below the
method's ``valid_from``); ``needed`` says it in words, or why no affordable number would, or that the
picker curves still rise ("train longer").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

from picker.stats.collect import Collection
from picker.stats.evidence import ACROSS, WITHIN, Sample, half_width, interval, n_needed, welch, welch_half_width
from picker.stats.intervals import (BETTING, BETTING_CS, CLOPPER_PEARSON, CLOPPER_PEARSON_SEQ, HOEFFDING,
                                    HOEFFDING_SEQ, T, T_SEQ, T_VALID_FROM, WELCH, WELCH_SEQ, Method, betting_ci,
                                    betting_cs, betting_n_needed, bonferroni_level, clopper_pearson,
                                    hoeffding_half_width, hoeffding_interval, t_level)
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


# ---------------- samples of a configuration's runs ----------------
def run_sample(run: Run) -> Sample | None:
    """A run's episodes: its final evaluation, else its last curve point (mean, std ddof 0, n); None if neither."""
    if run.final_returns is not None:
        return Sample.of(run.final_returns)
    if run.curve and run.curve[-1].n_episodes:
        p = run.curve[-1]
        return Sample.of(p.returns) if p.returns is not None else Sample.from_point(p.mean, p.std, int(p.n_episodes))
    return None


def within_sample(runs: list[Run]) -> Sample | None:
    """The episodes of ``runs`` pooled (one run: its own episodes); None if no run has episodes."""
    samples = [s for s in (run_sample(r) for r in runs) if s is not None]
    return Sample.pooled(samples) if samples else None


def level_sample(runs: list[Run], level: str) -> Sample | None:
    """The sample ``runs`` give at ``level``: one score per run across runs, their pooled episodes within run."""
    return Sample.of([run_score(r) for r in runs]) if level == ACROSS else within_sample(runs)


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


@dataclass
class _Rows:
    rows: list[dict[str, Any]]
    s: Settings

    def add(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
            measurement: float, lo: float, hi: float, detail: str, note: str = "", runs_unit: str = "seeds",
            role: str = "claim", rising: str = "") -> None:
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
                     shown.label if shown else "", methods, shown.bound if shown else None, rising)
        if len(parts) > 1:
            for p in parts:
                self._append(cid, key, level, quantity, [p], p.estimate, p.lo, p.hi,
                             f"part {p.label} of {cid} ({level}, {quantity})", "", unit, "part", p.label, [p.method],
                             p.bound)

    def _append(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
                measurement: float, lo: float, hi: float, detail: str, note: str, unit: str, role: str, part: str,
                methods: list[Method], bound: Bound | None, rising: str = "") -> None:
        env, scenario, variant = key
        needed_n, needed = what_decides(parts, unit, affordable(self.s, level))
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
                          "bound_high": bound.high if bound else math.nan, "wave": 0})


def _one_sample_part(label: str, sample: Sample | None, bound: Bound, s: Settings, level: str) -> list[Part]:
    """The calibrated t interval of a mean of returns (or of a ratio of returns); in a sequential audit at the
    Bonferroni level over the planned looks at which it is valid."""
    if sample is None:
        return []
    level_t = t_level(s.confidence, s.looks_valid(T_VALID_FROM, sample.n))
    lo, hi = interval(sample, level_t)
    return [judge(label, sample.mean, lo, hi, sample.n, bound,
                  lambda n, sd=sample.sd: half_width(sd, n, level_t), affordable(s, level), T_SEQ if s.looks else T)]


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


def _typical_part(label: str, values: np.ndarray, beyond: Bound, s: Settings) -> list[Part]:
    """Whether most runs are beyond ``beyond``: Clopper-Pearson on the fraction of runs beyond it, above 0.5."""
    if values.size == 0:
        return []
    above = beyond.kind == "above"
    hits = values > beyond.low if above else values < beyond.high
    k, n = int(hits.sum()), int(values.size)
    level = bonferroni_level(s.confidence, len(s.looks) or 1)  # a sequential audit: alpha over every planned look
    lo, hi = clopper_pearson(k, n, level)
    most = Bound("above", low=0.5)
    max_n = s.affordable_seeds

    def needed() -> int | None:  # runs like these, in the same proportion: the n at which CP clears 0.5
        for m in range(n, max_n + 1):
            j = round(k * m / n)
            if most.verdict(*clopper_pearson(j, m, level)) != "inconclusive":
                return m
        return None

    return [judge(label, k / n, lo, hi, n, most, None, max_n, CLOPPER_PEARSON_SEQ if s.looks else CLOPPER_PEARSON,
                  needed)]


def _two_sample_part(label: str, a: Sample | None, b: Sample | None, ref: float | None, bound: Bound, s: Settings,
                     level: str) -> list[Part]:
    """a - b (calibrated Welch), or a - ref (calibrated t) when there is no sample b but a constant reference."""
    if a is None:
        return []
    if b is None:
        if ref is None:
            return []
        return _one_sample_part(label, a.affine(ref), bound, s, level)
    level_t = t_level(s.confidence, s.looks_valid(T_VALID_FROM, min(a.n, b.n)))
    diff, lo, hi = welch(a, b, level_t)
    return [judge(label, diff, lo, hi, min(a.n, b.n), bound,
                  lambda n, sa=a.sd, sb=b.sd: welch_half_width(sa, sb, n, level_t), affordable(s, level),
                  WELCH_SEQ if s.looks else WELCH)]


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
        # the typical run, its own question: is the share beyond the bound in most runs?
        typical = _typical_part(f"k{term}", values, bound, s)
        rows.add(cid, key, ACROSS, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan,
                 f"fraction of seeds whose {base.split(';')[0]} is beyond the bound; supported if most runs are "
                 f"(Clopper-Pearson interval above 0.5); another question than the paper's, which is about the mean",
                 role="typical")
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
        else:
            rows.add(cid, key, WITHIN, quantity, [], float(values.mean()) if values.size else math.nan, math.nan,
                     math.nan, f"{base}; no per-episode selections recorded",
                     note="no per-episode selections in this source")


def _oracle_runs(c: Collection, env: str, scenario: str) -> list[Run]:
    return [r for r in c.runs if r.kind == "oracle" and r.env == env and r.scenario == scenario
            and r.final_returns is not None]


def _beats_parts(by_term: dict[int, list[Run]], terms: list[int], member_runs: dict[str, list[Run]],
                 s: Settings, level: str) -> list[Part]:
    """picker minus each member alone (Welch), above 0, at every term."""
    parts = []
    for t in terms:
        a = level_sample(by_term[t], level)
        for member, runs in sorted(member_runs.items()):
            parts += _two_sample_part(f"k{t} - {member}", a, level_sample(runs, level), None, Bound("above", low=0.0),
                                      s, level)
    return parts


def _over(level: str) -> str:
    return "seeds" if level == ACROSS else "episodes"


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
            for level in (ACROSS, WITHIN):
                parts = []
                for term in terms:
                    sample = level_sample(by_term[term], level)
                    if sample is not None:
                        ratio = sample.affine(base, 1 / abs(base))  # relative to |base|: negative returns keep direction
                        parts += _one_sample_part(f"k{term}", Sample(1 + ratio.mean, ratio.sd, ratio.n), bound, s, level)
                uses["C1"] = [r for t in terms for r in by_term[t]]
                rows.add("C1", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                         detail=f"1 + (picker - base) / |base|, base = sub-policies' average reward {base:.1f}; per term a "
                         f"calibrated t interval over {_over(level)}; bounds "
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

        # C4: similar scenarios, every term in the synergy range beats the best member
        low_t, high_t = s.synergy_terms
        mid_terms = [t for t in terms if low_t <= t <= high_t]
        if rule == "similar" and mid_terms:
            member_runs = _member_runs(c, env, scenario)
            name, _ = best_member(c, env, scenario)
            ref = max(rewards.values()) if rewards else None
            if name or ref is not None:
                against = (f"the best member baseline {name} (Welch interval)" if name
                           else f"the best scenario member's reward {ref:.1f} (a constant; t interval of the picker)")
                for level in (ACROSS, WITHIN):
                    parts = []
                    for t in mid_terms:
                        a = level_sample(by_term[t], level)
                        b = level_sample(member_runs[name], level) if name else None
                        parts += _two_sample_part(f"k{t}", a, b, ref, Bound("above", low=0.0), s, level)
                    uses["C4"] = [r for t in mid_terms for r in by_term[t]] + (member_runs.get(name, []) if name else [])
                    rows.add("C4", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                             detail=f"picker minus {against}, over {_over(level)}; terms "
                             f"{mid_terms}; supported only if every term's interval is above 0")

        # C5: runs of long terms minus runs of terms in the synergy range, below 0
        long_terms = [t for t in terms if t > s.long_term]
        if long_terms and mid_terms:
            long_runs = [r for t in long_terms for r in by_term[t]]
            mid_runs = [r for t in mid_terms for r in by_term[t]]
            for level in (ACROSS, WITHIN):
                a, b = level_sample(long_runs, level), level_sample(mid_runs, level)
                parts = _two_sample_part("long - mid", a, b, None, Bound("below", high=0.0), s, level)
                uses["C5"] = long_runs + mid_runs
                rows.add("C5", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                         detail=f"mean return of runs with terms {long_terms} minus runs with terms {mid_terms}, calibrated Welch "
                         f"interval over {'runs (each one seed of one term)' if level == ACROSS else 'their episodes pooled'}"
                         f"; supported if below 0", runs_unit="runs")

        # C6: switching scenarios: every term beats every member alone and reaches oracle_share of the oracle
        if rule == "switching":
            member_runs, oracle_runs = _member_runs(c, env, scenario), _oracle_runs(c, env, scenario)
            for level in (ACROSS, WITHIN):
                parts = []
                if oracle_runs:  # without the oracle half of the claim is unmeasured: no parts, inconclusive
                    parts = _beats_parts(by_term, terms, member_runs, s, level)
                    oracle = level_sample(oracle_runs, level)
                    for t in terms:
                        parts += _two_sample_part(f"k{t} - {s.oracle_share:g} oracle", level_sample(by_term[t], level),
                                                  oracle.affine(0.0, s.oracle_share) if oracle else None, None,
                                                  Bound("above", low=0.0), s, level)
                uses["C6"] = ([r for t in terms for r in by_term[t]] + [r for v in member_runs.values() for r in v]
                              + oracle_runs)
                rows.add("C6", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                         detail=f"picker minus each member alone and picker minus {s.oracle_share:g} x the oracle (Welch, over "
                         f"{_over(level)}); terms {terms}; supported only if every interval is above 0",
                         note="" if oracle_runs else "no oracle baseline: set oracle: true on the scenario")

        # C7: switching scenarios: a variant that observes the current observation minus its observe-reset twin
        if rule == "switching" and variants and variant in variants and variants[variant]["observe"] == "reset":
            update = variants[variant]["update"]
            twins = [v for v, spec in variants.items() if spec["observe"] == "current"
                     and spec["update"] == update and (env, scenario, v) in pickers]
            for twin in twins:
                current = pickers[(env, scenario, twin)]
                for level in (ACROSS, WITHIN):
                    parts = []
                    for t in terms:
                        if t in current:
                            parts += _two_sample_part(f"k{t}: {twin} - {variant}", level_sample(current[t], level),
                                                      level_sample(by_term[t], level), None, Bound("above", low=0.0),
                                                      s, level)
                    uses["C7"] = [r for t in terms for r in by_term[t] + current.get(t, [])]
                    rows.add("C7", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                             detail=f"variant {twin} (observe: current) minus {variant} (observe: reset), same update "
                             f"{update!r}; Welch over {_over(level)}; terms {terms}; supported only if every term's "
                             f"interval is above 0")

        # C8: synergy scenarios: every term beats each member alone
        if rule == "synergy":
            member_runs = _member_runs(c, env, scenario)
            for level in (ACROSS, WITHIN):
                parts = _beats_parts(by_term, terms, member_runs, s, level)
                uses["C8"] = [r for t in terms for r in by_term[t]] + [r for v in member_runs.values() for r in v]
                rows.add("C8", key, level, quantity, parts, math.nan, math.nan, math.nan, rising=rising,
                         detail=f"picker minus each member alone (Welch, over {_over(level)}); terms {terms}; supported only "
                         f"if every interval is above 0",
                         note="" if member_runs else "no member baselines")

        # headline: across runs where every configuration has >= 2 seeds; greedy share where the source has one
        min_seeds = min(len(v) for v in by_term.values())
        level = ACROSS if min_seeds >= 2 else WITHIN
        mine = rows.rows[first:]
        for r in mine:  # what one more seed of this claim's configurations costs
            r["configurations"], r["seed_cost_seconds"] = cost_per_seed(uses.get(r["claim_id"], []), final_eval_estimate)
        if uses_out is not None:
            uses_out.update({(cid, env, scenario, variant): runs for cid, runs in uses.items()})
        for cid in dict.fromkeys(r["claim_id"] for r in mine):
            candidates = [r for r in mine if r["claim_id"] == cid and r["level"] == level and r["role"] == "claim"]
            greedy = [r for r in candidates if r["quantity"] == GREEDY and r["n"] > 0]
            chosen = greedy or [r for r in candidates if r["quantity"] != GREEDY] or candidates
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
