"""The four rliable tables (aggregates, improvement, profiles, efficiency) on normalised scores, runs = seeds."""

from __future__ import annotations

import multiprocessing
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from picker.stats import aggregate as agg
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.references import best_member, final_mean, run_score, scenario_configs, scenario_rewards
from picker.stats.settings import Settings, table_frame


def normalization(c: Collection, env: str, scenario: str, s: Settings) -> tuple[float, float, str]:
    """(random, reference, description); (0, 1, "none: ...") when either score is unavailable."""
    spec = s.reference_scores.get(env) or {}
    randoms = [final_mean(r) for r in c.runs if r.kind == "random_actions" and r.env == env and r.final_returns is not None]
    if randoms:
        random_score, random_src = float(np.mean(randoms)), f"random_actions mean over {len(randoms)} seeds"
    elif spec.get("random") is not None:
        random_score, random_src = float(spec["random"]), "env spec reference_scores.random"
    else:
        return 0.0, 1.0, "none: no random_actions runs and no env spec reference_scores"
    if s.reference == "env_spec":
        if spec.get("expert") is None:
            return 0.0, 1.0, "none: stats.reference is env_spec but the env spec has no reference_scores.expert"
        ref, ref_src = float(spec["expert"]), "env spec reference_scores.expert"
    else:
        name, values = best_member(c, env, scenario)
        if name:
            ref, ref_src = float(np.mean(values)), f"best member {name} final mean over {len(values)} seeds"
        else:
            rewards = scenario_rewards(c, env, scenario)
            if not rewards:
                return 0.0, 1.0, "none: no member baselines and no scenario rewards for the reference"
            name = max(rewards, key=rewards.get)
            ref, ref_src = rewards[name], f"best scenario member {name} reward"
    if ref == random_score:
        return 0.0, 1.0, f"none: reference ({ref_src}) equals random ({random_src})"
    return random_score, ref, f"(score - {random_score:.6g}) / ({ref:.6g} - {random_score:.6g}); random: {random_src}; reference: {ref_src}"


@dataclass(frozen=True)
class _Scored:
    """One (env, scenario)'s normalised run scores, the input of its four rliable tables (computed once)."""

    env: str
    scenario: str
    configs: dict[str, list[Run]]
    scores: dict[str, np.ndarray]
    rnd: float
    ref: float
    norm: str
    best_label: str | None  # "<scenario>/member-<best>" when that member has scores

    def info(self, label: str) -> Run:
        return self.configs[label][0]


def _scored(c: Collection, s: Settings) -> list[_Scored]:
    out = []
    for (env, scenario), configs in sorted(scenario_configs(c).items()):
        rnd, ref, norm = normalization(c, env, scenario, s)
        scores = {}
        for label, runs in sorted(configs.items()):
            values = [run_score(r) for r in runs if np.isfinite(run_score(r))]
            if values:
                scores[label] = agg.normalize(np.array(values)[:, None], rnd, ref)
        best, _ = best_member(c, env, scenario)
        best_label = f"{scenario}/member-{best}" if best and f"{scenario}/member-{best}" in scores else None
        out.append(_Scored(env, scenario, configs, scores, rnd, ref, norm, best_label))
    return out


def _aggregates_rows(g: _Scored, s: Settings) -> list[dict[str, Any]]:
    rows = []
    for label, result in agg.aggregate_metrics(g.scores, s.bootstrap_reps, s.confidence, s.seed).items():
        for metric, (est, lo, hi) in result.items():
            rows.append({"env": g.env, "scenario": g.scenario, "label": label, "kind": g.info(label).kind,
                         "variant": g.info(label).variant, "term": g.info(label).term, "metric": metric,
                         "estimate": est, "ci_low": lo, "ci_high": hi, "n_runs": g.scores[label].shape[0],
                         "normalization": g.norm})
    return rows


def _improvement_rows(g: _Scored, s: Settings) -> list[dict[str, Any]]:
    rows = []
    if g.best_label is None:
        return rows
    y = g.scores[g.best_label]
    for label, x in g.scores.items():
        if g.info(label).kind not in ("picker", "random_picker"):
            continue
        p, lo, hi = agg.probability_of_improvement(x, y, s.bootstrap_reps, s.confidence, s.seed)
        rows.append({"env": g.env, "scenario": g.scenario, "label": label, "variant": g.info(label).variant,
                     "term": g.info(label).term, "baseline": g.best_label, "probability": p, "ci_low": lo,
                     "ci_high": hi, "n_a": x.shape[0], "n_b": y.shape[0]})
    return rows


def _profiles_rows(g: _Scored, s: Settings) -> list[dict[str, Any]]:
    rows = []
    if not g.scores:
        return rows
    allv = np.concatenate([v.ravel() for v in g.scores.values()])
    taus = np.linspace(min(0.0, allv.min()), max(1.0, allv.max()), int(s.profile_points))
    for label, (frac, lo, hi) in agg.performance_profile(g.scores, taus, s.bootstrap_reps, s.confidence,
                                                         s.seed).items():
        for j, tau in enumerate(taus):
            rows.append({"env": g.env, "scenario": g.scenario, "label": label, "tau": float(tau),
                         "fraction": float(frac[j]), "ci_low": float(lo[j]), "ci_high": float(hi[j])})
    return rows


def _efficiency_rows(g: _Scored, s: Settings) -> list[dict[str, Any]]:
    rows = []
    for label, runs in sorted(g.configs.items()):
        curved = [r for r in runs if r.curve]
        if not curved:
            continue
        common = sorted(set.intersection(*[{p.step for p in r.curve} for r in curved]))
        if not common:
            continue
        if len(common) > s.efficiency_points:  # evenly spaced points, always the first and the last
            keep = np.unique(np.linspace(0, len(common) - 1, int(s.efficiency_points)).round().astype(int))
            common = [common[i] for i in keep]
        curves = np.array([[[next(p.mean for p in r.curve if p.step == st) for st in common]] for r in curved])
        iqm, lo, hi = agg.sample_efficiency({label: agg.normalize(curves, g.rnd, g.ref)}, s.bootstrap_reps,
                                            s.confidence, s.seed)[label]
        for j, st in enumerate(common):
            rows.append({"env": g.env, "scenario": g.scenario, "label": label, "variant": g.info(label).variant,
                         "term": g.info(label).term, "step": st, "iqm": float(iqm[j]), "ci_low": float(lo[j]),
                         "ci_high": float(hi[j]), "n_runs": len(curved), "normalization": g.norm})
    return rows


#: the four rliable tables, in the order :func:`rliable_tables` returns them, and what fills each per (env, scenario).
#: Every rliable call seeds its own bootstrap (:func:`picker.stats.aggregate.seeded_global_rng` with ``s.seed``), so
#: a table's rows do not depend on what ran before it.
_RLIABLE_ROWS = {"aggregates": _aggregates_rows, "improvement": _improvement_rows, "profiles": _profiles_rows,
                 "efficiency": _efficiency_rows}
RLIABLE_TABLES = tuple(_RLIABLE_ROWS)

#: what a forked worker of :func:`rliable_tables` reads (set in the parent just before the fork, never pickled)
_FORKED: tuple[list[_Scored], Settings] | None = None


def _forked_rows(task: tuple[int, str]) -> list[dict[str, Any]]:
    scored, s = _FORKED  # type: ignore[misc]
    index, table = task
    return _RLIABLE_ROWS[table](scored[index], s)


def rliable_tables(c: Collection, s: Settings, workers: int = 1) -> dict[str, pd.DataFrame]:
    """aggregates, improvement, profiles, efficiency: normalised scores, runs = seeds.

    The bootstrap (``stats.bootstrap_reps`` resamples of every configuration, rliable's metric called once per
    resample) is most of the stats job's CPU. Each (env, scenario, table) is independent and seeds its own
    bootstrap, so with ``workers`` > 1 they run in that many forked processes; the rows, and so the bytes, are the
    same as with one.
    """
    scored = _scored(c, s)
    tasks = [(i, table) for i in range(len(scored)) for table in RLIABLE_TABLES]
    if workers > 1 and len(tasks) > 1 and "fork" in multiprocessing.get_all_start_methods():
        global _FORKED
        _FORKED = (scored, s)
        try:
            with multiprocessing.get_context("fork").Pool(min(workers, len(tasks))) as pool:
                results = pool.map(_forked_rows, tasks, chunksize=1)
        finally:
            _FORKED = None
    else:
        results = [_RLIABLE_ROWS[table](scored[i], s) for i, table in tasks]
    rows: dict[str, list[dict[str, Any]]] = {table: [] for table in RLIABLE_TABLES}
    for (_, table), part in zip(tasks, results):
        rows[table].extend(part)
    return {table: table_frame(table, rows[table]) for table in RLIABLE_TABLES}
