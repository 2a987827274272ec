"""Every figure of the report, drawn from the statistics tables (curves and bands as given, nothing re-estimated).

:func:`build_figures` draws them in report order. The figures themselves live by what they show:
:mod:`~picker.report.claim_figures` (how each verdict was reached), :mod:`~picker.report.paper_figures` and
:mod:`~picker.report.picker_curves` (the paper's Figs. 2 to 6), :mod:`~picker.report.extension_figures` (beyond the
paper), :mod:`~picker.report.across_figures` (across tasks, for a config of several envs, and across member sets); what they share (style, colours, writing the files) is :mod:`~picker.report.plotting`. Their names are
importable from here too.
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from picker.report.across_figures import fig_aggregates_across, fig_profiles_across
from picker.report.across_tables import SET_VIEW
from picker.report.claim_figures import VERDICT_COLOURS, fig_claim_sequence
from picker.report.data import StatsBundle, family_scenarios
from picker.report.extension_figures import (fig_aggregates, fig_efficiency, fig_improvement, fig_profiles,
                                             fig_selection_time, fig_timeline, timeline_keys)
from picker.report.paper_figures import (PAPER_RESULTS, fig2_subpolicy_curves, fig6_reward_vs_term, fig_selection,
                                         paper_curves)
from picker.report.picker_curves import fig3_picker_curves
from picker.report.plotting import Figure, member_colours, set_style

__all__ = ["PAPER_RESULTS", "VERDICT_COLOURS", "Figure", "build_figures", "fig2_subpolicy_curves", "fig3_picker_curves",
           "fig6_reward_vs_term", "figure_jobs", "fig_aggregates", "fig_aggregates_across", "fig_claim_sequence", "fig_efficiency", "fig_improvement",
           "fig_profiles", "fig_profiles_across", "fig_selection", "fig_selection_time", "fig_timeline", "member_colours", "paper_curves"]


def figure_jobs(stats: StatsBundle, out: Path, scenarios: dict[str, str]) -> list[tuple[Callable, tuple]]:
    """Every figure the tables allow, in report order, as ``(function, arguments)``: each draws one figure into
    ``out`` from ``stats`` alone (or returns None where its tables are empty), independent of the others."""
    jobs: list[tuple[Callable, tuple]] = [(fig_claim_sequence, (stats, out)), (fig2_subpolicy_curves, (stats, out)),
                                          (fig3_picker_curves, (stats, out, scenarios))]
    # with scenarios.per_seed a role's scenario is a family of member sets: one figure a set
    for role, number in (("differ", "4"), ("similar", "5")):
        if scenarios.get(role):
            jobs += [(fig_selection, (stats, out, name, number)) for name in family_scenarios(stats, scenarios[role])]
    jobs += [(fig6_reward_vs_term, (stats, out, scenarios))]
    jobs += [(f, (stats, out)) for f in (fig_aggregates, fig_improvement, fig_profiles, fig_efficiency, fig_selection_time)]
    jobs += [(fig_timeline, (stats, out, scenario, env)) for env, scenario in timeline_keys(stats["timeline"])]
    jobs += [(fig_aggregates_across, (stats, out)), (fig_profiles_across, (stats, out))]  # None for a single env
    # None without member sets (scenarios.per_seed)
    jobs += [(fig_aggregates_across, (stats, out, SET_VIEW)), (fig_profiles_across, (stats, out, SET_VIEW))]
    return jobs


#: the figure jobs a worker process draws by index; set in the parent just before the workers fork
_JOBS: list[tuple[Callable, tuple]] = []


def _draw(index: int) -> Figure | None:
    function, args = _JOBS[index]
    return function(*args)


def build_figures(stats: StatsBundle, out_dir: str | Path, scenarios: dict[str, str], jobs: int = 1) -> dict[str, Figure]:
    """Draw every figure the tables allow into ``out_dir``; return them by id in report order.

    ``jobs`` > 1 draws them in that many forked processes (the report rule's threads): each figure is drawn from the
    same tables and style, wherever it is drawn, so its files are the same bytes as in one process."""
    global _JOBS
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    set_style()
    todo = figure_jobs(stats, out, scenarios)
    if jobs <= 1 or len(todo) <= 1:
        figures = [function(*args) for function, args in todo]
    else:
        _JOBS = todo
        try:
            # fork: the workers inherit the tables and the style; the figures are files, so only their records return
            with ProcessPoolExecutor(max_workers=min(jobs, len(todo)), mp_context=mp.get_context("fork")) as pool:
                figures = list(pool.map(_draw, range(len(todo))))
        finally:
            _JOBS = []
    return {f.id: f for f in figures if f is not None}
