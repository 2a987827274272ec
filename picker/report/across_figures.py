"""The report's figures across tasks (envs), for a config whose claims run on two envs or more: rliable's aggregates
(IQM, optimality gap) and performance profiles across tasks, drawn as the stats stage gave them
(aggregates_across_tasks.csv, profiles_across_tasks.csv; :mod:`picker.stats.rliable_tasks`), in the shapes of the
per-env figures (:func:`picker.report.extension_figures.fig_aggregates`, ``fig_profiles``). Their captions carry the
tables' ``status``: descriptive, deciding nothing. Without rows (a single-env config) each returns None.
"""

from __future__ import annotations

from pathlib import Path

from picker.report import plotting
from picker.report.across_tables import ACROSS_METRICS, status_sentence
from picker.report.data import StatsBundle, confidence_percent
from picker.report.extension_figures import draw_aggregates, draw_profiles
from picker.report.plotting import Figure


def fig_aggregates_across(stats: StatsBundle, out: Path) -> Figure | None:
    """IQM and optimality gap across tasks: one panel per metric, a label per row, the estimate and its stratified
    bootstrap interval; None without rows."""
    agg = stats["aggregates_across_tasks"]
    if agg.empty:
        return None
    agg = agg[agg["metric"].isin(list(ACROSS_METRICS))]
    fig = draw_aggregates(agg, [m for m in ACROSS_METRICS if m in set(agg["metric"])])
    caption = (f"rliable aggregates across tasks: the estimate (tick) with {confidence_percent(stats.metadata)}% "
               f"stratified bootstrap intervals (bar) over the runs of each task, per label; colour is the scenario. "
               f"Scores normalised per task; optimality gap: lower is better. " + status_sentence(agg))
    fid = "aggregates_across_tasks"
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, "Aggregate intervals across tasks (IQM, optimality gap)", caption, pdf, png)


def fig_profiles_across(stats: StatsBundle, out: Path) -> Figure | None:
    """Performance profiles across tasks, one panel per scenario: the fraction of runs of every task above each
    normalised score, with its band; None without rows."""
    prof = stats["profiles_across_tasks"]
    if prof.empty:
        return None
    fig = draw_profiles(prof)
    caption = (f"Performance profiles across tasks: the fraction of runs, over every task, scoring above τ (scores "
               f"normalised per task), with {confidence_percent(stats.metadata)}% stratified bootstrap bands "
               f"(rliable). " + status_sentence(prof))
    fid = "profiles_across_tasks"
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, "Performance profiles across tasks", caption, pdf, png)
