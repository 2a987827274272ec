"""Where the picker's return variance comes from: member sets or picker seeds (a one-way random-effects ANOVA).

With ``scenarios.per_seed`` every sub-policy training seed builds its own member set (``similar-s0``,
``similar-s1``, ...), and each set gets pickers at the same picker seeds. A picker's final return is then a
two-level sample: member sets drawn from the sets its training could have produced, picker seeds within a set.
The model (one per env, scenario family, variant and term)::

    y_ij = mu + a_i + e_ij,   a_i ~ (0, sigma2_between),   e_ij ~ (0, sigma2_within),   all independent,

``i`` the member set (``a`` sets), ``j`` the picker seed within it (``n_i`` seeds, unequal allowed).
The estimates are the ANOVA (method of moments) ones (Searle, Casella & McCulloch, "Variance Components",
1992, sec. 3.5-3.6)::

    MSB = sum_i n_i (ybar_i - ybar)^2 / (a - 1)          MSW = sum_ij (y_ij - ybar_i)^2 / (N - a)
    n0  = (N - sum_i n_i^2 / N) / (a - 1)                (= n for balanced sets)
    sigma2_within = MSW,   sigma2_between = (MSB - MSW) / n0,   icc = sigma2_between / (sigma2_between + sigma2_within)

``E[MSB] = sigma2_within + n0 sigma2_between`` holds exactly for unequal n_i, so both raw estimates are unbiased
whatever the distributions (no normality needed for that); they are moment estimates, not intervals.
``sigma2_between`` can come out negative (MSB < MSW, likelier with few sets): the reported value is truncated at
0 and the row says so (``truncated``); the raw value is kept (``between_raw``), since only it is unbiased.

The F test of "no between-set variance" (``F = MSB / MSW`` on (a - 1, N - a) df) and the ICC interval assume
normal set effects and errors. The F test is exact under that assumption for unequal n_i too; the ICC interval
(Searle 1971, the F-based interval) is exact for balanced sets and an approximation, with n0, for unbalanced
ones (Thomas & Hultquist, Ann. Statist. 1978). With few member sets (2-5) every between-set number is very
uncertain, and the interval says how much only for normal returns. Measured at the sizes it meets (2-5 sets of
4-12 picker seeds, equal or not, true ICC 0-0.8; tests/stats/test_variance_coverage.py, :data:`ICC_INTERVAL_COVERAGE`)
a 95% interval covers on normal data (worst cell 0.94), ties and discretised returns, but not on other shapes,
worst when the shape is on the member sets: a 5% minority collapse of the sets 0.08 (of the picker seeds 0.53), 10%
0.33 (0.68), 20% 0.60 (0.83), 30% 0.77 (0.91); a lognormal tail 0.55 (0.66); t with 3 df 0.86 (0.87); bimodal 0.87
(0.93); three-valued ties 0.89 (0.94). A variance that a rare collapse dominates cannot be estimated from 2-5 sets;
a cluster bootstrap (sets, then seeds within a set) covers worse, on normal data too (0.56 at 2 sets of 12 seeds,
ICC 0.8), so the F interval is kept and each row with an interval says in its ``note`` that it assumes normal
returns and how little it covered (:data:`ICC_NOTE`); ``assumes`` lists the shapes.

Where extra compute goes (:func:`allocation`): the mean over ``a`` sets of ``n`` seeds has variance
``sigma2_between / a + sigma2_within / (a n)``. If a member set costs ``set_cost`` picker seeds (training its
sub-policies, in units of what one picker seed of the set runs) besides its ``n`` picker seeds, the cost-optimal number of seeds a set is
``n_opt = sqrt(set_cost * sigma2_within / sigma2_between)`` (Cochran, "Sampling Techniques", 3rd ed. 1977,
sec. 10.6, two-stage sampling). Fewer seeds a set than n_opt: the next compute buys more from picker seeds;
more: from member sets. Read with the ICC's interval: with few sets the advice is a point estimate's.

Small pure functions over arrays; the table builder (:func:`variance_split_table`) groups a frame of runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from scipy import stats as sps

from picker import layout
from picker.stats.ingest import Run
from picker.stats.references import run_score

#: the variance split table's grouping keys, in order
KEYS = ("env", "family", "variant", "term")
#: its columns (the registry, picker/layout.py)
COLUMNS = list(layout.TABLES["variance_split"].columns)
#: the 95% ICC interval's measured coverage, shape -> (the shape on the picker seeds, on the member sets; the other
#: level normal): its worst cell over S = 2..5 sets of 4, 8 or 12 seeds (and 4+12, 4+6+8+10+12) at true ICC 0, 0.2,
#: 0.5 and 0.8, 2,000 seeded datasets a cell (tests/stats/test_variance_coverage.py, which checks these figures; the
#: floor of a covering interval there is 0.935, 95% less 3 Monte Carlo standard errors)
ICC_INTERVAL_COVERAGE: dict[str, tuple[float, float]] = {
    "normal": (0.94, 0.94), "collapse 5%": (0.53, 0.08), "collapse 10%": (0.68, 0.33), "collapse 20%": (0.83, 0.60),
    "collapse 30%": (0.91, 0.77), "bimodal": (0.93, 0.87), "t3": (0.87, 0.86), "lognormal tail": (0.66, 0.55),
    "ties": (0.94, 0.89), "discretised": (0.94, 0.91)}
#: below this a measured coverage is short of 95% (3 Monte Carlo standard errors at 2,000 datasets)
_COVERAGE_FLOOR = 0.935


def icc_coverage_words() -> str:
    """The ICC interval's measured coverage in words (the table's ``assumes``): each shape on which it under-covers,
    worst first, with its worst coverage on the member sets / on the picker seeds."""
    short = sorted(((name, seeds, sets) for name, (seeds, sets) in ICC_INTERVAL_COVERAGE.items()
                    if min(seeds, sets) < _COVERAGE_FLOOR), key=lambda item: min(item[1:]))
    shapes = ", ".join(f"{name} {sets:.2f} / {seeds:.2f}" for name, seeds, sets in short)
    return (f"the ICC interval assumes normal set effects and picker seeds, and under-covers otherwise: a 95% one, "
            f"at 2-5 sets of 4-12 seeds, covered as little as (shape on the member sets / on the picker seeds) "
            f"{shapes} (tests/stats/test_variance_coverage.py)")


def _worst_coverage() -> tuple[float, str]:
    """(the worst measured coverage of :data:`ICC_INTERVAL_COVERAGE`, its shape and level in words)."""
    return min((value, f"{name} of the {level}") for name, pair in ICC_INTERVAL_COVERAGE.items()
               for value, level in zip(pair, ("picker seeds", "member sets")))


#: the note of a row with an ICC interval (its worst measured coverage, :data:`ICC_INTERVAL_COVERAGE`)
ICC_NOTE = ("ICC interval assumes normal returns: measured, a 95% one covered as little as {:.2f} ({}; the "
            "shapes: assumes)").format(*_worst_coverage())


@dataclass(frozen=True)
class Split:
    """A one-way random-effects ANOVA of one (env, family, variant, term); NaN where not estimable.

    ``n_sets`` (a), ``n_runs`` (N), ``n0`` (the unbalanced design's effective seeds a set), ``msb``, ``msw``,
    ``between_raw`` (unbiased, may be negative), ``between`` (truncated at 0), ``within``, ``icc``
    (``between / (between + within)``, from the truncated value), ``truncated`` (between_raw < 0 set to 0),
    ``f_p_value`` (one-sided F test of sigma2_between = 0), ``note`` (why a number is NaN or truncated)."""

    n_sets: int
    n_runs: int
    n0: float
    msb: float
    msw: float
    between_raw: float
    between: float
    within: float
    icc: float
    truncated: bool
    f_p_value: float
    note: str


def _groups(groups: Sequence[Sequence[float]]) -> list[np.ndarray]:
    """The sets as float arrays; ValueError on an empty set or a non-finite value (it names which)."""
    out = []
    for i, g in enumerate(groups):
        arr = np.asarray(g, dtype=float).ravel()
        if arr.size == 0:
            raise ValueError(f"member set {i} has no runs; every set given needs at least one picker seed")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"member set {i} has a non-finite return {arr.tolist()}; accepted: finite numbers")
        out.append(arr)
    if not out:
        raise ValueError("no member sets given; accepted: a sequence of >= 1 non-empty arrays of returns")
    return out


def effective_n(sizes: Sequence[int]) -> float:
    """n0 = (N - sum n_i^2 / N) / (a - 1), the seeds a set of an unbalanced design counts as in E[MSB]; ``sizes``:
    (a,) seeds a set. Equal sizes n give n; NaN for one set."""
    n = np.asarray(sizes, dtype=float)
    if n.size < 2:
        return math.nan
    total = n.sum()
    return float((total - (n ** 2).sum() / total) / (n.size - 1))


def mean_squares(groups: Sequence[Sequence[float]]) -> tuple[float, float]:
    """(MSB, MSW) of ``groups``: a sequence of a arrays, set i's (n_i,) returns, one per picker seed.
    MSB is NaN for one set (a - 1 = 0 df), MSW NaN for one seed in every set (N - a = 0 df)."""
    gs = _groups(groups)
    a, total = len(gs), sum(g.size for g in gs)
    grand = float(np.concatenate(gs).mean())
    ssb = sum(g.size * (float(g.mean()) - grand) ** 2 for g in gs)
    ssw = sum(float(((g - g.mean()) ** 2).sum()) for g in gs)
    msb = ssb / (a - 1) if a > 1 else math.nan
    msw = ssw / (total - a) if total > a else math.nan
    return msb, msw


def f_test(msb: float, msw: float, df_between: int, df_within: int) -> float:
    """One-sided p of H0 sigma2_between = 0: P(F(df_between, df_within) >= MSB / MSW), exact for normal set effects
    and errors (unequal n_i too). NaN where a df is 0 or both mean squares are 0 (all ties); 0 when only MSW is 0."""
    if df_between < 1 or df_within < 1 or not (math.isfinite(msb) and math.isfinite(msw)):
        return math.nan
    if msw == 0:
        return math.nan if msb == 0 else 0.0
    return float(sps.f.sf(msb / msw, df_between, df_within))


def variance_split(groups: Sequence[Sequence[float]]) -> Split:
    """The ANOVA split of ``groups`` (a sequence of a >= 1 arrays, set i's (n_i,) final returns, one per picker
    seed, n_i >= 1, unequal allowed): see the module docstring for the model and what each number assumes.

    Degenerate designs give NaN with a ``note``, never a made-up number: one set (no between-set df), one seed in
    every set (no within-set df: the two levels are confounded), all returns equal (no variance to split: icc
    NaN, both components 0)."""
    gs = _groups(groups)
    a, total = len(gs), sum(g.size for g in gs)
    msb, msw = mean_squares(gs)
    n0 = effective_n([g.size for g in gs])
    notes = []
    if a < 2:
        notes.append("one member set: the between-set variance is not estimable")
    if total == a:
        notes.append("one picker seed in every set: the within-set variance is not estimable")
    between_raw = (msb - msw) / n0 if a > 1 and total > a else math.nan
    truncated = math.isfinite(between_raw) and between_raw < 0
    if truncated:
        notes.append(f"between-set estimate {between_raw:.6g} < 0 (MSB < MSW), truncated at 0")
    between = max(between_raw, 0.0) if math.isfinite(between_raw) else math.nan
    within = msw
    share = between + within
    if math.isfinite(share) and share == 0:
        notes.append("every return equal: no variance to split")
    icc = between / share if math.isfinite(share) and share > 0 else math.nan
    return Split(n_sets=a, n_runs=total, n0=n0, msb=msb, msw=msw, between_raw=between_raw, between=between,
                 within=within, icc=icc, truncated=truncated, f_p_value=f_test(msb, msw, a - 1, total - a),
                 note="; ".join(notes))


def icc_interval(split: Split, confidence: float) -> tuple[float, float]:
    """Two-sided ``confidence`` interval of the ICC from F = MSB / MSW (Searle 1971): F_L = F / F_{1-a/2},
    F_U = F / F_{a/2} on (a - 1, N - a) df, icc = (F - 1) / (F - 1 + n0) at each. Assumes normal set effects and
    errors; exact for balanced sets, approximate (n0) for unbalanced ones. Clipped to [0, 1], the ICC's range.
    NaN where the split has no F (one set, one seed a set, all ties)."""
    if not 0 < confidence < 1:
        raise ValueError(f"confidence {confidence!r}; accepted: a number in (0, 1)")
    df1, df2 = split.n_sets - 1, split.n_runs - split.n_sets
    if df1 < 1 or df2 < 1 or not (split.msw > 0):
        return math.nan, math.nan
    f = split.msb / split.msw
    tail = (1 - confidence) / 2
    f_low, f_high = f / sps.f.ppf(1 - tail, df1, df2), f / sps.f.ppf(tail, df1, df2)

    def icc_at(x: float) -> float:
        return float(min(1.0, max(0.0, (x - 1) / (x - 1 + split.n0))))

    return icc_at(f_low), icc_at(f_high)


def optimal_seeds_per_set(between: float, within: float, set_cost: float) -> float:
    """Cochran's cost-optimal picker seeds a member set, sqrt(set_cost * within / between); ``set_cost``: what a
    new member set costs beyond its picker seeds, in picker seeds (>= 0). inf when between = 0 (more sets never
    help), 0 when within = 0 < between; NaN if either component is NaN or both are 0."""
    if set_cost < 0 or not math.isfinite(set_cost):
        raise ValueError(f"set_cost {set_cost!r}; accepted: a finite number of picker seeds >= 0")
    if not (math.isfinite(between) and math.isfinite(within)) or between + within == 0:
        return math.nan
    if between == 0:
        return math.inf
    return math.sqrt(set_cost * within / between)


def allocation(split: Split, seeds_per_set: float, set_cost: float) -> tuple[float, str]:
    """(n_opt, advice): where the next compute goes for a design of ``seeds_per_set`` picker seeds a set (the mean,
    for unequal sets) when a member set costs ``set_cost`` picker seeds besides its pickers (NaN: unknown). The
    advice names the level ("more picker seeds" | "more member sets" | "either: at the optimum" | "not estimable:
    ...")."""
    if math.isnan(set_cost):
        return math.nan, "not estimable: no cost of a member set (no job-cost model for this run)"
    n_opt = optimal_seeds_per_set(split.between, split.within, set_cost)
    if math.isnan(n_opt):
        return n_opt, f"not estimable: {split.note or 'no variance components'}"
    if math.isinf(n_opt):
        return n_opt, ("more picker seeds: no between-set variance estimated (0), so a new member set buys nothing "
                       "that a picker seed does not")
    if n_opt == 0:
        return n_opt, "more member sets: no within-set variance estimated (0), so picker seeds of a set agree"
    if math.isclose(n_opt, seeds_per_set, rel_tol=1e-9):
        return n_opt, "either: at the optimum"
    if n_opt > seeds_per_set:
        return n_opt, (f"more picker seeds: {seeds_per_set:g} a set is below the optimum {n_opt:.3g} (within-set "
                       f"variance dominates at this set cost)")
    return n_opt, (f"more member sets: {seeds_per_set:g} picker seeds a set is above the optimum {n_opt:.3g} "
                   f"(between-set variance dominates at this set cost)")


def member_set_runs(runs: Sequence[Run], families: Mapping[str, Sequence[str]]) -> pd.DataFrame:
    """The frame :func:`variance_split_table` reads: one row per picker run of a member set with a finite score
    (:func:`picker.stats.references.run_score`: its final-evaluation mean return), ``env``, ``family``,
    ``member_set`` (the set's position in ``families[family]``, i.e. its training-seed order), ``variant``,
    ``term``, ``seed``, ``score``. ``families``: scenario family -> member set names
    (:attr:`picker.config.Config.member_sets`)."""
    where = {name: (family, i) for family, names in families.items() for i, name in enumerate(names)}
    rows = [{"env": run.env, "family": where[run.scenario][0], "member_set": where[run.scenario][1],
             "variant": run.variant, "term": run.term, "seed": run.seed, "score": run_score(run)}
            for run in runs if run.kind == "picker" and run.scenario in where]
    frame = pd.DataFrame(rows, columns=["env", "family", "member_set", "variant", "term", "seed", "score"])
    return frame[np.isfinite(frame.score.to_numpy(dtype=float))].reset_index(drop=True)


def variance_split_table(runs: pd.DataFrame, *, set_costs: Mapping[tuple[str, str], float],
                         confidence: float) -> pd.DataFrame:
    """One row per (env, family, variant, term) of ``runs`` (columns ``env``, ``family`` (the scenario family:
    ``similar`` for ``similar-s0``, ...), ``member_set`` (which set: its training seed or its position), ``variant``,
    ``term``, ``seed`` (picker seed), ``score`` (a run's final return)); one row of ``runs`` per run.
    ``set_costs``: (env, family) -> what a new member set costs beyond its picker seeds, in picker seeds (NaN or
    missing: unknown, and the advice says so).

    Columns (:data:`picker.layout.TABLES` ``variance_split``): the keys, :class:`Split`'s fields,
    ``icc_low``/``icc_high`` (:func:`icc_interval` at ``confidence``), ``seeds_per_set`` (mean n_i), ``set_cost``,
    ``n_opt`` and ``advice`` (:func:`allocation`), ``method`` and ``assumes`` (with the interval's measured
    coverage, :func:`icc_coverage_words`). ``note`` is the split's, and on a row with an ICC interval also
    :data:`ICC_NOTE`: the interval assumes normality and under-covers on other shapes. Sets are taken in their
    order; the split does not depend on it."""
    rows = []
    for key, frame in runs.groupby(list(KEYS), sort=True):
        sets = [g["score"].to_numpy(dtype=float) for _, g in frame.sort_values(["member_set", "seed"])
                .groupby("member_set", sort=True)]
        split = variance_split(sets)
        low, high = icc_interval(split, confidence)
        per_set = split.n_runs / split.n_sets
        set_cost = float(set_costs.get((key[0], key[1]), math.nan))
        n_opt, advice = allocation(split, per_set, set_cost)
        note = "; ".join(part for part in (split.note, ICC_NOTE if math.isfinite(low) else "") if part)
        rows.append({**dict(zip(KEYS, key)), **asdict(split), "note": note, "icc_low": low, "icc_high": high,
                     "seeds_per_set": per_set, "set_cost": set_cost, "n_opt": n_opt, "advice": advice,
                     "method": "one-way random-effects ANOVA (moment estimates, unbalanced n0); ICC interval: "
                               f"Searle's F interval at {confidence:g}",
                     "assumes": "member sets and picker seeds independent draws; estimates unbiased for any "
                                "distribution; F test and ICC interval assume normal effects and errors (interval "
                                f"exact for equal seeds a set, approximate otherwise); {icc_coverage_words()}"})
    return pd.DataFrame(rows, columns=COLUMNS)
