"""scenario_checks.csv: whether each scenario's members are split as its rule means, and so whether claims are
decided on it (:func:`picker.scenarios.build.split_check`, from the members' returns its scenario record holds).

A ``similar`` scenario whose members are not near a common return, or a ``differ`` scenario whose members are not
far from the lead's (config ``stats.claims.split_distance``, default 0.25 of |target|), is *not built*: its pickers
and baselines ran and the report shows them, but claims.csv has no row on it, and the claims across tasks count its
task as one where the scenario could not be built. So is one whose members stand at the level of random actions
(config ``stats.claims.floor``, default 0.25 of the way from the task's random-actions return to its best
checkpoint; the similar members and the differ lead are checked): random actions' return is the mean of the task's
random-actions baseline runs over the first look's seeds (:func:`random_return`), and the best checkpoint the highest evaluation of any trained
sub-policy of the task (its best scenario member when none was read, e.g. external sub-policies only).

A scenario not built with a floor says what its checkpoints' curves say about a budget that would build it
(:func:`floor_reach`, the ``reach`` column): for each algorithm the floor concerns (every member's of a similar
scenario, the lead's of a differ one), the first checkpoint step at which a trained run of it is at or above the
floor, or that none is by its last checkpoint, so that its budget would have to grow by an amount no curve here
gives.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from picker.scenarios.build import FLOOR, is_lead, split_check
from picker.stats.collect import Collection
from picker.stats.references import final_mean
from picker.stats.settings import table_frame


def random_return(c: Collection, env: str, first_seeds: int | None = None) -> float | None:
    """The mean final return of ``env``'s random-actions baseline runs (None when none was read): of the first
    ``first_seeds`` of them in seed order (None: all), so that a sequential audit's later waves, which may add
    random-actions seeds, do not move a floor its first look has already judged a scenario by."""
    runs = sorted((r for r in c.runs if r.kind == "random_actions" and r.env == env and r.final_returns is not None),
                  key=lambda r: (r.seed is None, r.seed or 0))
    values = [final_mean(r) for r in runs[:first_seeds]]
    return float(np.mean(values)) if values else None


def best_checkpoint(c: Collection, env: str) -> float | None:
    """The highest checkpoint evaluation of any trained sub-policy of ``env`` (None when none was read)."""
    values = [p.mean for r in c.runs if r.kind == "subpolicy" and r.env == env for p in r.curve]
    return float(max(values)) if values else None


def floor_reach(c: Collection, env: str, record: dict[str, Any], floor_return: float | None) -> str:
    """For a scenario of ``env`` whose floor is ``floor_return``: per algorithm the floor concerns (each member's of
    a similar scenario, the lead's of a differ one, :func:`picker.scenarios.build.floor_check`), the first checkpoint
    step at which a trained run of it evaluates at or above the floor (the best run at that step), or that none does
    by its last checkpoint (its best); "" without a floor or a chosen-by-return rule."""
    rule, members = str(record.get("rule", "")), list(record.get("members") or [])
    if floor_return is None or rule not in ("similar", "differ") or not members:
        return ""
    if rule == "differ":
        members = [m for m in members if is_lead(m, record.get("target"))]
    parts = []
    for algo in dict.fromkeys(str(m.get("algo", "")) for m in members):
        points = sorted((p.step, -p.mean, r.arch, r.seed if r.seed is not None else -1) for r in c.runs
                        if r.kind == "subpolicy" and r.env == env and r.algo == algo for p in r.curve)
        if not points:
            parts.append(f"{algo}: no trained run read")
            continue
        reached = [pt for pt in points if -pt[1] >= floor_return]
        if reached:
            step, mean, arch, seed = reached[0]
            parts.append(f"{algo} first at {step:,} steps ({-mean:.1f}, {arch} seed {seed})")
        else:
            best = min(points, key=lambda pt: (pt[1], pt[0]))
            parts.append(f"{algo} not by its last checkpoint at {points[-1][0]:,} steps (best {-best[1]:.1f} at "
                         f"{best[0]:,}): a longer budget, by how much no curve here says")
    return f"checkpoints at or above the floor {floor_return:.1f}: " + "; ".join(parts)


def task_levels(c: Collection, env: str, first_seeds: int | None = None) -> tuple[float | None, float | None]:
    """(random-actions return, best checkpoint) of ``env``: what its scenarios' floor is taken between, read once
    per task. ``first_seeds``: :func:`random_return`'s."""
    return random_return(c, env, first_seeds), best_checkpoint(c, env)


def scenario_split(record: dict[str, Any], threshold: float | None, floor: float | None,
                   levels: tuple[float | None, float | None]) -> dict[str, Any]:
    """:func:`split_check` of one scenario record at ``threshold`` (config ``stats.claims.split_distance``) and
    ``floor`` (``stats.claims.floor``), between its task's ``levels`` (:func:`task_levels`); a record without a
    chosen-by-return rule, e.g. an external scenario's member rewards, is built."""
    return split_check(str(record.get("rule", "")), record.get("target"), list(record.get("members") or []),
                       threshold, random_return=levels[0], best_return=levels[1], floor=floor)


def not_built(c: Collection, threshold: float | None, floor: float | None = FLOOR,
              first_seeds: int | None = None) -> dict[tuple[str, str], str]:
    """(env, scenario) -> why it is not built, for every scenario record of ``c`` not built at ``threshold`` and
    ``floor`` (``first_seeds``: :func:`random_return`'s)."""
    out = {}
    for env, by_name in c.scenarios.items():
        levels = task_levels(c, env, first_seeds)
        for name, record in by_name.items():
            split = scenario_split(record, threshold, floor, levels)
            if not split["built"]:
                out[(env, name)] = split["reason"]
    return out


def scenario_checks_table(c: Collection, threshold: float | None, floor: float | None = FLOOR,
                          first_seeds: int | None = None) -> pd.DataFrame:
    """One row per scenario record: env, scenario, rule, target, built, distance, threshold, the task's random-actions
    and best-checkpoint returns, floor, floor_return, reason (at ``threshold`` and ``floor``; None: that half
    unchecked, and a built scenario's reason says so), and for one not built what its checkpoints say about a budget
    that would build it (:func:`floor_reach`)."""
    rows = []
    for env in sorted(c.scenarios):
        rnd, best = levels = task_levels(c, env, first_seeds)
        for name in sorted(c.scenarios[env]):
            record = c.scenarios[env][name]
            split = scenario_split(record, threshold, floor, levels)
            unchecked = ([] if threshold is not None else ["stats.claims.split_distance: null"]) + (
                [] if floor is not None else ["stats.claims.floor: null"])
            reason = split["reason"] or (f"not checked ({'; '.join(unchecked)})" if unchecked else "")
            rows.append({"env": env, "scenario": name, "rule": record.get("rule", ""), "target": record.get("target"),
                         "built": bool(split["built"]), "distance": split["distance"],
                         "threshold": split["threshold"], "random_return": rnd, "best_return": best,
                         "floor": split["floor"], "floor_return": split["floor_return"], "reason": reason,
                         "reach": "" if split["built"] else floor_reach(c, env, record, split["floor_return"])})
    return table_frame("scenario_checks", rows)
