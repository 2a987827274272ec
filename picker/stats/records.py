"""The tables that copy the inputs into tidy rows, one per episode, evaluation, run, selection count, import,
failure, timing or traced segment: no statistic is computed here."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.references import final_mean
from picker.stats.settings import table_frame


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
    return table_frame("episodes", rows)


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
    return table_frame("evaluations", rows)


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
    return table_frame("runs", rows)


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
    return table_frame("selections", rows)


# ---------------- imported (external) sub-policies ----------------
def imports_table(c: Collection) -> pd.DataFrame:
    """One row per imported sub-policy, sorted by (env, name): its provenance and re-evaluation vs expectation.

    The values are the external summaries' own (:func:`picker.stats.collect.import_record`); header only
    when the pipeline imported nothing.
    """
    return table_frame("imports", sorted(c.imports, key=lambda r: (r["env"], r["name"])))


# ---------------- runs that diverged ----------------
def failed_table(c: Collection) -> pd.DataFrame:
    """One row per diverged run (its ``failed.json``), sorted by path; header only when none failed."""
    return table_frame("failed", sorted(c.failed, key=lambda r: r["path"]))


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
    return table_frame("picker_cost", rows)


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
    return table_frame("timeline", rows)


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
    return table_frame("timeline_q", rows)
