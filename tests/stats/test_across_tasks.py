"""Error rates of the claims across tasks (picker/stats/claims/across.py) at T = 2..4 tasks and 4..12 seeds a task.

Seeded simulations on the coverage suite's shapes (tests/stats/test_coverage.py ``SHAPES``: minority collapses of
5-30%, bimodal, heavy and long tails, ties, shares), each task's bound at its shape's median, so that every task
is at the null's boundary (P(a run strictly beyond) = 1/2, or below it where ties sit at the bound). Each sim
gives task j of sim i the shape ``SHAPES[(i + j) % 10]``: tasks of different shapes side by side, every shape
in every position. A task's headline is what claims.csv carries: the claims' own typical part
(:func:`picker.stats.claims.sign_parts`, the exact sign test) at a fixed design of n seeds, or in a sequential
audit over the default's looks 4-12 the first look that decides (else the last), as the audit freezes it on one
task; or, as the audit runs a config of T tasks, the first look that decides at alpha / T, or at alpha when agreeing
seeds could not take it to alpha / T by the last look (:func:`picker.stats.claims.across.open_across`); its
counts are read back from that row (:func:`picker.stats.claims.across.headline_counts`) and the across-task
verdicts computed by :func:`picker.stats.claims.across.across`, the code claims_across_tasks.csv comes from.

What it checks (each within 3 Monte Carlo standard errors):

- every task false: "on every task: supported" <= alpha; "on at least one task: supported" (Bonferroni,
  alpha / T) <= alpha; the mean number of tasks "supported" at alpha <= T alpha;
- one task false and the others true (every run beyond: the least favourable case of an intersection),
  "on every task: supported" <= alpha with no correction;
- every task at theta = 1/2 taken as true (the limit from above, on the continuous shapes, where theta is
  exactly 1/2): "on every task: not supported" (Bonferroni) <= alpha;
- and, that the correction is needed: "some task supported at alpha", uncorrected, errs more than alpha;
- that the audit over T tasks can answer "on at least one task": with every task's runs beyond in 90% of seeds
  (a true claim), it is supported more often than when each task stops at its first decision at alpha.

``python tests/stats/test_across_tasks.py`` prints the table (docs/claims-audit.md quotes it).
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

from picker.stats import claims
from picker.stats.claims import Bound
from picker.stats.claims.across import TaskHeadline, across, headline_counts, open_across
from picker.stats.evidence import ACROSS
from picker.stats.tables import Settings

from test_coverage import ALPHA, SHAPES, least_favourable_bound

TASKS = (2, 3, 4)
#: the per-task designs: one look at 4, 5, 8 or 12 seeds; the default audit's looks 4..12 (group-sequential), each
#: task stopped at its first decision at alpha, or (TO_ALPHA_T) kept open to alpha / T as the audit of T tasks does
TO_ALPHA_T = "looks 4-12, to alpha/T"
DESIGNS = {"n=4": (4,), "n=5": (5,), "n=8": (8,), "n=12": (12,), "looks 4-12": tuple(range(4, 13)),
           TO_ALPHA_T: tuple(range(4, 13))}
#: P(a run beyond) on every task in the power column: a true claim
POWER_THETA = 0.9
SIMS = 2000
NAMES = sorted(SHAPES)


@lru_cache(maxsize=None)
def bounds() -> dict[str, tuple[float, float]]:
    """shape -> (its median, the bound of every task of that shape; P(a run strictly beyond it))."""
    out = {}
    for name in NAMES:
        b = least_favourable_bound(SHAPES[name])
        out[name] = (b, float(np.mean(SHAPES[name](np.random.default_rng(1), (400_000,)) > b)))
    return out


def task_headline(values: np.ndarray, bound: Bound, looks: tuple[int, ...],
                  memo: dict | None = None, tasks: int | tuple[int, ...] = 1) -> TaskHeadline:
    """One task's headline, as claims.csv carries it, from its seeds' values in order; ``tasks``: the T of the audit
    (a decision at alpha is kept open while agreeing seeds could take it to alpha / T), or several (T, S: open while
    any could gain, as the audit of tasks with member sets runs it). ``memo``: headlines by the
    seeds' pattern of beyond / not beyond (:func:`picker.stats.claims.beyond`), all a sign-test row depends on, so
    each pattern is judged once by the claims' code on the first values that show it (4,096 patterns at most)."""
    if memo is not None:
        key = (tuple(claims.beyond(values[:looks[-1]], bound)), looks, tasks)
        if key not in memo:
            memo[key] = task_headline(values, bound, looks, tasks=tasks)
        return memo[key]
    sequential = len(looks) > 1
    s = replace(Settings(), looks=looks if sequential else ())
    for n in looks:
        part = claims.sign_parts("k6", values[:n], bound, s, 1)[0]
        row = {"level": ACROSS, "method": part.method.name, "n": part.n, "measurement": part.estimate,
               "verdict": part.verdict}
        counts, used = headline_counts(row, [], s.looks, ALPHA)
        assert counts is not None  # an across-runs sign-test row always carries its counts
        head = TaskHeadline("", part.verdict, counts, used)
        if part.verdict != "inconclusive" and not any(open_across(head, t, ALPHA)
                                                      for t in (tasks if isinstance(tasks, tuple) else (tasks,))):
            break
    return head


def mcse_ceiling(p: float, sims: int) -> float:
    return p + 3 * math.sqrt(p * (1 - p) / sims)


@lru_cache(maxsize=None)
def error_rate_table(sims: int = SIMS, seed: int = 39, tasks: tuple[int, ...] = TASKS,
                     designs: tuple[str, ...] = tuple(DESIGNS)) -> tuple[dict, ...]:
    """One row per (design, T): the rates of each across-task verdict under the nulls above, for T in ``tasks``
    and the ``designs`` named (keys of DESIGNS; tests/stats/test_across_sets.py asks for member sets' S)."""
    rng = np.random.default_rng(seed)
    b = bounds()
    draws = {name: SHAPES[name](rng, (sims, max(tasks), 12)) for name in NAMES}
    continuous = [name for name in NAMES if abs(b[name][1] - 0.5) < 3e-3 and name not in ("ties", "discrete_shares")]
    true_draws = (rng.random((sims, max(tasks), 12)) < POWER_THETA).astype(float)  # 1: beyond the bound 0.5
    rows = []
    for design in designs:
        looks = DESIGNS[design]
        memo: dict = {}
        on_half = [i for i in range(sims) if all(NAMES[(i + j) % len(NAMES)] in continuous for j in range(max(tasks)))]
        for t in tasks:
            stop_at = t if design == TO_ALPHA_T else 1
            heads = [[task_headline(draws[NAMES[(i + j) % len(NAMES)]][i, j],
                                    Bound("above", low=b[NAMES[(i + j) % len(NAMES)]][0]), looks, memo, stop_at)
                      for j in range(t)] for i in range(sims)]
            true_task = task_headline(np.ones(12), Bound("above", low=0.0), looks, tasks=stop_at)  # every run beyond
            power = [across([task_headline(true_draws[i, j], Bound("above", low=0.5), looks, memo, stop_at)
                             for j in range(t)], ALPHA) for i in range(sims)]
            results = [across(h[:t], ALPHA) for h in heads]
            wrong = np.array([sum(task.verdict == "supported" for task in h[:t]) for h in heads], dtype=float)
            one_false = [across([h[0]] + [true_task] * (t - 1), ALPHA) for h in heads]
            rows.append({
                "design": design, "T": t, "sims": sims,
                "every_supported": float(np.mean([r.every == "supported" for r in results])),
                "any_supported": float(np.mean([r.any == "supported" for r in results])),
                "any_uncorrected": float(np.mean(wrong > 0)),
                "mean_wrong": float(wrong.mean()), "mean_wrong_se": float(wrong.std() / math.sqrt(sims)),
                "T_alpha": t * ALPHA,
                "every_supported_one_false": float(np.mean([r.every == "supported" for r in one_false])),
                "every_not_supported_at_half": float(np.mean([results[i].every == "not supported" for i in on_half]))
                if on_half else math.nan,
                "sims_at_half": len(on_half),
                "any_supported_power": float(np.mean([r.any == "supported" for r in power])),
            })
    return tuple(rows)


def format_table(rows: tuple[dict, ...]) -> str:
    """The table as markdown, one line per (design, T)."""
    head = ("| per-task design | T | every: supported | >= 1: supported (alpha/T) | >= 1 uncorrected | "
            "mean wrong supports | T alpha | every: supported, 1 false | every: not supported, theta -> 1/2 | "
            f">= 1: supported, every task true (P(beyond) = {POWER_THETA:g}) |")
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        lines.append(f"| {r['design']} | {r['T']} | {r['every_supported']:.4f} | {r['any_supported']:.4f} | "
                     f"{r['any_uncorrected']:.4f} | {r['mean_wrong']:.4f} | {r['T_alpha']:.2f} | "
                     f"{r['every_supported_one_false']:.4f} | {r['every_not_supported_at_half']:.4f} "
                     f"({r['sims_at_half']}) | {r['any_supported_power']:.4f} |")
    sims = rows[0]["sims"] if rows else 0
    lines.append(f"\n{sims} seeded sims per design (shapes: {', '.join(NAMES)}; task j of sim i has shape "
                 f"(i + j) mod {len(NAMES)}); alpha = {ALPHA:.2f}; ceiling alpha + 3 MCSE = "
                 f"{mcse_ceiling(ALPHA, sims):.4f}. The last column uses only the sims whose tasks all have a "
                 f"continuous shape (theta exactly 1/2), their number in brackets. '{TO_ALPHA_T}': each task "
                 f"kept open at alpha until alpha / T, as the sequential audit of T tasks runs it; the last column "
                 f"(a power, not an error): every task's runs beyond with probability {POWER_THETA:g}.")
    return "\n".join(lines)


ROWS = [(design, t) for design in DESIGNS for t in TASKS]


def _row(design: str, t: int) -> dict:
    return next(r for r in error_rate_table() if r["design"] == design and r["T"] == t)


def test_every_shape_puts_its_task_at_the_boundary() -> None:
    for name, (_, theta) in bounds().items():
        assert theta <= 0.5 + 3e-3, f"{name}: P(beyond) = {theta:.4f} > 1/2, the task would not be null"


@pytest.mark.parametrize("design,t", ROWS)
def test_across_task_verdicts_hold_alpha(design: str, t: int) -> None:
    r = _row(design, t)
    ceiling = mcse_ceiling(ALPHA, r["sims"])
    assert r["every_supported"] <= ceiling, f"{design}, T={t}: 'on every task' supported {r['every_supported']:.4f}"
    assert r["any_supported"] <= ceiling, f"{design}, T={t}: 'on at least one task' supported {r['any_supported']:.4f}"
    assert r["mean_wrong"] <= t * ALPHA + 3 * r["mean_wrong_se"], f"{design}, T={t}: {r['mean_wrong']:.4f} wrong supports"
    assert r["every_supported_one_false"] <= ceiling, f"{design}, T={t}: one false task, every: {r['every_supported_one_false']:.4f}"
    if r["sims_at_half"] >= 200:
        assert r["every_not_supported_at_half"] <= mcse_ceiling(ALPHA, r["sims_at_half"]), (
            f"{design}, T={t}: 'on every task' not supported at theta = 1/2: {r['every_not_supported_at_half']:.4f}")


def test_at_least_one_task_needs_the_correction() -> None:
    # "some task supported at alpha" with no correction errs more than alpha over 4 tasks, where each task's
    # test spends most of its alpha (the audit's looks; 5 of 5 at p = 1/32)
    for design in ("looks 4-12", "n=5"):
        r = _row(design, 4)
        assert r["any_uncorrected"] > mcse_ceiling(ALPHA, r["sims"]), f"{design}: uncorrected {r['any_uncorrected']:.4f}"


def test_the_audit_to_alpha_over_t_answers_at_least_one_task() -> None:
    # stopped at its first decision at alpha, a task rarely reaches alpha / T; kept open, "on at least one task"
    # is supported on a true claim, and (test_across_task_verdicts_hold_alpha) still holds alpha on a false one
    for t in TASKS:
        frozen, kept = _row("looks 4-12", t)["any_supported_power"], _row(TO_ALPHA_T, t)["any_supported_power"]
        assert kept > frozen + 0.3 and kept > 0.5, f"T={t}: kept open {kept:.4f}, frozen at alpha {frozen:.4f}"


if __name__ == "__main__":
    print(format_table(error_rate_table()))
