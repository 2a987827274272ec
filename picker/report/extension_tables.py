"""The tables beyond the paper: rliable aggregates over runs, probability of improvement, hypothesis tests
against the baselines, and whether the picker switches when a switching env's condition does.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from picker.report.data import StatsBundle, confidence_percent
from picker.report.formatting import Cell, Table, as_float, fmt_int, int_cell, interval_cell, num_cell, text_cell

#: rliable's aggregate metrics, in the order of the table's columns, as the report names them
METRIC_NAMES = {"iqm": "IQM", "median": "median", "mean": "mean", "optimality_gap": "optimality gap"}


def metric_rows(agg: pd.DataFrame, metrics: list[str], last: str) -> list[list[Cell]]:
    """One row per (scenario, label) of an rliable aggregates table: scenario, label, each metric's estimate
    [interval] (– where it has none), the runs, and the ``last`` column's value."""
    rows = []
    for (scenario, label), group in agg.groupby(["scenario", "label"], sort=False):
        row = [text_cell(scenario), text_cell(label)]
        for metric in metrics:
            m = group[group["metric"] == metric]
            row.append(interval_cell(m["estimate"].iloc[0], m["ci_low"].iloc[0], m["ci_high"].iloc[0], 3)
                       if not m.empty else Cell("–"))
        rows.append(row + [int_cell(group["n_runs"].iloc[0]), text_cell(group[last].iloc[0])])
    return rows


def improvement_cells(r: pd.Series) -> list[Cell]:
    """An improvement row's scenario, picker, baseline and P(improvement) [interval], as both improvement tables
    show them."""
    return [text_cell(r["scenario"]), text_cell(r["label"]), text_cell(r["baseline"]),
            interval_cell(r["probability"], r["ci_low"], r["ci_high"], 0, pct=True)]


def aggregates_table(stats: StatsBundle, meta: dict[str, Any]) -> Table:
    """rliable aggregates: one row per (scenario, label), one column per metric, estimate [interval]."""
    agg = stats["aggregates"]
    metrics = [m for m in METRIC_NAMES if m in set(agg["metric"])]
    rows = metric_rows(agg, metrics, "normalization")
    ci = confidence_percent(meta)
    reps = meta.get("bootstrap_reps", "?")
    caption = (f"rliable aggregates of normalised final scores over runs (seeds), with {ci}% stratified bootstrap "
               f"intervals ({reps} resamples). IQM: interquartile mean; optimality gap: mean shortfall below 1 "
               f"(lower is better). Normalisation as named in the last column.")
    return Table(id="aggregates", title="Aggregate performance (rliable)", caption=caption,
                 columns=["scenario", "label", *[METRIC_NAMES[m] for m in metrics], "runs", "normalisation"],
                 rows=rows, align="ll" + "r" * (len(metrics) + 1) + "l")


def improvement_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """rliable's probability of improvement of each picker over each baseline; None without comparisons."""
    imp = stats["improvement"]
    if imp.empty:
        return None
    rows = [improvement_cells(r) for _, r in imp.iterrows()]
    ci = confidence_percent(meta)
    return Table(id="improvement", title="Probability of improvement",
                 caption=(f"P(X > Y): the probability that a run of the picker scores above a run of the baseline "
                          f"(rliable, Mann-Whitney form), with a {ci}% bootstrap interval over runs."),
                 columns=["scenario", "picker", "baseline", "P(improvement)"], rows=rows, align="lllr")


def tests_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Two-sample tests of picker runs against baseline runs, Holm-corrected p and the effect; None without tests."""
    tests = stats["tests"]
    if tests.empty:
        return None
    rows = [[text_cell(r["scenario"]), text_cell(r["label"]), text_cell(r["baseline"]), text_cell(r["test"]),
             num_cell(r["statistic"], 2), num_cell(r["p_value"], 3), num_cell(r["p_holm"], 3),
             interval_cell(r["effect"], r["effect_ci_low"], r["effect_ci_high"]), num_cell(r["effect_size"], 2),
             Cell(f"{fmt_int(r['n_a'])}/{fmt_int(r['n_b'])}", {"n_a": as_float(r["n_a"]), "n_b": as_float(r["n_b"])})]
            for _, r in tests.iterrows()]
    return Table(id="tests", title="Hypothesis tests against the baseline",
                 caption=("Two-sample tests of picker runs against the baseline's runs (seeds as samples); p_holm is "
                          "Holm-corrected over the family shown; effect is the difference of means with its interval."),
                 columns=["scenario", "picker", "baseline", "test", "stat.", "p", "p (Holm)", "effect [CI]",
                          "effect size", "n"], rows=rows, align="llllrrrrrr")


def condition_match_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Beyond the paper: on switching envs, how often the pick was the member of the current condition."""
    match = stats["condition_match"]
    if match.empty:
        return None
    ci = confidence_percent(meta)
    rows = [[text_cell(r["scenario"]), text_cell(r["label"]), interval_cell(r["mean"], r["ci_low"], r["ci_high"], pct=True),
             int_cell(r["n_seeds"])] for _, r in match.iterrows()]
    return Table(id="condition_match", title="Does the picker switch when the condition does?",
                 caption=(f"Share of final-evaluation environment steps run by the member of the condition they ran "
                          f"under (members[i] for condition i, as the scenario lists them): mean over seeds of each "
                          f"run's episode mean, with a {ci}% t interval over seeds. The oracle picks by the "
                          f"indicator (100%); a random picker matches about one step in M; a picker that learned to "
                          f"read the indicator lies near the oracle."),
                 columns=["scenario", "configuration", "steps on the condition's member", "seeds"], rows=rows)
