"""The claims audit's plan: its looks, what each decides, and the next wave (the method: :mod:`picker.audit`).

Built on the claims (:mod:`picker.stats.claims`); the stats stage (:mod:`picker.stats.run`) and the audit
stage's command (:mod:`picker.audit.cli`) both run :func:`audit`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import pandas as pd

from picker import layout
from picker.config import Audit
from picker.stats import claims as claims_mod
from picker.stats.claims import SEEDED_KINDS
from picker.stats.claims.across import SETS, TASK_SETS, TASKS, Stratum, open_across, pair_of, stratum_headlines
from picker.stats.collect import Collection
from picker.stats.evidence import ACROSS
from picker.stats.ingest import Run
from picker.stats.tables import COLUMNS, Settings

#: a configuration: (run kind, ((field, value), ...)) with the kind's identity fields but the seed
Configuration = tuple[str, tuple[tuple[str, Any], ...]]
#: a claim: (claim id, env, scenario, variant)
ClaimKey = tuple[str, str, str, str]
#: seconds the job-cost model expects of one run of a configuration: cost(kind, fields) -> seconds
Cost = Callable[[str, dict[str, Any]], float]


def configuration(run: Run) -> Configuration:
    """The configuration ``run`` is one seed of: its kind and identity fields (layout.identity_fields) but the seed."""
    return run.kind, tuple((f, getattr(run, f)) for f in layout.identity_fields(run.kind) if f != "seed")


def configuration_file(config: Configuration, seed: int) -> str:
    """The identifying result file of ``config`` at ``seed`` (its final.json)."""
    kind, fields = config
    return layout.run_file(kind, **dict(fields), seed=seed)


def configuration_label(config: Configuration) -> str:
    kind, fields = config
    return f"{kind}:" + "/".join(str(v) for _, v in fields)


def claim_label(key: ClaimKey) -> str:
    cid, env, scenario, variant = key
    return f"{cid} {env}/{scenario}/{variant}"


@dataclass
class Result:
    """What the audit concluded from the results in hand."""

    #: the claims table: each claim's rows from the look that decided it, else from the last look
    claims: pd.DataFrame
    #: one row per look (waves.csv)
    waves: pd.DataFrame
    #: seeds and files of the next wave to run; empty when the audit has stopped
    next_seeds: list[int] = field(default_factory=list)
    next_files: list[str] = field(default_factory=list)
    #: why the audit stopped ("" while a next wave is planned)
    stop: str = ""


def _subset(c: Collection, selections: pd.DataFrame, allowed: Callable[[Run], bool]) -> tuple[Collection, pd.DataFrame]:
    runs = [r for r in c.runs if r.kind not in SEEDED_KINDS or allowed(r)]
    sub = Collection(runs=runs, scenarios=c.scenarios, files=c.files, imports=c.imports, failed=c.failed)
    if selections.empty:
        return sub, selections
    kept = {(r.env, r.scenario, r.variant, r.term, r.seed) for r in runs if r.kind == "picker"}
    mask = [k in kept for k in zip(selections.env, selections.scenario, selections.variant, selections.term, selections.seed)]
    return sub, selections[mask]


def _claim_keys(table: pd.DataFrame) -> list[ClaimKey]:
    heads = table[table.headline]
    return list(dict.fromkeys(zip(heads.claim_id, heads.env, heads.scenario, heads.variant)))


def _rows_of(table: pd.DataFrame, key: ClaimKey) -> pd.DataFrame:
    cid, env, scenario, variant = key
    return table[(table.claim_id == cid) & (table.env == env) & (table.scenario == scenario) & (table.variant == variant)]


def _headline(table: pd.DataFrame, key: ClaimKey) -> pd.Series:
    rows = _rows_of(table, key)
    return rows[rows.headline].iloc[0]


def pursued(row: pd.Series, n_seeds: int, max_seeds: int) -> bool:
    """Whether more seeds may decide an open headline row: across runs, and its "what would decide it" count
    (in the row's unit; runs of several terms count ``n / n_seeds`` runs per seed) within ``max_seeds``."""
    if row["level"] != ACROSS or not math.isfinite(row["n_needed"]) or n_seeds == 0:
        return False
    per_seed = max(1.0, float(row["n"]) / n_seeds)
    return float(row["n_needed"]) <= max_seeds * per_seed


def audit(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str],
          variants: dict[str, dict[str, str]] | None, plan: Audit, first: tuple[int, ...],
          cost: Cost | None = None, base_seconds: float = math.nan, upto: int | None = None,
          tasks: tuple[str, ...] = (), sets: Mapping[str, Sequence[str]] | None = None) -> Result:
    """Run the audit's looks on the results in ``c`` (picker seeds in ``plan``'s order from ``first``).

    A later wave's runs count only for the configurations that wave planned (as the DAG runs them); a claim
    leaves the audit for good once decided or not pursued, with its rows from that look. ``cost`` prices one
    job of a configuration and ``base_seconds`` everything of the first wave (sub-policies included), both
    from the job-cost model; without them the CPU cap is not applied. ``upto``: stop after this look (the
    checkpoint of wave ``upto``); default: every look whose results are in ``c``. ``tasks``: the config's task envs
    (:attr:`picker.config.Config.task_envs`); with two or more, a claim decided at alpha on a task but not at
    alpha / T (T: the tasks with its scenario built) stays pursued while agreeing seeds could decide it there
    (:func:`picker.stats.claims.across.open_across`), as the question across tasks needs. ``sets``: scenario family
    -> its member sets (:attr:`picker.config.Config.member_sets`, ``scenarios.per_seed``); the same for a member
    set's claim, to alpha / S (S: the family's sets with a headline on the claim's env), as the question across
    member sets needs.

    With tasks and member sets both, a member set's headline on a task is a stratum of two questions: across tasks
    (the same member set on the T tasks) and across member sets (the S sets of its family on that task). It stays
    pursued while either question could gain from it: decided at alpha, not yet at alpha / T (resp. alpha / S),
    and agreeing seeds at a later planned look could take it there (the rule of each question, or-ed: it goes on
    to alpha / max(T, S) when agreeing seeds can reach it, else to alpha / min(T, S) when they can reach that).
    Each headline's sign test is group-sequential over the planned looks, so every verdict's error holds however
    its audit stops, this rule included. Without member sets and with one task nothing changes."""
    looks = plan.looks(first)
    order = plan.seeds(first)
    s_look = replace(s, looks=looks if plan.sequential else ())
    present = {int(r.seed) for r in c.runs if r.kind in SEEDED_KINDS and r.seed is not None}
    wave_of = {seed: k for k, n in enumerate(looks) for seed in order[(looks[k - 1] if k else 0):n]}
    planned_configs: dict[int, set[Configuration]] = {}  # wave >= 1 -> the configurations it runs

    def allowed(run: Run) -> bool:
        k = wave_of.get(int(run.seed)) if run.seed is not None else None
        return k is not None and (k == 0 or configuration(run) in planned_configs.get(k, set()))

    closed: dict[ClaimKey, pd.DataFrame] = {}
    last: pd.DataFrame | None = None
    waves: list[dict[str, Any]] = []
    planned = base_seconds
    next_seeds: list[int] = []
    next_files: list[str] = []
    stop = ""
    for k, n in enumerate(looks):
        seeds = list(order[:n])
        new = seeds[(looks[k - 1] if k else 0):]
        if k > 0 and (k not in planned_configs or not present & set(new)):
            break  # no wave k was planned, or its results are not in hand (yet)
        sub, chosen = _subset(c, selections, allowed)
        uses: dict[ClaimKey, list[Run]] = {}
        table = claims_mod.claims_table(sub, chosen, replace(s_look, n_seeds=n), scenario_rules, variants, uses)
        table["wave"] = k
        last = table
        decided_here, dropped, pursue = [], [], []
        across_open = (_across_open(table, replace(s_look, n_seeds=n), tasks, sets or {})
                       if plan.sequential and k < len(looks) - 1 else {})
        for key in _claim_keys(table):
            if key in closed:
                continue
            head = _headline(table, key)
            if key in across_open:
                pursue.append(key)
            elif head["verdict"] != "inconclusive":
                decided_here.append(key)
            elif plan.sequential and pursued(head, n, plan.max_seeds):
                pursue.append(key)
            else:
                dropped.append(key)
        for key in decided_here + dropped:
            closed[key] = _rows_of(table, key).copy()
        for key in dropped:
            if plan.sequential and k < len(looks) - 1:
                closed[key] = _explained(closed[key], f"not pursued after wave {k}: no number of seeds within "
                                                      f"audit.max_seeds = {plan.max_seeds} decides it, even if "
                                                      f"every further seed agrees with the majority so far")
        row = {"wave": k, "n_seeds": n, "seeds": " ".join(map(str, seeds)), "new_seeds": " ".join(map(str, new)),
               "runs": sum(1 for r in sub.runs if r.kind in SEEDED_KINDS and r.seed in set(new)),
               "planned_cpu_seconds": waves[-1]["next_cpu_seconds"] if k > 0 else base_seconds,
               "decided": "; ".join(map(claim_label, decided_here)),
               "open": "; ".join(_label(key, across_open) for key in pursue + dropped),
               "pursued": "; ".join(_label(key, across_open) for key in pursue), "next_configurations": 0,
               "next_cpu_seconds": 0.0, "stop": ""}
        if k > 0:
            planned += row["planned_cpu_seconds"]
        row["planned_cpu_total"] = planned
        waves.append(row)
        next_seeds, next_files = [], []
        if not plan.sequential:
            stop = "fixed design: every seed of picker.seeds at once (audit.sequential: false)"
        elif not pursue:
            undecided = [key for key, rows in closed.items() if _headline(rows, key)["verdict"] == "inconclusive"]
            stop = ("every claim decided" if not undecided else
                    f"no open claim can be decided within audit.max_seeds = {plan.max_seeds}, even by agreeing seeds "
                    f"(each one's 'what would decide it' says what would)")
        elif k == len(looks) - 1:
            stop = f"audit.max_seeds = {plan.max_seeds} reached"
        else:
            configs = sorted({configuration(r) for key in pursue for r in uses.get(key, [])}, key=configuration_label)
            upcoming = list(order[n:looks[k + 1]])
            price = (sum(cost(kind, dict(fields)) for kind, fields in configs) * len(upcoming)
                     if cost is not None else math.nan)
            if math.isfinite(price) and math.isfinite(planned) and planned + price > plan.max_cpu_hours * 3600:
                stop = (f"audit.max_cpu_hours = {plan.max_cpu_hours:g} reached: wave {k + 1} ({price / 3600:.3f} CPU-h "
                        f"planned) would take the run to {(planned + price) / 3600:.3f} CPU-h")
            else:
                next_seeds = upcoming
                next_files = [configuration_file(cfg, seed) for seed in upcoming for cfg in configs]
                planned_configs[k + 1] = set(configs)
                row["next_configurations"], row["next_cpu_seconds"] = len(configs), price
        row["stop"] = stop
        if stop:
            for key in pursue:  # open when the audit stopped: their rows from this last look, saying why
                closed[key] = _explained(_rows_of(table, key), f"the audit stopped: {stop}")
            break
        if upto is not None and k >= upto:
            break
    if last is None:
        return Result(pd.DataFrame(columns=COLUMNS["claims"] + ["seed_cost_seconds"]), pd.DataFrame(columns=COLUMNS["waves"]),
                      stop="no results")
    return Result(_frozen_claims(last, closed), pd.DataFrame(waves, columns=COLUMNS["waves"]),
                  next_seeds, next_files, stop)


def _across_open(table: pd.DataFrame, s: Settings, tasks: tuple[str, ...],
                 sets: Mapping[str, Sequence[str]]) -> dict[ClaimKey, tuple[tuple[Stratum, int], ...]]:
    """The claims of ``table`` decided at alpha on a stratum but kept open for a question across strata
    (:func:`picker.stats.claims.across.open_across`), each with the strata it is kept open for and their number:
    across ``tasks`` (the config's task envs, T: those with the claim's scenario built, a headline in ``table``;
    none below two tasks) and across the member sets of ``sets`` (family -> its sets; S: the family's sets with a
    headline on the claim's env; none below two sets). A claim open for both has both, tasks first; with both, also
    across the N (task, member set) pairs of its family (:data:`TASK_SETS`: the nested "on at least one pair" at
    alpha / N), last."""
    out: dict[ClaimKey, list[tuple[Stratum, int]]] = {}
    if len(tasks) >= 2:
        wanted = set(tasks)
        for key, n in _open_over(table, s, lambda head: (
                ((str(head["claim_id"]), str(head["scenario"]), str(head["variant"])), str(head["env"]))
                if str(head["env"]) in wanted else None),
                lambda group, env: (group[0], env, group[1], group[2])).items():
            out.setdefault(key, []).append((TASKS, n))
    family_of = {name: family for family, names in sets.items() for name in names}
    if family_of:
        for key, n in _open_over(table, s, lambda head: (
                ((str(head["claim_id"]), str(head["env"]), family_of[str(head["scenario"])], str(head["variant"])),
                 str(head["scenario"])) if str(head["scenario"]) in family_of else None),
                lambda group, name: (group[0], group[1], name, group[3])).items():
            out.setdefault(key, []).append((SETS, n))
    if len(tasks) >= 2 and family_of:  # both: the nested question over every (task, member set) pair, N of them
        for key, n in _open_over(table, s, pair_of(family_of, set(tasks)),
                                 lambda group, pair: (group[0], *pair.rsplit("/", 1), group[2])).items():
            out.setdefault(key, []).append((TASK_SETS, n))
    return {key: tuple(strata) for key, strata in out.items()}


def _open_over(table: pd.DataFrame, s: Settings,
               place: Callable[[Mapping[str, Any]], tuple[tuple[str, ...], str] | None],
               claim_key: Callable[[tuple[str, ...], str], ClaimKey]) -> dict[ClaimKey, int]:
    """Claim -> its group's number of strata, for each headline of ``table`` that
    :func:`picker.stats.claims.across.open_across` keeps open over the strata of its group. ``place``: a headline
    row -> (its group, its stratum's name), or None for a row of no group
    (:func:`picker.stats.claims.across.stratum_headlines`); ``claim_key``: (group, stratum name) -> the claim."""
    alpha = 1 - s.confidence
    out: dict[ClaimKey, int] = {}
    for group, by_name in stratum_headlines(table, s, place).items():
        for name, head in by_name.items():
            if open_across(head, len(by_name), alpha):
                out[claim_key(group, name)] = len(by_name)
    return out


def _label(key: ClaimKey, across_open: Mapping[ClaimKey, tuple[tuple[Stratum, int], ...]]) -> str:
    """A claim as waves.csv names it; one kept open for a question across strata says so (decided at alpha, not yet
    at alpha / T across tasks, alpha / S across member sets, alpha / N across (task, member set) pairs, or several)."""
    if key not in across_open:
        return claim_label(key)
    levels = " and ".join(f"alpha / {n} across {stratum.plural}" for stratum, n in across_open[key])
    return f"{claim_label(key)} (decided at alpha, open at {levels})"


def _said(needed: str, why: str) -> str:
    return f"{needed}; {why}" if needed else why


def _explained(rows: pd.DataFrame, why: str) -> pd.DataFrame:
    """``rows`` with ``why`` added to what would decide each inconclusive row; a decided row (a within-run or part
    row of a claim whose headline is open) keeps its own, since nothing more is needed for it."""
    rows = rows.copy()
    rows["needed"] = [_said(n_, why) if v == "inconclusive" else n_ for n_, v in zip(rows["needed"], rows["verdict"])]
    return rows


def _frozen_claims(last: pd.DataFrame, closed: dict[ClaimKey, pd.DataFrame]) -> pd.DataFrame:
    """The last look's table, each closed claim's rows replaced by those of the look that closed it."""
    parts = [closed.get(key, _rows_of(last, key)) for key in _claim_keys(last)]
    done = set(_claim_keys(last))
    rest = last[[k not in done for k in zip(last.claim_id, last.env, last.scenario, last.variant)]]
    out = pd.concat(parts + [rest], ignore_index=True) if parts else rest.reset_index(drop=True)
    return out[list(last.columns)]
