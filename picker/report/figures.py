"""Every figure of the report, drawn from the statistics tables (curves and bands as given, nothing re-estimated).

:func:`build_figures` draws them in report order. The figures themselves live by what they show:
:mod:`~picker.report.claim_figures` (how each verdict was reached), :mod:`~picker.report.paper_figures` and
:mod:`~picker.report.picker_curves` (the paper's Figs. 2 to 6), :mod:`~picker.report.extension_figures` (beyond the
paper), :mod:`~picker.report.across_figures` (across tasks, for a config of several envs); what they share (style, colours, writing the files) is :mod:`~picker.report.plotting`. Their names are
importable from here too.
"""

from __future__ import annotations

from pathlib import Path

from picker.report.across_figures import fig_aggregates_across, fig_profiles_across
from picker.report.claim_figures import VERDICT_COLOURS, fig_claim_sequence
from picker.report.data import StatsBundle, family_scenarios
from picker.report.extension_figures import (fig_aggregates, fig_efficiency, fig_improvement, fig_profiles,
                                             fig_selection_time, fig_timeline, timeline_keys)
from picker.report.paper_figures import (PAPER_RESULTS, fig2_subpolicy_curves, fig6_reward_vs_term, fig_selection,
                                         paper_curves)
from picker.report.picker_curves import fig3_picker_curves
from picker.report.plotting import Figure, member_colours, set_style

__all__ = ["PAPER_RESULTS", "VERDICT_COLOURS", "Figure", "build_figures", "fig2_subpolicy_curves", "fig3_picker_curves",
           "fig6_reward_vs_term", "fig_aggregates", "fig_aggregates_across", "fig_claim_sequence", "fig_efficiency", "fig_improvement",
           "fig_profiles", "fig_profiles_across", "fig_selection", "fig_selection_time", "fig_timeline", "member_colours", "paper_curves"]


def build_figures(stats: StatsBundle, out_dir: str | Path, scenarios: dict[str, str]) -> dict[str, Figure]:
    """Draw every figure the tables allow into ``out_dir``; return them by id in report order."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    set_style()
    figures: list[Figure | None] = [fig_claim_sequence(stats, out), fig2_subpolicy_curves(stats, out),
                                    fig3_picker_curves(stats, out, scenarios)]
    # with scenarios.per_seed a role's scenario is a family of member sets: one figure a set
    if scenarios.get("differ"):
        figures += [fig_selection(stats, out, name, "4") for name in family_scenarios(stats, scenarios["differ"])]
    if scenarios.get("similar"):
        figures += [fig_selection(stats, out, name, "5") for name in family_scenarios(stats, scenarios["similar"])]
    figures += [fig6_reward_vs_term(stats, out, scenarios), fig_aggregates(stats, out), fig_improvement(stats, out),
                fig_profiles(stats, out), fig_efficiency(stats, out), fig_selection_time(stats, out)]
    figures += [fig_timeline(stats, out, scenario, env) for env, scenario in timeline_keys(stats["timeline"])]
    figures += [fig_aggregates_across(stats, out), fig_profiles_across(stats, out)]  # None for a single env
    return {f.id: f for f in figures if f is not None}
