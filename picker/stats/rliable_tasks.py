"""rliable across tasks: IQM, optimality gap, performance profiles and probability of improvement over the envs.

For a config whose claims run on >= 2 envs (tasks), each scenario run on >= 2 of them gets score matrices
(runs x tasks) of normalised scores, per task ``(score - random actions) / (best member - random actions)`` as
:func:`picker.stats.rliable_tables.normalization` computes it (``stats.reference``), for

- the picker at each term, per variant (label ``<scenario>/<variant>/k<term>``, as the per-env tables),
- the best member of each task (label ``<scenario>/best-member``: on each task that task's best member baseline),
- the random picker at each term (``<scenario>/random/k<term>``).

A configuration's runs are the seeds it has on *every* task, in order (never chosen); a configuration missing on a
task, and a task without a normalisation (no random-actions score), are left out, and the table says which.
rliable's stratified bootstrap resamples runs within each task (:mod:`picker.stats.aggregate`).

Every row is **descriptive**: rliable's percentile bootstrap at 4-12 runs a task has no tested coverage in this
project (tests/stats/test_coverage.py tests the methods that decide), so the ``status`` column says "descriptive:
percentile bootstrap, coverage untested at n runs x T tasks; decides nothing". The claims across tasks are
claims_across_tasks.csv's (:mod:`picker.stats.claims.across`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from picker.stats import aggregate as agg
from picker.stats.collect import Collection
from picker.stats.references import best_member, run_score, scenario_configs
from picker.stats.rliable_tables import normalization
from picker.stats.scenario_checks import not_built
from picker.stats.settings import Settings, table_frame

#: the tables of this module, in the order :func:`rliable_across_tasks` returns them
TASK_TABLES = ("aggregates_across_tasks", "improvement_across_tasks", "profiles_across_tasks")
BEST = "best-member"


def descriptive(n_runs: int, n_tasks: int) -> str:
    """The ``status`` of every row: what the interval is and that it decides nothing."""
    return (f"descriptive: percentile bootstrap, coverage untested at {n_runs} runs x {n_tasks} tasks; "
            f"decides nothing")


@dataclass(frozen=True)
class Matrix:
    """One configuration's normalised scores across tasks: ``scores[i, j]`` is seed ``seeds[i]`` on ``tasks[j]``."""

    label: str
    kind: str
    variant: str
    term: int | None
    scores: np.ndarray
    seeds: tuple[int, ...]
    tasks: tuple[str, ...]


@dataclass(frozen=True)
class Scenario:
    """A scenario's matrices over the tasks that have it (with a normalisation), and what was left out."""

    scenario: str
    tasks: tuple[str, ...]
    matrices: dict[str, Matrix]
    normalization: str


def _by_seed(runs: list[Any]) -> dict[int, float]:
    return {int(r.seed): run_score(r) for r in runs if r.seed is not None and np.isfinite(run_score(r))}


def score_matrices(c: Collection, s: Settings, tasks: Sequence[str] | None = None) -> list[Scenario]:
    """Every scenario run on >= 2 of ``tasks`` (default: every env with a scenario) with a normalisation: its
    configurations' (runs x tasks) matrices, runs = the seeds common to every task, in order. A task where the
    scenario is not built (:mod:`picker.stats.scenario_checks`) is left out, and the normalisation note says so."""
    configs = scenario_configs(c)
    envs = list(tasks) if tasks is not None else sorted({env for env, _ in configs})
    unbuilt = not_built(c, *s.checks)
    out = []
    for scenario in sorted({sc for _, sc in configs}):
        used, norms, left_out = [], [], []
        for env in envs:
            if (env, scenario) not in configs:
                continue
            if (env, scenario) in unbuilt:
                left_out.append(f"{env} left out (not built: its members not split by the rule)")
                continue
            rnd, ref, norm = normalization(c, env, scenario, s)
            if norm.startswith("none"):
                left_out.append(f"{env} left out ({norm})")
            else:
                used.append((env, rnd, ref))
                norms.append(f"{env}: {norm}")
        if len(used) < 2:
            continue
        per_task: list[dict[str, tuple[str, str, int | None, dict[int, float]]]] = []
        for env, _, _ in used:
            labels: dict[str, tuple[str, str, int | None, dict[int, float]]] = {}
            for label, runs in configs[(env, scenario)].items():
                if runs[0].kind in ("picker", "random_picker"):
                    labels[label] = (runs[0].kind, runs[0].variant, runs[0].term, _by_seed(runs))
            best, _ = best_member(c, env, scenario)
            if best and f"{scenario}/member-{best}" in configs[(env, scenario)]:
                labels[f"{scenario}/{BEST}"] = ("member", "", None, _by_seed(configs[(env, scenario)][f"{scenario}/member-{best}"]))
            per_task.append(labels)
        matrices = {}
        for label in sorted(set.intersection(*[set(labels) for labels in per_task])):
            seeds = tuple(sorted(set.intersection(*[set(labels[label][3]) for labels in per_task])))
            if not seeds:
                continue
            columns = [agg.normalize(np.array([labels[label][3][seed] for seed in seeds]), rnd, ref)
                       for labels, (_, rnd, ref) in zip(per_task, used)]
            kind, variant, term, _ = per_task[0][label]
            matrices[label] = Matrix(label, kind, variant, term, np.column_stack(columns), seeds,
                                     tuple(env for env, _, _ in used))
        if matrices:
            out.append(Scenario(scenario, tuple(env for env, _, _ in used), matrices, "; ".join(norms + left_out)))
    return out


def _aggregates(g: Scenario, s: Settings) -> list[dict[str, Any]]:
    rows = []
    results = agg.aggregate_metrics({label: m.scores for label, m in g.matrices.items()}, s.bootstrap_reps,
                                    s.confidence, s.seed)
    for label, result in results.items():
        m = g.matrices[label]
        for metric, (est, lo, hi) in result.items():
            rows.append({"scenario": g.scenario, "label": label, "kind": m.kind, "variant": m.variant, "term": m.term,
                         "metric": metric, "estimate": est, "ci_low": lo, "ci_high": hi, "n_runs": len(m.seeds),
                         "n_tasks": len(m.tasks), "tasks": " ".join(m.tasks), "seeds": " ".join(map(str, m.seeds)),
                         "normalization": g.normalization, "status": descriptive(len(m.seeds), len(m.tasks))})
    return rows


def _improvement(g: Scenario, s: Settings) -> list[dict[str, Any]]:
    rows = []
    for label, x in g.matrices.items():
        if x.kind != "picker":
            continue
        for baseline in (f"{g.scenario}/{BEST}", f"{g.scenario}/random/k{x.term}"):
            y = g.matrices.get(baseline)
            if y is None:
                continue
            p, lo, hi = agg.probability_of_improvement(x.scores, y.scores, s.bootstrap_reps, s.confidence, s.seed)
            rows.append({"scenario": g.scenario, "label": label, "variant": x.variant, "term": x.term,
                         "baseline": baseline, "probability": p, "ci_low": lo, "ci_high": hi, "n_a": len(x.seeds),
                         "n_b": len(y.seeds), "n_tasks": len(x.tasks), "tasks": " ".join(x.tasks),
                         "status": descriptive(min(len(x.seeds), len(y.seeds)), len(x.tasks))})
    return rows


def _profiles(g: Scenario, s: Settings) -> list[dict[str, Any]]:
    allv = np.concatenate([m.scores.ravel() for m in g.matrices.values()])
    taus = np.linspace(min(0.0, allv.min()), max(1.0, allv.max()), int(s.profile_points))
    rows = []
    profiles = agg.performance_profile({label: m.scores for label, m in g.matrices.items()}, taus, s.bootstrap_reps,
                                       s.confidence, s.seed)
    for label, (frac, lo, hi) in profiles.items():
        m = g.matrices[label]
        for j, tau in enumerate(taus):
            rows.append({"scenario": g.scenario, "label": label, "tau": float(tau), "fraction": float(frac[j]),
                         "ci_low": float(lo[j]), "ci_high": float(hi[j]), "n_runs": len(m.seeds),
                         "n_tasks": len(m.tasks), "tasks": " ".join(m.tasks),
                         "status": descriptive(len(m.seeds), len(m.tasks))})
    return rows


def rliable_across_tasks(c: Collection, s: Settings, tasks: Sequence[str] | None = None) -> dict[str, pd.DataFrame]:
    """aggregates_across_tasks, improvement_across_tasks, profiles_across_tasks over ``tasks`` (the config's task
    envs); header only below 2 tasks or where no scenario runs on 2 of them."""
    rows: dict[str, list[dict[str, Any]]] = {name: [] for name in TASK_TABLES}
    if tasks is None or len(tasks) >= 2:
        for g in score_matrices(c, s, tasks):
            for name, fill in zip(TASK_TABLES, (_aggregates, _improvement, _profiles)):
                rows[name].extend(fill(g, s))
    return {name: table_frame(name, rows[name]) for name in TASK_TABLES}
