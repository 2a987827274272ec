"""Every stats table builder, under the name callers import it by; each lives in the module of its job.

- :mod:`.settings`: :class:`Settings` (the config's ``stats`` section) and each table's ``COLUMNS``.
- :mod:`.references`: what a run scores, a scenario's member rewards and its best member.
- :mod:`.records`: the inputs copied into tidy rows (episodes, evaluations, runs, selections, imports, failed,
  picker_cost, timeline, timeline_q).
- :mod:`.summaries`: each configuration over its seeds (curves, selection_summary, condition_match, tests).
- :mod:`.paper_tables`: the paper's own numbers (paper) and its Figure 6 recomputed (figure6).
- :mod:`.rliable_tables`: aggregates, improvement, profiles, efficiency.
- :mod:`.claims`: claims and claim_sequence.

Column meanings are documented in ``picker/stats/__init__.py``.
"""

from __future__ import annotations

from picker.stats.paper_tables import figure6_table, paper_table
from picker.stats.records import (episodes_table, evaluations_table, failed_table, imports_table, picker_cost_table,
                                  runs_table, selections_table, timeline_q_table, timeline_table)
from picker.stats.references import best_member, final_mean, run_score, scenario_configs, scenario_rewards
from picker.stats.rliable_tables import RLIABLE_TABLES, normalization, rliable_tables
from picker.stats.settings import COLUMNS, KEYS, Settings
from picker.stats.summaries import (condition_match_table, curves_table, per_seed_shares, selection_summary_table,
                                    tests_table)

__all__ = ["COLUMNS", "KEYS", "RLIABLE_TABLES", "Settings", "best_member", "condition_match_table", "curves_table",
           "episodes_table", "evaluations_table", "failed_table", "figure6_table", "final_mean", "imports_table",
           "normalization", "paper_table", "per_seed_shares", "picker_cost_table", "rliable_tables", "run_score",
           "runs_table", "scenario_configs", "scenario_rewards", "selection_summary_table", "selections_table",
           "tests_table", "timeline_q_table", "timeline_table"]
