"""rliable across strata: IQM, optimality gap, performance profiles and probability of improvement over tasks (envs)
or over member sets.

**Across tasks.** For a config whose claims run on >= 2 envs (tasks), each scenario run on >= 2 of them gets score
matrices (runs x tasks) of normalised scores, per task ``(score - random actions) / (best member - random actions)``
as :func:`picker.stats.rliable_tables.normalization` computes it (``stats.reference``), for

- the picker at each term, per variant (label ``<scenario>/<variant>/k<term>``, as the per-env tables),
- the best member of each task (label ``<scenario>/best-member``: on each task that task's best member baseline),
- the random picker at each term (``<scenario>/random/k<term>``).

A configuration's runs are the seeds it has on *every* task, in order (never chosen); a configuration missing on a
task is left out, and so is a task not built or without a normalisation (no random-actions score), which the
``normalization`` note names.
rliable's stratified bootstrap resamples runs within each task (:mod:`picker.stats.aggregate`).

**Across member sets.** With ``scenarios.per_seed`` each sub-policy training seed builds its own member set of a
scenario (``similar-s0``, ``similar-s1``, ...: :mod:`picker.scenarios.checks`), each with its own pickers and
baselines. A member set is a stratum as a task is (:data:`picker.stats.claims.across.SETS`), so each scenario
family with >= 2 member sets on one env gets the same matrices, (picker seeds x member sets), with the labels
named by the family (``similar/paper/k6``: on each set that set's ``similar-s<seed>/paper/k6``;
``similar/best-member``: on each set that set's own best member baseline). Normalised per member set: each set by
its own best member (``stats.reference: best_member``; ``env_spec``: the env's expert score) and the env's
random-actions score, which every set of the env shares. A configuration's picker seeds are those it has on every
set of the family, in order; a set not built (its members not split by its rule,
:mod:`picker.stats.scenario_checks`) or without a normalisation is left out, and so are a configuration missing on
a set and a picker seed missing on one: the ``normalization`` note names each. The stratified bootstrap resamples
picker seeds within each member set: a set whose runs agree adds no width. The sets are the few this run trained:
the intervals are over their picker seeds, not over the member sets the training could make.

Every row is **descriptive**: rliable's percentile bootstrap at 4-12 runs a stratum has no tested coverage in this
project (tests/stats/test_coverage.py tests the methods that decide), so the ``status`` column says "descriptive:
percentile bootstrap, coverage untested at n runs x T tasks; decides nothing" (across member sets "... at n picker
seeds x S member sets; ..."). The claims across tasks and across member sets are claims_across_tasks.csv's and
claims_across_sets.csv's (:mod:`picker.stats.claims.across`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from picker.stats import aggregate as agg
from picker.stats.claims.across import SETS, TASKS, Stratum
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.references import best_member, run_score, scenario_configs
from picker.stats.rliable_tables import normalization
from picker.stats.scenario_checks import not_built
from picker.stats.settings import Settings, table_frame

#: the tables of this module across tasks, in the order :func:`rliable_across_tasks` returns them
TASK_TABLES = ("aggregates_across_tasks", "improvement_across_tasks", "profiles_across_tasks")
#: the tables across member sets, in the order :func:`rliable_across_sets` returns them
SET_TABLES = ("aggregates_across_sets", "improvement_across_sets", "profiles_across_sets")
BEST = "best-member"


@dataclass(frozen=True)
class Over:
    """What one family of rliable tables is over: its strata (:class:`Stratum`: tasks, member sets), what a row of
    its matrices is called, its tables, and whether its ``normalization`` note names the configurations and seeds it
    left out (the member-set tables; the task tables' note names the tasks left out only, as it did before member
    sets, so that a config without them writes the bytes it wrote)."""

    stratum: Stratum
    runs: str
    tables: tuple[str, str, str]
    names_left_out: bool

    def counts(self, n_runs: int, n_strata: int) -> str:
        """"4 runs x 3 tasks", "4 picker seeds x 3 member sets"."""
        return f"{n_runs} {self.runs} x {self.stratum.counted(n_strata)}"


#: runs x tasks (envs)
OVER_TASKS = Over(TASKS, "runs", TASK_TABLES, names_left_out=False)
#: picker seeds x member sets of one scenario family on one env (``scenarios.per_seed``)
OVER_SETS = Over(SETS, "picker seeds", SET_TABLES, names_left_out=True)


def descriptive(n_runs: int, n_strata: int, over: Over = OVER_TASKS) -> str:
    """The ``status`` of every row: what the interval is, over what, and that it decides nothing."""
    return f"descriptive: percentile bootstrap, coverage untested at {over.counts(n_runs, n_strata)}; decides nothing"


@dataclass(frozen=True)
class Matrix:
    """One configuration's normalised scores across strata: ``scores[i, j]`` is seed ``seeds[i]`` on
    ``strata[j]`` (a task's env, a member set's scenario)."""

    label: str
    kind: str
    variant: str
    term: int | None
    scores: np.ndarray
    seeds: tuple[int, ...]
    strata: tuple[str, ...]


@dataclass(frozen=True)
class Group:
    """The matrices of one scenario over the tasks that have it (``env`` None), or of one scenario family over its
    member sets on ``env``, with a normalisation; and what was left out (in ``normalization``)."""

    env: str | None
    scenario: str
    strata: tuple[str, ...]
    matrices: dict[str, Matrix]
    normalization: str


@dataclass(frozen=True)
class _Cell:
    """One stratum of a group: its name in the tables, and the (env, scenario) its runs are of."""

    name: str
    env: str
    scenario: str


#: a stratum's configurations: label (in the group's words) -> (kind, variant, term, seed -> score)
_Labels = dict[str, tuple[str, str, int | None, dict[int, float]]]


def _by_seed(runs: list[Run]) -> dict[int, float]:
    return {int(r.seed): run_score(r) for r in runs if r.seed is not None and np.isfinite(run_score(r))}


def _labels(c: Collection, configs: Mapping[str, list[Run]], cell: _Cell, group: str) -> _Labels:
    """The stratum's pickers, random pickers and best member, labelled as the group names them: ``<group>/...`` for
    its own ``<scenario>/...`` (the same label across tasks, the family's across member sets)."""
    out: _Labels = {}
    for label, runs in configs.items():
        if runs[0].kind in ("picker", "random_picker"):
            out[group + label[len(cell.scenario):]] = (runs[0].kind, runs[0].variant, runs[0].term, _by_seed(runs))
    best, _ = best_member(c, cell.env, cell.scenario)
    if best and f"{cell.scenario}/member-{best}" in configs:
        out[f"{group}/{BEST}"] = ("member", "", None, _by_seed(configs[f"{cell.scenario}/member-{best}"]))
    return out


def _group(c: Collection, s: Settings, configs: Mapping[tuple[str, str], dict[str, list[Run]]],
           unbuilt: Mapping[tuple[str, str], str], env: str | None, group: str, cells: Sequence[_Cell],
           over: Over) -> Group | None:
    """The group's matrices over those of ``cells`` built and normalised (None below 2 of them, or without a
    configuration on every one)."""
    used, norms, left_out = [], [], []
    for cell in cells:
        if (cell.env, cell.scenario) in unbuilt:
            left_out.append(f"{cell.name} left out (not built: its members not split by the rule)")
            continue
        rnd, ref, norm = normalization(c, cell.env, cell.scenario, s)
        if norm.startswith("none"):
            left_out.append(f"{cell.name} left out ({norm})")
        else:
            used.append((cell, rnd, ref))
            norms.append(f"{cell.name}: {norm}")
    if len(used) < 2:
        return None
    per_stratum = [_labels(c, configs[(cell.env, cell.scenario)], cell, group) for cell, _, _ in used]
    names = tuple(cell.name for cell, _, _ in used)
    everywhere = set.intersection(*[set(labels) for labels in per_stratum])
    matrices, dropped = {}, []
    for label in sorted(set.union(*[set(labels) for labels in per_stratum])):
        if label not in everywhere:
            missing = [name for name, labels in zip(names, per_stratum) if label not in labels]
            dropped.append(f"{label} left out (not on {' '.join(missing)})")
            continue
        by_stratum = [labels[label][3] for labels in per_stratum]
        seeds = tuple(sorted(set.intersection(*[set(by_seed) for by_seed in by_stratum])))
        lost = sorted(set.union(*[set(by_seed) for by_seed in by_stratum]) - set(seeds))
        if not seeds:
            dropped.append(f"{label} left out (no seed on every {over.stratum.noun})")
            continue
        if lost:
            dropped.append(f"{label}: seed{'s' if len(lost) > 1 else ''} {' '.join(map(str, lost))} left out "
                           f"(not on every {over.stratum.noun})")
        columns = [agg.normalize(np.array([by_seed[seed] for seed in seeds]), rnd, ref)
                   for by_seed, (_, rnd, ref) in zip(by_stratum, used)]
        kind, variant, term, _ = per_stratum[0][label]
        matrices[label] = Matrix(label, kind, variant, term, np.column_stack(columns), seeds, names)
    if not matrices:
        return None
    notes = norms + left_out + (dropped if over.names_left_out else [])
    return Group(env, group, names, matrices, "; ".join(notes))


def score_matrices(c: Collection, s: Settings, tasks: Sequence[str] | None = None) -> list[Group]:
    """Every scenario run on >= 2 of ``tasks`` (default: every env with a scenario) with a normalisation: its
    configurations' (runs x tasks) matrices, runs = the seeds common to every task, in order. A task where the
    scenario is not built (:mod:`picker.stats.scenario_checks`) is left out, and the normalisation note says so."""
    configs = scenario_configs(c)
    envs = list(tasks) if tasks is not None else sorted({env for env, _ in configs})
    unbuilt = not_built(c, *s.checks)
    out = []
    for scenario in sorted({sc for _, sc in configs}):
        cells = [_Cell(env, env, scenario) for env in envs if (env, scenario) in configs]
        g = _group(c, s, configs, unbuilt, None, scenario, cells, OVER_TASKS)
        if g is not None:
            out.append(g)
    return out


def set_matrices(c: Collection, s: Settings, families: Mapping[str, Sequence[str]]) -> list[Group]:
    """Every (env, scenario family) with >= 2 member sets built and normalised on that env: its configurations'
    (picker seeds x member sets) matrices, picker seeds = those common to every set, in order. ``families``: scenario
    family -> its member sets' scenario names, in training-seed order (:attr:`picker.config.Config.member_sets`)."""
    configs = scenario_configs(c)
    unbuilt = not_built(c, *s.checks)
    out = []
    for env in sorted({env for env, _ in configs}):
        for family in sorted(families):
            cells = [_Cell(name, env, name) for name in families[family] if (env, name) in configs]
            g = _group(c, s, configs, unbuilt, env, family, cells, OVER_SETS)
            if g is not None:
                out.append(g)
    return out


def _keys(g: Group, over: Over, n_strata: int) -> dict[str, Any]:
    """What names a row's group and strata: (env,) scenario, n_tasks and tasks (n_sets and sets)."""
    col = over.stratum.column
    return {**({"env": g.env} if g.env is not None else {}), "scenario": g.scenario,
            f"n_{col}s": n_strata, f"{col}s": " ".join(g.strata)}


def _aggregates(g: Group, s: Settings, over: Over) -> list[dict[str, Any]]:
    rows = []
    results = agg.aggregate_metrics({label: m.scores for label, m in g.matrices.items()}, s.bootstrap_reps,
                                    s.confidence, s.seed)
    for label, result in results.items():
        m = g.matrices[label]
        for metric, (est, lo, hi) in result.items():
            rows.append({**_keys(g, over, len(m.strata)), "label": label, "kind": m.kind, "variant": m.variant,
                         "term": m.term, "metric": metric, "estimate": est, "ci_low": lo, "ci_high": hi,
                         "n_runs": len(m.seeds), "seeds": " ".join(map(str, m.seeds)),
                         "normalization": g.normalization, "status": descriptive(len(m.seeds), len(m.strata), over)})
    return rows


def _improvement(g: Group, s: Settings, over: Over) -> list[dict[str, Any]]:
    rows = []
    for label, x in g.matrices.items():
        if x.kind != "picker":
            continue
        for baseline in (f"{g.scenario}/{BEST}", f"{g.scenario}/random/k{x.term}"):
            y = g.matrices.get(baseline)
            if y is None:
                continue
            p, lo, hi = agg.probability_of_improvement(x.scores, y.scores, s.bootstrap_reps, s.confidence, s.seed)
            rows.append({**_keys(g, over, len(x.strata)), "label": label, "variant": x.variant, "term": x.term,
                         "baseline": baseline, "probability": p, "ci_low": lo, "ci_high": hi, "n_a": len(x.seeds),
                         "n_b": len(y.seeds),
                         "status": descriptive(min(len(x.seeds), len(y.seeds)), len(x.strata), over)})
    return rows


def _profiles(g: Group, s: Settings, over: Over) -> list[dict[str, Any]]:
    allv = np.concatenate([m.scores.ravel() for m in g.matrices.values()])
    taus = np.linspace(min(0.0, allv.min()), max(1.0, allv.max()), int(s.profile_points))
    rows = []
    profiles = agg.performance_profile({label: m.scores for label, m in g.matrices.items()}, taus, s.bootstrap_reps,
                                       s.confidence, s.seed)
    for label, (frac, lo, hi) in profiles.items():
        m = g.matrices[label]
        for j, tau in enumerate(taus):
            rows.append({**_keys(g, over, len(m.strata)), "label": label, "tau": float(tau),
                         "fraction": float(frac[j]), "ci_low": float(lo[j]), "ci_high": float(hi[j]),
                         "n_runs": len(m.seeds), "status": descriptive(len(m.seeds), len(m.strata), over)})
    return rows


def _tables(groups: Sequence[Group], s: Settings, over: Over) -> dict[str, pd.DataFrame]:
    """The three tables of ``over`` (aggregates, improvement, profiles) over ``groups``; header only without."""
    rows: dict[str, list[dict[str, Any]]] = {name: [] for name in over.tables}
    for g in groups:
        for name, fill in zip(over.tables, (_aggregates, _improvement, _profiles)):
            rows[name].extend(fill(g, s, over))
    return {name: table_frame(name, rows[name]) for name in over.tables}


def rliable_across_tasks(c: Collection, s: Settings, tasks: Sequence[str] | None = None) -> dict[str, pd.DataFrame]:
    """aggregates_across_tasks, improvement_across_tasks, profiles_across_tasks over ``tasks`` (the config's task
    envs); header only below 2 tasks or where no scenario runs on 2 of them."""
    groups = score_matrices(c, s, tasks) if tasks is None or len(tasks) >= 2 else []
    return _tables(groups, s, OVER_TASKS)


def rliable_across_sets(c: Collection, s: Settings, families: Mapping[str, Sequence[str]]) -> dict[str, pd.DataFrame]:
    """aggregates_across_sets, improvement_across_sets, profiles_across_sets over each scenario family's member sets
    on each env (``families``: :attr:`picker.config.Config.member_sets`); header only without member sets, or where
    no family has 2 sets built on an env. Columns: the task tables' with ``env`` added and ``task`` read as
    ``set``."""
    return _tables(set_matrices(c, s, families) if families else [], s, OVER_SETS)
