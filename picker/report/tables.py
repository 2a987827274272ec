"""Every table of the report, by id: the builders of each part of the report called in report order."""

from __future__ import annotations

from picker.report.across_tables import (SET_VIEW, TASK_SET_VIEW, across_board_table, aggregates_across_table,
                                         claims_across_table, improvement_across_table)
from picker.report.board import board_table
from picker.report.claim_tables import claims_levels_table, claims_table, waves_table
from picker.report.data import StatsBundle, family_scenarios
from picker.report.extension_tables import aggregates_table, condition_match_table, improvement_table, tests_table
from picker.report.formatting import Table
from picker.report.member_sets import (board_sets_table, claims_across_sets_table, member_sets_table,
                                       variance_split_table)
from picker.report.paper_tables import figure6_sound_table, figure6_table, selection_table
from picker.report.run_tables import (failed_runs_table, imports_sources_table, imports_table, picker_cost_table,
                                      runs_table)


def build_tables(stats: StatsBundle, scenarios: dict[str, str]) -> dict[str, Table]:
    """Every table of the report by id. ``scenarios`` maps role (differ, similar) to a configured scenario name."""
    meta = stats.metadata
    out: list[Table | None] = []
    # with scenarios.per_seed a role's scenario is a family of member sets: one table a set
    if scenarios.get("differ"):
        out += [selection_table(stats, name, "4", meta) for name in family_scenarios(stats, scenarios["differ"])]
    if scenarios.get("similar"):
        out += [selection_table(stats, name, "5", meta) for name in family_scenarios(stats, scenarios["similar"])]
    for scenario in dict.fromkeys(stats["figure6"]["scenario"]):
        out += [figure6_table(stats, scenario, meta), figure6_sound_table(stats, scenario, meta)]
    out += [board_table(stats, meta), claims_table(stats, meta), claims_levels_table(stats, meta),
            aggregates_table(stats, meta), improvement_table(stats, meta),
            tests_table(stats, meta),
            runs_table(stats, ("subpolicy", "external"), "subpolicy_runs", "Sub-policies: final evaluation per run"),
            runs_table(stats, ("member", "random_picker", "random_actions", "oracle"), "baseline_runs",
                       "Baselines: members alone, random pickers, random actions"),
            imports_table(stats, meta), imports_sources_table(stats, meta), failed_runs_table(stats, meta),
            picker_cost_table(stats, meta), condition_match_table(stats, meta), waves_table(stats, meta),
            # across tasks (envs): None for a single-env config, whose stats have no across-task rows
            across_board_table(stats, meta), claims_across_table(stats, meta), aggregates_across_table(stats, meta),
            improvement_across_table(stats, meta),
            # across member sets (scenarios.per_seed): None without member sets
            board_sets_table(stats, meta), member_sets_table(stats, meta), claims_across_sets_table(stats, meta),
            aggregates_across_table(stats, meta, SET_VIEW), improvement_across_table(stats, meta, SET_VIEW),
            variance_split_table(stats, meta),
            # across tasks and member sets, nested: None without both
            across_board_table(stats, meta, TASK_SET_VIEW)]
    return {t.id: t for t in out if t is not None}
