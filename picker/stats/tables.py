"""Build every stats table (pandas DataFrames) from a :class:`~picker.stats.collect.Collection`.

Column meanings are documented in ``picker/stats/__init__.py``.
"""

from __future__ import annotations

import itertools
import multiprocessing

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from picker import layout
from picker.config import schema_default
from picker.stats import aggregate as agg
from picker.stats import paper, significance
from picker.stats.collect import Collection
from picker.stats.evidence import Sample
from picker.stats.ingest import Run
from picker.stats.intervals import betting_ci

KEYS = list(layout.KEYS)
#: table -> columns, from the registry in picker/layout.py
COLUMNS: dict[str, list[str]] = {name: list(table.columns) for name, table in layout.TABLES.items()}


@dataclass(frozen=True)
class Settings:
    """Statistics settings (the config's ``stats`` section); every default is the config schema's."""

    confidence: float = schema_default("stats.confidence")
    bootstrap_reps: int = schema_default("stats.bootstrap_reps")
    seed: int = schema_default("stats.seed")
    moving_average: int = schema_default("stats.moving_average")
    reference: str = schema_default("stats.reference")  # best_member | env_spec
    profile_points: int = schema_default("stats.profile_points")
    efficiency_points: int = schema_default("stats.efficiency_points")  # at most this many evenly spaced steps per efficiency curve
    within: float = schema_default("stats.claims.within")  # claim C1: picker within +-within of its sub-policies
    even_tolerance: float = schema_default("stats.claims.even_tolerance")  # claim C2: largest share at most 1/M + this
    greedy_share: float = schema_default("stats.claims.greedy_share")  # claim C3: share of the best member above this
    synergy_terms: tuple[int, int] = tuple(schema_default("stats.claims.synergy_terms"))  # claim C4: terms in this closed range
    long_term: int = schema_default("stats.claims.long_term")  # claim C5: terms above this are "too long"
    oracle_share: float = schema_default("stats.claims.oracle_share")  # claim C6: the picker reaches this share of the oracle's return
    affordable_seeds: int = schema_default("stats.claims.affordable_seeds")  # claims: "seeds it would take" beyond this are not affordable
    affordable_episodes: int = schema_default("stats.claims.affordable_episodes")  # claims: likewise for episodes at the within-run level
    reference_scores: dict[str, dict[str, float]] = field(default_factory=dict)  # env -> {random, expert}
    #: the sequential audit's planned cumulative seed counts (picker/audit/plan.py); () for a fixed design
    looks: tuple[int, ...] = ()
    #: picker seeds at the look the claims are computed at (the sequential audit's; 0 for a fixed design)
    n_seeds: int = 0

    def looks_valid(self, valid_from: int, n: int) -> int:
        """How many of the planned looks a method valid from ``valid_from`` can decide at, for a part with ``n``
        samples at this look (``n / n_seeds`` samples per seed, e.g. C5's runs of several terms): the number of
        intervals a Bonferroni correction over looks divides alpha among. 1 for a fixed design."""
        if not self.looks:
            return 1
        per_seed = max(1.0, n / self.n_seeds) if self.n_seeds else 1.0
        return max(1, sum(1 for m in self.looks if m * per_seed >= valid_from))

    @classmethod
    def from_config(cls, section: dict[str, Any] | None, reference_scores: dict[str, dict[str, float]]) -> "Settings":
        s = dict(section or {})
        claims = dict(s.pop("claims", {}) or {})
        fields = {k: v for k, v in s.items() if k in cls.__dataclass_fields__}
        fields.update({k: v for k, v in claims.items() if k in cls.__dataclass_fields__})
        if "synergy_terms" in fields:
            fields["synergy_terms"] = tuple(int(t) for t in fields["synergy_terms"])
        return cls(**fields, reference_scores=reference_scores)


def _frame(name: str, rows: list[dict[str, Any]]) -> pd.DataFrame:
    frame = pd.DataFrame(rows, columns=COLUMNS[name]) if rows else pd.DataFrame(columns=COLUMNS[name])
    return frame


def final_mean(run: Run) -> float:
    return float(np.mean(run.final_returns)) if run.final_returns is not None else float("nan")


def run_score(run: Run) -> float:
    """A run's score for aggregates: its final-evaluation mean, else its last curve point's mean."""
    if run.final_returns is not None:
        return final_mean(run)
    return run.curve[-1].mean if run.curve else float("nan")


# ---------------- per-episode, per-point and per-run tables ----------------
def episodes_table(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        keys = run.keys()
        for p in run.curve:
            if p.returns is None:
                continue
            for e, ret in enumerate(p.returns):
                rows.append({**keys, "phase": "curve", "step": p.step, "eval_index": p.eval_index, "episode": e,
                             "return": float(ret), "length": None if p.lengths is None else int(p.lengths[e])})
        if run.final_returns is not None:
            for e, ret in enumerate(run.final_returns):
                rows.append({**keys, "phase": "final", "step": None, "eval_index": None, "episode": e, "return": float(ret),
                             "length": None if run.final_lengths is None else int(run.final_lengths[e])})
    return _frame("episodes", rows)


def evaluations_table(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        keys = run.keys()
        for p in run.curve:
            rows.append({**keys, "phase": "curve", "step": p.step, "eval_index": p.eval_index, "mean": p.mean,
                         "std": p.std, "n_episodes": p.n_episodes})
        if run.final_returns is not None:
            rows.append({**keys, "phase": "final", "step": None, "eval_index": None, "mean": final_mean(run),
                         "std": float(np.std(run.final_returns)), "n_episodes": int(run.final_returns.size)})
    return _frame("evaluations", rows)


def runs_table(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        has_final = run.final_returns is not None
        rows.append({"env": run.env, "kind": run.kind, "label": run.label, "scenario": run.scenario,
                     "variant": run.variant, "term": run.term, "algo": run.algo, "arch": run.arch, "member": run.member,
                     "seed": run.seed, "final_mean": final_mean(run) if has_final else None,
                     "final_std": float(np.std(run.final_returns)) if has_final else None,
                     "final_episodes": int(run.final_returns.size) if has_final else None,
                     "last_curve_mean": run.curve[-1].mean if run.curve else None,
                     "last_curve_std": run.curve[-1].std if run.curve else None, "source": run.source})
    return _frame("runs", rows)


def _group(runs: list[Run]) -> dict[tuple, list[Run]]:
    groups: dict[tuple, list[Run]] = {}
    for run in runs:
        groups.setdefault((run.env, run.kind, run.label, run.scenario, run.variant, run.term, run.algo, run.arch,
                           run.source), []).append(run)
    return groups


def curves_table(runs: list[Run], s: Settings) -> pd.DataFrame:
    rows = []
    for (env, kind, label, scenario, variant, term, algo, arch, _), group in _group(runs).items():
        per_step: dict[int, list[float]] = {}
        for run in group:
            for p in run.curve:
                per_step.setdefault(p.step, []).append(p.mean)
        if not per_step:
            continue
        steps = sorted(per_step)
        means = [float(np.mean(per_step[st])) for st in steps]
        cis = [paper.t_interval(per_step[st], s.confidence) for st in steps]
        lows, highs = [c[0] for c in cis], [c[1] for c in cis]
        ma, lo_ma, hi_ma = (paper.moving_average(v, s.moving_average) for v in (means, lows, highs))
        for i, st in enumerate(steps):
            rows.append({"env": env, "kind": kind, "label": label, "scenario": scenario, "variant": variant,
                         "term": term, "algo": algo, "arch": arch, "step": st, "n_seeds": len(per_step[st]),
                         "mean": means[i], "ci_low": lows[i], "ci_high": highs[i], "mean_ma": ma[i],
                         "ci_low_ma": lo_ma[i], "ci_high_ma": hi_ma[i]})
    return _frame("curves", rows)


# ---------------- selections ----------------
def selections_table(runs: list[Run]) -> pd.DataFrame:
    rows = []
    for run in runs:
        if run.selections is None or run.selections.empty:
            continue
        sel = run.selections.copy()
        sel["_step"] = sel["step"].fillna(-1)
        totals = sel.groupby(["phase", "_step"])["env_steps"].transform("sum")
        sel["share"] = np.where(totals > 0, sel["env_steps"] / totals.where(totals > 0, 1), np.nan)
        for r in sel.to_dict("records"):
            rows.append({"env": run.env, "scenario": run.scenario, "variant": run.variant, "term": run.term,
                         "seed": run.seed, "phase": r["phase"], "step": r["step"], "member": r["member"],
                         "decisions": r["decisions"], "env_steps": r["env_steps"], "share": r["share"]})
    return _frame("selections", rows)


def per_seed_shares(selections: pd.DataFrame) -> pd.DataFrame:
    """One row per (env, scenario, variant, term, seed, phase, member): env steps and share of that phase.

    train: the last cumulative block (all of training); eval: summed over every curve evaluation;
    final: the final evaluation.
    """
    if selections.empty:
        return pd.DataFrame(columns=["env", "scenario", "variant", "term", "seed", "phase", "member", "env_steps", "share"])
    sel = selections.copy()
    sel["_step"] = sel["step"].fillna(-1)
    keys = ["env", "scenario", "variant", "term", "seed"]
    parts = []
    train = sel[sel.phase == "train"]
    if not train.empty:
        last = train.groupby(keys, dropna=False)["_step"].transform("max")
        parts.append(train[train["_step"] == last])
    parts.append(sel[sel.phase.isin(["eval", "final"])])
    sel = pd.concat(parts)
    out = sel.groupby(keys + ["phase", "member"], dropna=False, as_index=False)["env_steps"].sum()
    total = out.groupby(keys + ["phase"], dropna=False)["env_steps"].transform("sum")
    out["share"] = np.where(total > 0, out["env_steps"] / total.where(total > 0, 1), np.nan)
    return out


def selection_summary_table(selections: pd.DataFrame, s: Settings) -> pd.DataFrame:
    shares = per_seed_shares(selections)
    rows = []
    for (env, scenario, variant, term, phase, member), g in shares.groupby(
            ["env", "scenario", "variant", "term", "phase", "member"], dropna=False):
        values = g.sort_values("seed")["share"].dropna().to_numpy()  # seeds in order: the betting interval reads a sequence
        lo, hi = betting_ci(values, (0.0, 1.0), s.confidence) if values.size else (np.nan, np.nan)
        rows.append({"env": env, "scenario": scenario, "variant": variant, "term": term, "phase": phase,
                     "member": member, "env_steps_mean": float(g["env_steps"].mean()),
                     "share_mean": float(values.mean()) if values.size else np.nan,
                     "share_ci_low": lo, "share_ci_high": hi, "n_seeds": int(values.size)})
    return _frame("selection_summary", rows)


# ---------------- scenario references ----------------
def scenario_rewards(c: Collection, env: str, scenario: str) -> dict[str, float]:
    """Member -> reward that chose it (scenario json), else member -> mean final over seeds of the member baseline."""
    record = c.scenarios.get(env, {}).get(scenario)
    if record:
        return {str(m["name"]): float(m["mean"]) for m in record["members"]}
    out: dict[str, list[float]] = {}
    for run in c.runs:
        if run.kind == "member" and run.env == env and run.scenario == scenario and run.final_returns is not None:
            out.setdefault(run.member, []).append(final_mean(run))
    return {k: float(np.mean(v)) for k, v in out.items()}


def best_member(c: Collection, env: str, scenario: str) -> tuple[str, list[float]]:
    """(name, per-seed final means) of the member baseline with the highest mean over seeds; ("", []) if none."""
    by_member: dict[str, list[float]] = {}
    for run in c.runs:
        if run.kind == "member" and run.env == env and run.scenario == scenario and run.final_returns is not None:
            by_member.setdefault(run.member, []).append(final_mean(run))
    if not by_member:
        return "", []
    name = max(sorted(by_member), key=lambda m: np.mean(by_member[m]))
    return name, by_member[name]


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


def _scenario_configs(c: Collection) -> dict[tuple[str, str], dict[str, list[Run]]]:
    """(env, scenario) -> label -> runs of the scenario's kinds (picker, member, random_picker)."""
    out: dict[tuple[str, str], dict[str, list[Run]]] = {}
    for run in c.runs:
        if run.kind in ("picker", "member", "random_picker") and run.scenario:
            out.setdefault((run.env, run.scenario), {}).setdefault(run.label, []).append(run)
    return out


# ---------------- figure 6 ----------------
def figure6_table(c: Collection, s: Settings) -> pd.DataFrame:
    rows = []
    groups: dict[tuple, list[Run]] = {}
    for run in c.runs:
        if run.kind == "picker":
            groups.setdefault((run.env, run.scenario, run.variant, run.term), []).append(run)
    for (env, scenario, variant, term), group in sorted(groups.items(), key=lambda kv: str(kv[0])):
        rewards = scenario_rewards(c, env, scenario)
        if not rewards:
            continue
        lo, avg, hi = paper.thresholds(list(rewards.values()))
        row: dict[str, Any] = {"env": env, "scenario": scenario, "variant": variant, "term": term,
                               "threshold_min": lo, "threshold_avg": avg, "threshold_max": hi}
        last = [r.curve[-1] for r in group if r.curve]
        if last:
            means = np.array([p.mean for p in last])
            # pooled over seeds' last-point episodes (equal counts): total variance, ddof=0
            pooled_std = float(np.sqrt(np.mean([p.std ** 2 for p in last]) + means.var()))
            row.update(paper.figure6_row(float(means.mean()), pooled_std, list(rewards.values())))
        finals = [r for r in group if r.final_returns is not None]
        if finals:
            episodes = np.concatenate([r.final_returns for r in finals])
            seed_means = [final_mean(r) for r in finals]
            t_lo, t_hi = paper.t_interval(episodes, s.confidence)
            b_lo, b_hi = paper.bootstrap_mean_interval(seed_means, s.confidence, s.bootstrap_reps, s.seed)
            row.update({"mean": float(episodes.mean()), "t_ci_low": t_lo, "t_ci_high": t_hi,
                        "p_mean_gt_min": paper.prob_mean_exceeds(episodes, lo),
                        "p_mean_gt_avg": paper.prob_mean_exceeds(episodes, avg),
                        "p_mean_gt_max": paper.prob_mean_exceeds(episodes, hi),
                        "seed_boot_low": b_lo, "seed_boot_high": b_hi, "n_episodes": int(episodes.size),
                        "n_seeds": len(finals)})
        rows.append(row)
    return _frame("figure6", rows)


# ---------------- rliable ----------------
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
    for (env, scenario), configs in sorted(_scenario_configs(c).items()):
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

    The bootstrap is ~90% of the stats job's CPU (2,000 resamples of every configuration, rliable's metric
    called once per resample). Each (env, scenario, table) is independent and seeds its own bootstrap, so with
    ``workers`` > 1 they run in that many forked processes; the rows, and so the bytes, are the same as with one.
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
    return {table: _frame(table, rows[table]) for table in RLIABLE_TABLES}


# ---------------- hypothesis tests ----------------
def tests_table(c: Collection, s: Settings) -> pd.DataFrame:
    """Each picker configuration vs the best member (seeds' final means); Holm over terms per (scenario, variant, test)."""
    rows = []
    for (env, scenario), configs in sorted(_scenario_configs(c).items()):
        best, b = best_member(c, env, scenario)
        if not best:
            continue
        for label, runs in sorted(configs.items()):
            if runs[0].kind != "picker":
                continue
            a = [final_mean(r) for r in runs if r.final_returns is not None]
            if not a:
                continue
            for result in (significance.welch_test(a, b, s.confidence),
                           significance.mann_whitney_test(a, b, s.confidence, s.bootstrap_reps, s.seed)):
                rows.append({"env": env, "scenario": scenario, "label": label, "variant": runs[0].variant,
                             "term": runs[0].term, "baseline": f"{scenario}/member-{best}", "test": result.test,
                             "statistic": result.statistic, "p_value": result.p_value, "effect": result.effect,
                             "effect_size": result.effect_size, "effect_ci_low": result.effect_ci[0],
                             "effect_ci_high": result.effect_ci[1], "n_a": result.n_a, "n_b": result.n_b})
    frame = _frame("tests", rows)
    if not frame.empty:
        frame["p_holm"] = np.nan
        for _, idx in frame.groupby(["env", "scenario", "variant", "baseline", "test"]).groups.items():
            frame.loc[idx, "p_holm"] = significance.holm(frame.loc[idx, "p_value"].to_numpy(float))
    return frame


# ---------------- imported (external) sub-policies ----------------
def imports_table(c: Collection) -> pd.DataFrame:
    """One row per imported sub-policy, sorted by (env, name): its provenance and re-evaluation vs expectation.

    The values are the external summaries' own (:func:`picker.stats.collect.import_record`); header only
    when the pipeline imported nothing.
    """
    return _frame("imports", sorted(c.imports, key=lambda r: (r["env"], r["name"])))


# ---------------- runs that diverged ----------------
def failed_table(c: Collection) -> pd.DataFrame:
    """One row per diverged run (its ``failed.json``), sorted by path; header only when none failed."""
    return _frame("failed", sorted(c.failed, key=lambda r: r["path"]))


# ---------------- does the picker switch when the condition does? ----------------
def condition_match_table(runs: list[Run], s: Settings) -> pd.DataFrame:
    """Per configuration on a switching env: the share of final-evaluation env steps run by the member of the
    condition they ran under (members[i] for condition i; the oracle's is 1, a random picker's ~1/M).

    ``mean``: over seeds of each run's mean over its episodes; ``ci_low``/``ci_high``: the betting interval over
    seeds (a share lies in [0, 1]; valid at every n, [0, 1] itself for one or two seeds); header only when no run
    recorded it.
    """
    groups: dict[tuple, list[Run]] = {}
    for run in runs:
        if run.condition_match is not None:
            groups.setdefault((run.env, run.scenario, run.kind, run.label, run.variant, run.term), []).append(run)
    rows = []
    for (env, scenario, kind, label, variant, term), group in sorted(groups.items(), key=lambda kv: str(kv[0])):
        group = sorted(group, key=lambda r: r.seed)
        per_seed = [float(np.mean(r.condition_match)) for r in group]
        sample = Sample.of(per_seed)
        lo, hi = betting_ci(per_seed, (0.0, 1.0), s.confidence)
        rows.append({"env": env, "scenario": scenario, "kind": kind, "label": label, "variant": variant, "term": term,
                     "mean": sample.mean, "ci_low": lo, "ci_high": hi, "n_seeds": sample.n,
                     "n_episodes": int(sum(r.condition_match.size for r in group))})
    return _frame("condition_match", rows)


# ---------------- what the pickers' time went to ----------------
def picker_cost_table(runs: list[Run]) -> pd.DataFrame:
    """Per (env, term): wall seconds of the pipeline's picker jobs by phase, summed over runs, and the
    share of the three phases spent on curve evaluation; header only when no picker job recorded them."""
    rows = []
    timed = [r for r in runs if r.kind == "picker" and r.phase_seconds is not None]
    for (env, term), group in itertools.groupby(sorted(timed, key=lambda r: (r.env, r.term)), key=lambda r: (r.env, r.term)):
        group = list(group)
        train, curve, final = (sum(r.phase_seconds[p] for r in group) for p in ("train", "curve_eval", "final_eval"))
        total = train + curve + final
        rows.append({"env": env, "term": term, "n_runs": len(group), "train_seconds": train, "curve_eval_seconds": curve,
                     "final_eval_seconds": final, "curve_eval_share": curve / total if total > 0 else float("nan")})
    return _frame("picker_cost", rows)


# ---------------- the paper's own numbers ----------------
def paper_table() -> pd.DataFrame:
    """Figures 4, 5 and 6 as printed (shares as fractions), with ``recomputed`` where we can recompute them."""
    rows = []
    for member, r in paper.PAPER_DIFFER_REWARDS.items():
        rows.append({"figure": "4", "scenario": "differ", "term": None, "member": member,
                     "quantity": "subpolicy_reward", "value": r})
    for term, counts in paper.PAPER_FIGURE4_COUNTS.items():
        shares = paper.selection_ratios(counts)
        for member, n in counts.items():
            rows.append({"figure": "4", "scenario": "differ", "term": term, "member": member, "quantity": "env_steps",
                         "value": float(n)})
            rows.append({"figure": "4", "scenario": "differ", "term": term, "member": member, "quantity": "share",
                         "value": paper.PAPER_FIGURE4_SHARES_PRINTED[term][member], "recomputed": shares[member]})
        rows.append({"figure": "4", "scenario": "differ", "term": term, "member": "", "quantity": "final_reward",
                     "value": paper.PAPER_FIGURE4_FINAL[term]})
    for member, share in paper.PAPER_FIGURE5_SHARES.items():
        rows.append({"figure": "5", "scenario": "similar", "term": 1, "member": member, "quantity": "share",
                     "value": share})
    for member, r in paper.PAPER_SIMILAR_REWARDS.items():
        rows.append({"figure": "6", "scenario": "similar", "term": None, "member": member,
                     "quantity": "subpolicy_reward", "value": r})
    for term, (mean, std, conf) in paper.PAPER_FIGURE6.items():
        row6 = paper.figure6_row(mean, std, list(paper.PAPER_SIMILAR_REWARDS.values()))
        rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "", "quantity": "final_reward",
                     "value": mean})
        rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "", "quantity": "std", "value": std})
        for which, printed in zip(("min", "avg", "max"), conf):
            rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "",
                         "quantity": f"conf_{which}", "value": printed / 100, "recomputed": row6[f"conf_{which}"]})
    return _frame("paper", rows)


# ---------------- who acts when: the traced final episodes ----------------
def _traced_first_seeds(runs: list[Run]) -> list[Run]:
    """The traced picker (and oracle) runs of the first (lowest) seed of each configuration, in a fixed order."""
    first: dict[tuple, Run] = {}
    for run in runs:
        if run.kind in ("picker", "oracle") and run.trace is not None and run.trace["step_member"].size:
            key = (run.env, run.scenario, *_timeline_panel(run))
            if key not in first or run.seed < first[key].seed:
                first[key] = run
    return [first[key] for key in sorted(first, key=str)]


def _timeline_panel(run: Run) -> tuple[str, int]:
    """(variant, term) of a traced run in the timeline tables: the oracle reads as variant "oracle" at term 1 (it
    re-reads the condition every step)."""
    return ("oracle", 1) if run.kind == "oracle" else (run.variant, int(run.term))


def timeline_table(runs: list[Run]) -> pd.DataFrame:
    """The traced final episodes of each picker configuration's first seed as segments: env steps ``start``
    (inclusive) to ``end`` (exclusive) of an episode in which one ``member`` acted under one ``condition`` (-1: the env
    reports none), with the ``decisions`` begun and the ``reward`` summed in it. Read from each run's trace.npz (the
    oracle's too, as variant "oracle" at term 1); a timeline, not a statistic (the report draws it)."""
    rows = []
    for run in _traced_first_seeds(runs):
        t, names = run.trace, [str(n) for n in run.trace["members"]]
        variant, term = _timeline_panel(run)
        for episode in np.unique(t["step_episode"]):
            at = np.flatnonzero(t["step_episode"] == episode)
            member, condition = t["step_member"][at], t["step_condition"][at]
            change = np.flatnonzero((np.diff(member) != 0) | (np.diff(condition) != 0)) + 1
            for lo, hi in zip(np.r_[0, change], np.r_[change, at.size]):
                rows.append({"env": run.env, "scenario": run.scenario, "variant": variant, "term": term,
                             "seed": run.seed, "episode": int(episode), "start": int(lo), "end": int(hi),
                             "member": names[int(member[lo])], "condition": int(condition[lo]),
                             "decisions": int(t["step_decision"][at[lo:hi]].sum()),
                             "reward": float(t["step_reward"][at[lo:hi]].sum())})
    return _frame("timeline", rows)


def timeline_q_table(runs: list[Run]) -> pd.DataFrame:
    """The Q-value of every member at every decision of the same traced episodes as :func:`timeline_table`
    (``step``: the episode's env step the decision began at); the oracle has none."""
    rows = []
    for run in (r for r in _traced_first_seeds(runs) if r.kind == "picker"):
        t, names = run.trace, [str(n) for n in run.trace["members"]]
        variant, term = _timeline_panel(run)
        for (episode, step), q in zip(zip(t["decision_episode"], t["decision_step"]), t["decision_q"]):
            rows += [{"env": run.env, "scenario": run.scenario, "variant": variant, "term": term,
                      "seed": run.seed, "episode": int(episode), "step": int(step), "member": name, "q": float(v)}
                     for name, v in zip(names, q)]
    return _frame("timeline_q", rows)
