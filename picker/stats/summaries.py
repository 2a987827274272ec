"""The tables that summarise each configuration over its seeds: curves, selection shares, the condition match,
and the tests of each picker against the best member."""

from __future__ import annotations

import numpy as np
import pandas as pd

from picker.stats import paper, significance
from picker.stats.collect import Collection
from picker.stats.evidence import Sample
from picker.stats.ingest import Run
from picker.stats.intervals import betting_ci
from picker.stats.references import best_member, final_mean, scenario_configs
from picker.stats.settings import Settings, table_frame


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
    return table_frame("curves", rows)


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
    return table_frame("selection_summary", rows)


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
    return table_frame("condition_match", rows)


# ---------------- hypothesis tests ----------------
def tests_table(c: Collection, s: Settings) -> pd.DataFrame:
    """Each picker configuration vs the best member (seeds' final means); Holm over terms per (scenario, variant, test)."""
    rows = []
    for (env, scenario), configs in sorted(scenario_configs(c).items()):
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
    frame = table_frame("tests", rows)
    if not frame.empty:
        frame["p_holm"] = np.nan
        for _, idx in frame.groupby(["env", "scenario", "variant", "baseline", "test"]).groups.items():
            frame.loc[idx, "p_holm"] = significance.holm(frame.loc[idx, "p_value"].to_numpy(float))
    return frame
