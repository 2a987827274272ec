"""The report's figures across tasks (envs), for a config whose claims run on two envs or more, and across member
sets (config ``scenarios.per_seed``): rliable's aggregates (IQM, optimality gap) and performance profiles, drawn as
the stats stage gave them (aggregates_across_tasks.csv, profiles_across_tasks.csv and their ``_across_sets`` twins;
:mod:`picker.stats.rliable_tasks`), in the shapes of the per-env figures
(:func:`picker.report.extension_figures.fig_aggregates`, ``fig_profiles``). Each takes the view of its strata
(:data:`picker.report.across_tables.TASK_VIEW`, ``SET_VIEW``). Their captions carry the tables' ``status``:
descriptive, deciding nothing. Without rows (a single-env config; one without member sets) each returns None.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from picker.report import plotting
from picker.report.across_tables import ACROSS_METRICS, TASK_VIEW, AcrossView, status_sentence
from picker.report.data import StatsBundle, confidence_percent
from picker.report.extension_figures import draw_aggregates, draw_profiles
from picker.report.plotting import Figure


def _rows(stats: StatsBundle, name: str) -> pd.DataFrame:
    return stats[name] if name in stats.tables else pd.DataFrame()


def fig_aggregates_across(stats: StatsBundle, out: Path, view: AcrossView = TASK_VIEW) -> Figure | None:
    """IQM and optimality gap across tasks (``view``: ``TASK_VIEW``) or member sets (``SET_VIEW``): one panel per
    metric, a label per row, the estimate and its stratified bootstrap interval; None without rows."""
    agg = _rows(stats, view.aggregates)
    if agg.empty:
        return None
    n, many = view.stratum.noun, view.stratum.plural
    agg = agg[agg["metric"].isin(list(ACROSS_METRICS))]
    fig = draw_aggregates(agg, [m for m in ACROSS_METRICS if m in set(agg["metric"])])
    caption = (f"rliable aggregates across {many}: the estimate (tick) with {confidence_percent(stats.metadata)}% "
               f"stratified bootstrap intervals (bar) over the {view.over.runs} of each {n}, per label; colour is the "
               f"scenario. Scores normalised per {n}{view.normalised_by}; optimality gap: lower is better. "
               + status_sentence(agg))
    fid = view.aggregates
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, f"Aggregate intervals across {many} (IQM, optimality gap)", caption, pdf, png)


def fig_profiles_across(stats: StatsBundle, out: Path, view: AcrossView = TASK_VIEW) -> Figure | None:
    """Performance profiles across tasks (``view``: ``TASK_VIEW``) or member sets (``SET_VIEW``), one panel per
    scenario: the fraction of runs of every stratum above each normalised score, with its band; None without rows."""
    prof = _rows(stats, view.profiles)
    if prof.empty:
        return None
    n, many = view.stratum.noun, view.stratum.plural
    fig = draw_profiles(prof)
    caption = (f"Performance profiles across {many}: the fraction of {view.over.runs}, over every {n}, scoring above "
               f"τ (scores normalised per {n}{view.normalised_by}), with {confidence_percent(stats.metadata)}% "
               f"stratified bootstrap bands (rliable). " + status_sentence(prof))
    fid = view.profiles
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, f"Performance profiles across {many}", caption, pdf, png)
