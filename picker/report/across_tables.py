"""The report's tables across tasks (envs), for a config whose claims run on two envs or more: the verdict board's
lines, the claims across tasks, and rliable's aggregates and probability of improvement across tasks; and the same
across member sets (config ``scenarios.per_seed``), each builder given the view of its strata (:data:`TASK_VIEW`,
:data:`SET_VIEW`); with both, the board's lines over every (task, member set) pair (:data:`TASK_SET_VIEW`).

Each reads one of the stats stage's across tables as it is (claims_across_tasks.csv from
:mod:`picker.stats.claims.across`; aggregates_across_tasks.csv and improvement_across_tasks.csv from
:mod:`picker.stats.rliable_tasks`; their ``_across_sets`` twins) and computes nothing: the multiplicity words are
the tables' ``method`` and ``assumes``, the rliable captions carry their ``status``. A single-env config writes
none of the across-task tables (one without member sets none of the across-set ones), the loader gives them empty
(:mod:`picker.report.data`), every builder here returns None, and nothing of them shows.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pandas as pd

from picker.report.board import VERDICT_CSS
from picker.report.data import StatsBundle, confidence, confidence_percent, is_missing
from picker.report.extension_tables import improvement_cells, metric_rows
from picker.report.formatting import Cell, Table, as_float, fmt, fmt_int, int_cell, text_cell
from picker.stats.claims.across import SETS, TASK_SETS, TASKS, Stratum
from picker.stats.rliable_tasks import OVER_SETS, OVER_TASKS, Over

#: the across-task tables the report reads (picker/layout.py: ``across_tasks=True``)
ACROSS_TABLES = ("claims_across_tasks", "aggregates_across_tasks", "improvement_across_tasks",
                 "profiles_across_tasks")
#: the id of the across-task section (its HTML anchor, its LaTeX label ``sec:<id>``)
SECTION_ID = "across_tasks"
#: rliable's metrics shown across tasks, as the report names them
ACROSS_METRICS = {"iqm": "IQM", "optimality_gap": "optimality gap"}


def has_across_tasks(stats: StatsBundle) -> bool:
    """Whether any across-task table has rows (a config whose claims run on >= 2 envs)."""
    return any(name in stats.tables and not stats[name].empty for name in ACROSS_TABLES)


def unique_text(frame: pd.DataFrame, column: str) -> list[str]:
    """The distinct non-empty values of ``frame[column]``, first seen first."""
    return list(dict.fromkeys(str(v) for v in frame[column] if not is_missing(v)))


def status_sentence(frame: pd.DataFrame) -> str:
    """The rows' ``status`` (what the interval is, that it decides nothing), each distinct one once."""
    statuses = unique_text(frame, "status")
    return f"Status{' by row' if len(statuses) > 1 else ''}: " + " | ".join(statuses) + "." if statuses else ""


def multiplicity_sentence(frame: pd.DataFrame, stratum: Stratum = TASKS) -> str:
    """What the across-task (across-set) verdicts are and assume, in claims_across_tasks.csv's (claims_across_sets')
    own words (``method``, ``assumes``; the assumption's numbers depend on T (S), so each distinct one's is given)."""
    methods = " | ".join(unique_text(frame, "method"))
    by_t = frame.drop_duplicates("assumes")
    n = f"n_{stratum.column}s"
    assumes = [str(r["assumes"]) if len(by_t) == 1 else f"at {stratum.letter} = {fmt_int(r[n])}: {r['assumes']}"
               for _, r in by_t.iterrows() if not is_missing(r["assumes"])]
    return f"Method: {methods}. Assumes: " + " | ".join(assumes) + "."


def _verdict(value: Any) -> Cell:
    """An across-task verdict in words, classed by its colour."""
    return text_cell(value, "verdict " + VERDICT_CSS.get(str(value), ""))


def _over_cell(r: pd.Series, stratum: Stratum = TASKS) -> Cell:
    """"2 tasks", or "2 of 3 tasks (1 absent)": the strata (tasks, member sets) the row's verdicts are over."""
    c = stratum.column
    t, absent = as_float(r[f"n_{c}s"]), as_float(r["absent"])
    text = f"{fmt_int(t)} {stratum.noun}{'s' if t != 1 else ''}"
    if absent > 0:
        text = f"{fmt_int(t)} of {fmt_int(t + absent)} {stratum.plural} ({fmt_int(absent)} absent)"
    return Cell(text, {f"n_{c}s": t, "absent": absent})


def across_anchor(r: pd.Series, stratum: Stratum = TASKS) -> str:
    """The HTML anchor of a claims_across_tasks row (claims_across_sets: its env too) in its section's table."""
    raw = (f"across-{r['claim_id']}-{r['scenario']}-{r['variant']}" if stratum is TASKS
           else f"across-sets-{r['claim_id']}-{r['env']}-{r['scenario']}-{r['variant']}")
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in raw)


@dataclass(frozen=True)
class AcrossView:
    """How the report shows the across tables of one kind of strata: the claims table it reads, its strata's words
    (:class:`Stratum`), the ids and titles of its board lines and of its section, the board caption's first
    sentence, and its rliable tables (:class:`picker.stats.rliable_tasks.Over`) with what the captions say a
    configuration is normalised by in each stratum (``normalised_by``, after "normalised per task")."""

    table: str
    stratum: Stratum
    board_id: str
    title: str
    section: str
    board_lead: str
    over: Over = OVER_TASKS
    normalised_by: str = ""
    #: whether each board line links to its row in the section's table (else to the section: no table of its own)
    row_links: bool = True

    @property
    def aggregates(self) -> str:
        """aggregates_across_tasks (aggregates_across_sets)."""
        return self.over.tables[0]

    @property
    def improvement(self) -> str:
        return self.over.tables[1]

    @property
    def profiles(self) -> str:
        return self.over.tables[2]


#: claims_across_tasks.csv: one line per (claim, scenario, variant) over the tasks (envs)
TASK_VIEW = AcrossView("claims_across_tasks", TASKS, "board_across", "Across tasks", SECTION_ID,
                       "One line per claim, scenario and variant over the tasks (envs) that have its scenario: each "
                       "task's headline verdict above (its sign test at {alpha:g}) counted; a task without the "
                       "scenario is absent, neither tested nor a failure. ")
#: claims_across_sets.csv (``scenarios.per_seed``): one line per (claim, env, scenario family, variant) over its
#: member sets
SET_VIEW = AcrossView("claims_across_sets", SETS, "board_sets", "Across member sets", "across_sets",
                      "One line per claim, env, scenario and variant over the scenario's member sets (one per "
                      "sub-policy training seed, each chosen by the scenario's rule from that seed's checkpoints "
                      "alone, with its own picker seeds): each set's headline verdict above (its sign test at "
                      "{alpha:g}) counted; a set not built (its members not split by the rule) or without a "
                      "headline is absent, neither tested nor a failure. The verdicts are over the sets built, "
                      "not over every member set the training could make. ",
                      OVER_SETS, ", each by its own best member and the env's random actions")
#: claims_across_tasks_sets.csv (tasks and member sets both): one line per (claim, scenario family, variant) over every
#: (task, member set) pair, on the board only (its per-task verdicts are claims_across_sets')
TASK_SET_VIEW = AcrossView("claims_across_tasks_sets", TASK_SETS, "board_tasks_sets", "Across tasks and member sets",
                           SET_VIEW.section,
                           "One line per claim, scenario and variant over the (task, member set) pairs: the member "
                           "sets nested within each task (a set is built from its own task's checkpoints, so no set "
                           "is paired across tasks), each pair's headline verdict above (its sign test at {alpha:g}) "
                           "counted, then the tasks on which every member set is supported (k of T, each task's "
                           "intersection at {alpha:g}: at most T alpha wrongly counted on average); a pair not "
                           "built or without a headline is absent, and a task with none is absent and named. The "
                           "per-task verdicts are the lines across member sets above. ",
                           OVER_SETS, row_links=False)


def across_board_table(stats: StatsBundle, meta: dict[str, Any], view: AcrossView = TASK_VIEW) -> Table | None:
    """The verdict board's lines across tasks (``view``: :data:`TASK_VIEW`) or member sets (:data:`SET_VIEW`):
    one per row of the view's table, its headline sentence, the strata it is over, and the "on every task" and
    "on at least one task" verdicts (of member sets: "... member set"; nested, :data:`TASK_SET_VIEW`: "... (task,
    member set) pair"); None without rows (a single-env config, or one without ``scenarios.per_seed``)."""
    across = stats[view.table] if view.table in stats.tables else pd.DataFrame()
    if across.empty:
        return None
    stratum, c = view.stratum, view.stratum.column
    rows = [[Cell(str(r["headline"]), link=across_anchor(r, stratum) if view.row_links else view.section),
             _over_cell(r, stratum),
             _verdict(r[f"every_{c}"]), _verdict(r[f"at_least_one_{c}"])] for _, r in across.iterrows()]
    alpha = 1 - confidence(meta)
    return Table(id=view.board_id, title=view.title,
                 caption=view.board_lead.format(alpha=alpha) + multiplicity_sentence(across, stratum),
                 columns=[f"across {stratum.plural}", "over", stratum.every, stratum.any], rows=rows,
                 align="p{0.5\\linewidth}lll")


def claims_across_table(stats: StatsBundle, meta: dict[str, Any], view: AcrossView = TASK_VIEW) -> Table | None:
    """claims_across_tasks.csv (``view``: :data:`TASK_VIEW`) or claims_across_sets.csv (:data:`SET_VIEW`) as it is:
    per row each stratum's verdict, the two verdicts across them, the strata supported at alpha / T (S) and the
    bound on wrong supports of the count; None without rows."""
    across = stats[view.table] if view.table in stats.tables else pd.DataFrame()
    if across.empty:
        return None
    stratum, c = view.stratum, view.stratum.column

    def where(r: pd.Series) -> str:
        named = f"{r['scenario']} / {r['variant']}" if r["variant"] else r["scenario"]
        return named if stratum is TASKS else f"{r['env']}: {named}"

    rows = [[text_cell(r["claim_id"]), text_cell(where(r)), text_cell(r[f"{c}s"]), _over_cell(r, stratum),
             _verdict(r[f"every_{c}"]), _verdict(r[f"at_least_one_{c}"]), int_cell(r["supported_corrected"]),
             Cell(fmt(r["false_supports_bound"], 2), {"value": as_float(r["false_supports_bound"])}),
             text_cell(r["detail"])]
            for _, r in across.iterrows()]
    if stratum is TASKS:
        caption = ("Each claim's headline verdicts on the tasks (envs), from the per-task rows of the claims "
                   "audit: per task its verdict; on every task and on at least one task, the two verdicts "
                   "across them; supported at alpha / T, the tasks whose sign test still decides at the "
                   "Bonferroni level; wrong supports, the most tasks that the count “k of T, each at alpha” "
                   "supports wrongly on average (T alpha). ")
    else:
        caption = ("Each claim's headline verdicts on the member sets of a scenario on one env (one set per "
                   "sub-policy training seed), from the per-set rows of the claims audit, each over its own picker "
                   "seeds: per member set its verdict; on every member set and on at least one member set, the two "
                   "verdicts across them; supported at alpha / S, the sets whose sign test still decides at the "
                   "Bonferroni level; wrong supports, the most sets that the count “k of S, each at alpha” "
                   "supports wrongly on average (S alpha). The sets are those this run trained, few: the verdicts "
                   "say how far a claim held for other members drawn the same way, not for every member set. ")
    return Table(id=view.table, title="Claims across tasks" if stratum is TASKS else "Claims across member sets",
                 caption=caption + multiplicity_sentence(across, stratum),
                 columns=["id", "scenario", f"per {stratum.noun}", "over", stratum.every, stratum.any,
                          f"supported at alpha / {stratum.letter}", "wrong supports (mean) at most",
                          "how it was counted"],
                 rows=rows, align="llp{0.22\\linewidth}lllrrp{0.25\\linewidth}",
                 row_ids=[across_anchor(r, stratum) for _, r in across.iterrows()])


def normalization_sentence(frame: pd.DataFrame, view: AcrossView = TASK_VIEW) -> str:
    """Each scenario's per-task normalisation (across member sets: each env's family's, per set), as the table's
    ``normalization`` column names it."""
    keys = ["scenario"] if view.stratum is TASKS else ["env", "scenario"]
    parts = [f"{' '.join(map(str, key if isinstance(key, tuple) else (key,)))}: "
             f"{'; '.join(unique_text(group, 'normalization'))}"
             for key, group in frame.groupby(keys, sort=False)]
    how = f"{view.normalised_by}," if view.normalised_by else ""
    return f"Normalised per {view.stratum.noun}{how} as " + " | ".join(parts) + "." if parts else ""


def _rliable_frame(stats: StatsBundle, name: str) -> pd.DataFrame:
    """An rliable table across strata, empty when the stats stage wrote none."""
    return stats[name] if name in stats.tables else pd.DataFrame()


def aggregates_across_table(stats: StatsBundle, meta: dict[str, Any], view: AcrossView = TASK_VIEW) -> Table | None:
    """rliable's aggregates across tasks (``view``: :data:`TASK_VIEW`) or member sets (:data:`SET_VIEW`): one row per
    (scenario, label), IQM and optimality gap with their intervals; None without rows."""
    agg = _rliable_frame(stats, view.aggregates)
    if agg.empty:
        return None
    stratum, runs = view.stratum, view.over.runs
    n, many = stratum.noun, stratum.plural
    metrics = [m for m in ACROSS_METRICS if m in set(agg["metric"])]
    rows = metric_rows(agg, metrics, f"{stratum.column}s")
    which = ("run on two tasks or more" if stratum is TASKS
             else "with two member sets or more built on an env")
    caption = (f"rliable aggregates across {many}: for each scenario {which}, each configuration's "
               f"normalised final scores as a matrix of {runs} (the seeds every {n} has, in order) by {many}, with "
               f"{confidence_percent(meta)}% stratified bootstrap intervals ({meta.get('bootstrap_reps', '?')} "
               f"resamples of {runs} within each {n}). IQM: interquartile mean; optimality gap: mean shortfall below "
               f"1 (lower is better); best-member: on each {n} that {n}'s best member. "
               + normalization_sentence(agg, view) + " " + status_sentence(agg))
    return Table(id=view.aggregates, title=f"Aggregate performance across {many} (rliable)", caption=caption,
                 columns=["scenario", "label", *[ACROSS_METRICS[m] for m in metrics], runs, many], rows=rows,
                 align="ll" + "r" * (len(metrics) + 1) + "l")


def improvement_across_table(stats: StatsBundle, meta: dict[str, Any], view: AcrossView = TASK_VIEW) -> Table | None:
    """rliable's probability of improvement across tasks (``view``: :data:`TASK_VIEW`) or member sets
    (:data:`SET_VIEW`) of each picker over each stratum's best member and the random picker at its term; None without
    rows."""
    imp = _rliable_frame(stats, view.improvement)
    if imp.empty:
        return None
    stratum, runs = view.stratum, view.over.runs
    n, many = stratum.noun, stratum.plural
    rows = [improvement_cells(r) + [
             Cell(f"{fmt_int(r['n_a'])}/{fmt_int(r['n_b'])}", {"n_a": as_float(r["n_a"]), "n_b": as_float(r["n_b"])}),
             text_cell(r[f"{stratum.column}s"])] for _, r in imp.iterrows()]
    return Table(id=view.improvement, title=f"Probability of improvement across {many}",
                 caption=(f"P(X > Y) across {many}: on each {n} the probability that a run of the picker scores "
                          f"above a run of the baseline (Mann-Whitney form, ties one half), averaged over the {many} "
                          f"(rliable), with a {confidence_percent(meta)}% stratified bootstrap interval ({runs} of "
                          f"each resampled within each {n}). Baselines: each {n}'s best member, and the random picker "
                          f"at the same term. " + status_sentence(imp)),
                 columns=["scenario", "picker", "baseline", "P(improvement)", runs, many], rows=rows,
                 align="lllrrl")
