"""The figures beyond the paper: rliable's aggregates, probability of improvement, performance profiles and sample
efficiency over runs; the selection shares over training time; and who acts when in the traced final episodes.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from picker.report import plotting
from picker.report.data import StatsBundle, confidence_percent
from picker.report.extension_tables import METRIC_NAMES
from picker.report.plotting import WIDTH, Figure, draw_band, figure_legend, member_colours, panel_grid, runs_label


def draw_aggregates(agg: pd.DataFrame, metrics: list[str]) -> plt.Figure:
    """One panel per metric of ``agg`` (an aggregates table's rows), a label per row: the estimate (tick) and its
    bootstrap interval (bar, coloured by scenario) as the stats stage gave them."""
    labels = list(dict.fromkeys(agg["label"]))
    fig, axes = plt.subplots(1, len(metrics), figsize=(WIDTH, 0.28 * len(labels) + 1.4), squeeze=False, sharey=True,
                             layout="constrained")
    colors = dict(zip(dict.fromkeys(agg["scenario"]), sns.color_palette("colorblind")))
    for ax, metric in zip(axes.flat, metrics):
        m = agg[agg["metric"] == metric].set_index("label").reindex(labels)
        y = np.arange(len(labels))
        for yi, (_, r) in zip(y, m.iterrows()):
            if pd.isna(r["estimate"]):
                continue
            c = colors.get(r["scenario"], "C0")
            ax.plot([r["ci_low"], r["ci_high"]], [yi, yi], color=c, lw=5, alpha=0.45, solid_capstyle="butt")
            ax.plot([r["estimate"]], [yi], "|", color="black", ms=10)
        ax.set(title=METRIC_NAMES[metric], yticks=y)
        ax.set_yticklabels(labels, fontsize=7)
        ax.invert_yaxis()
    axes.flat[0].set_xlabel("normalised score")
    return fig


def fig_aggregates(stats: StatsBundle, out: Path) -> Figure | None:
    """rliable's aggregates (IQM, median, mean, optimality gap): one panel per metric, a label per row, the
    estimate and its bootstrap interval as the stats stage gave them; None without aggregates."""
    agg = stats["aggregates"]
    if agg.empty:
        return None
    fig = draw_aggregates(agg, [m for m in METRIC_NAMES if m in set(agg["metric"])])
    caption = (f"rliable aggregate estimates (tick) with {confidence_percent(stats.metadata)}% stratified bootstrap "
               f"intervals (bar) over runs, by label; colour is the scenario. Optimality gap: lower is better.")
    pdf, png = plotting.save_figure(fig, out, "aggregates")
    return Figure("aggregates", "Aggregate intervals (IQM, median, mean, optimality gap)", caption, pdf, png)


def fig_improvement(stats: StatsBundle, out: Path) -> Figure | None:
    """Probability of improvement of each picker over its baseline, with its interval, against 0.5."""
    imp = stats["improvement"]
    if imp.empty:
        return None
    fig, ax = plt.subplots(figsize=(WIDTH, 0.3 * len(imp) + 1.2), layout="constrained")
    y = np.arange(len(imp))
    ax.errorbar(imp["probability"], y, xerr=np.clip(np.vstack([imp["probability"] - imp["ci_low"],
                                                               imp["ci_high"] - imp["probability"]]), 0, None),
                fmt="o", capsize=3)
    ax.axvline(0.5, color="0.4", ls="--", lw=1)
    ax.set_yticks(y, [f"{r.label} vs {r.baseline}" for r in imp.itertuples()], fontsize=7)
    ax.invert_yaxis()
    ax.set(xlim=(0, 1), xlabel="P(picker run > baseline run)")
    caption = (f"Probability of improvement of each picker over its baseline, with "
               f"{confidence_percent(stats.metadata)}% bootstrap intervals over runs; 0.5 means no difference.")
    pdf, png = plotting.save_figure(fig, out, "improvement")
    return Figure("improvement", "Probability of improvement", caption, pdf, png)


def draw_profiles(prof: pd.DataFrame) -> plt.Figure:
    """One panel per scenario of ``prof`` (a profiles table's rows): each label's fraction of runs above each
    normalised score τ, with its band, as the stats stage gave them."""
    scenarios = list(dict.fromkeys(prof["scenario"]))
    fig, axes = panel_grid(len(scenarios), max_cols=2, height=3.2)
    for ax, scenario in zip(axes.flat, scenarios):
        group = prof[prof["scenario"] == scenario]
        for (label, g), color in zip(group.groupby("label", sort=False), sns.color_palette("husl", group["label"].nunique())):
            draw_band(ax, g, "tau", "fraction", "ci_low", "ci_high", label, color)
        ax.set(title=scenario, xlabel="normalised score τ", ylabel="fraction of runs > τ", ylim=(0, 1.02))
    figure_legend(fig, axes)
    return fig


def fig_profiles(stats: StatsBundle, out: Path) -> Figure | None:
    """Performance profiles per scenario: the fraction of runs above each normalised score, with its band."""
    prof = stats["profiles"]
    if prof.empty:
        return None
    fig = draw_profiles(prof)
    caption = (f"Performance profiles: fraction of runs scoring above τ, with {confidence_percent(stats.metadata)}% "
               f"bootstrap bands over runs (rliable).")
    pdf, png = plotting.save_figure(fig, out, "profiles")
    return Figure("profiles", "Performance profiles", caption, pdf, png)


def fig_efficiency(stats: StatsBundle, out: Path) -> Figure | None:
    """Sample efficiency per (scenario, variant): the IQM of normalised scores at each training step, per term."""
    eff = stats["efficiency"]
    if eff.empty:
        return None
    panels = list(eff.groupby(["scenario", "variant"], sort=False).groups)
    fig, axes = panel_grid(len(panels), max_cols=2, height=3.2, sharey=True)  # normalised scores: one scale
    terms = sorted(int(t) for t in eff["term"].dropna().unique())
    palette = dict(zip(terms, sns.color_palette("viridis", len(terms))))
    for ax, (scenario, variant) in zip(axes.flat, panels):
        group = eff[(eff["scenario"] == scenario) & (eff["variant"] == variant)]
        for term, g in group.groupby("term", sort=True):
            draw_band(ax, g, "step", "iqm", "ci_low", "ci_high", runs_label(f"k={int(term)}", g), palette[int(term)])
        ax.set(title=f"{scenario} / {variant}", xlabel="picker training env steps", ylabel="IQM normalised score")
    figure_legend(fig, axes)
    caption = (f"Sample efficiency: IQM of normalised evaluation scores over runs at each training step, with "
               f"{confidence_percent(stats.metadata)}% bootstrap bands over runs.")
    pdf, png = plotting.save_figure(fig, out, "efficiency")
    return Figure("efficiency", "Sample-efficiency curves", caption, pdf, png)


def fig_selection_time(stats: StatsBundle, out: Path) -> Figure | None:
    """Cumulative selection shares over training, one panel per (scenario, variant, term), one line per seed."""
    sel = stats["selections"]
    sel = sel[sel["phase"] == "train"] if not sel.empty else sel
    if sel.empty:
        return None
    panels = list(sel.groupby(["scenario", "variant", "term"], sort=True).groups)
    fig, axes = panel_grid(len(panels), max_cols=3, height=2.6)
    palette = member_colours(stats)
    for ax, (scenario, variant, term) in zip(axes.flat, panels):
        group = sel[(sel["scenario"] == scenario) & (sel["variant"] == variant) & (sel["term"] == term)]
        for (member, seed), g in group.groupby(["member", "seed"], sort=False):
            first = seed == group["seed"].iloc[0]
            ax.plot(g["step"], g["share"], color=palette[str(member)], lw=1.2, alpha=0.8, label=member if first else None)
        ax.set(title=f"{scenario}/{variant}/k={int(term)}", xlabel="env steps", ylabel="share", ylim=(0, 1))
    figure_legend(fig, axes, title="member")
    caption = ("Selection shares over training time: cumulative share of environment steps per member, "
               "one line per seed (no averaging).")
    pdf, png = plotting.save_figure(fig, out, "selection_time")
    return Figure("selection_time", "Selection shares over training", caption, pdf, png)


def _episode_row(strip: plt.Axes, ep: pd.DataFrame, episode: int, y: int, term: int, colours: dict[str, Any],
                 greys: list[Any], conditioned: bool) -> list[tuple[float, str]]:
    """One traced episode at height ``y``: a bar per member's segments, ticks where decisions begin and, on a
    switching env, the condition on the row above; the (y, label) of each row drawn."""
    for member, group in ep.groupby("member", sort=True):
        strip.broken_barh(list(zip(group["start"], group["end"] - group["start"])), (y - 0.4, 0.8),
                          facecolors=colours.get(str(member), "grey"), edgecolors="none", lw=0, label=str(member))
    if term > 1:  # where each decision began (every step at k = 1: the colour changes say it all)
        starts = np.arange(0, int(ep["end"].max()) if len(ep) else 0, term)
        strip.vlines(starts, y - 0.4, y - 0.25, colors="black", lw=0.3)
    labels = [(y, f"ep {episode}")]
    if conditioned:
        for _, seg in ep.iterrows():
            strip.broken_barh([(seg["start"], seg["end"] - seg["start"])], (y + 0.6, 0.8),
                              facecolors=greys[1 + int(seg["condition"]) % 5] if seg["condition"] >= 0 else "white",
                              edgecolors="none", lw=0)
        labels.append((y + 1, f"ep {episode} condition"))
    return labels


def _timeline_strip(strip: plt.Axes, panel: pd.DataFrame, term: int, episodes: list[int], conditioned: bool,
                    title: str, colours: dict[str, Any]) -> None:
    """A (variant, term)'s strips: one row per traced episode of its first seed (two on a switching env), the first
    episode on top."""
    greys = sns.color_palette("Greys", 6)  # one shade per condition
    rows = len(episodes) * (2 if conditioned else 1)
    labels = []
    for row, episode in enumerate(episodes):
        y = (len(episodes) - 1 - row) * (2 if conditioned else 1)  # its condition, if any, on the row above
        labels += _episode_row(strip, panel[panel["episode"] == episode], episode, y, term, colours, greys,
                               conditioned)
    strip.set_yticks([y for y, _ in labels], [text for _, text in labels], fontsize=7)
    strip.set(xlim=(0, float(panel["end"].max())), ylim=(-0.6, rows - 0.4), title=title)
    strip.tick_params(axis="x", labelbottom=False)
    strip.grid(False)


def _timeline_caption(where: str, conditioned: bool, with_oracle: bool) -> str:
    """What the strips, ticks, condition rows and Q-values of a timeline are: one seed, not a statistic."""
    return (f"Who acts when on {where}: each strip is one traced final-evaluation episode of the first picker "
            "seed (the first evaluation.trace_episodes episodes), coloured by the member acting at each env step; "
            "ticks mark where decisions begin (k > 1)"
            + ("; above each episode, the condition it ran under (one grey shade per condition)" if conditioned else "")
            + ("; the oracle's strip (the member of the current condition at every step) last, on the same episodes"
               if with_oracle else "")
            + ". Below, each member's Q-value at every decision of the first traced episode. One seed, no "
            "averaging: a picture of what a run did, not a statistic.")


def timeline_keys(timeline: pd.DataFrame) -> list[tuple[str | None, str]]:
    """The (env, scenario) of each timeline figure, env by env in the table's order: with one env (or no env
    column) env is None, one figure a scenario as before; with several envs (tasks) one figure a (env, scenario)."""
    if timeline.empty:
        return []
    if "env" not in timeline or timeline["env"].nunique() < 2:
        return [(None, str(s)) for s in dict.fromkeys(timeline["scenario"])]
    return [(str(env), str(s)) for env in dict.fromkeys(timeline["env"])
            for s in dict.fromkeys(timeline[timeline["env"] == env]["scenario"])]


def timeline_id(env: str | None, scenario: str) -> str:
    """The figure id (and file name) of a timeline: ``timeline_<scenario>``, or with an env
    ``timeline_<env>_<scenario>``, the env's characters other than letters, digits, ``_`` and ``-`` as ``-``."""
    return f"timeline_{scenario}" if env is None else f"timeline_{re.sub(r'[^A-Za-z0-9_-]', '-', env)}_{scenario}"


def _of(frame: pd.DataFrame, env: str | None, scenario: str) -> pd.DataFrame:
    """``frame``'s rows of ``scenario`` (and of ``env`` unless None)."""
    if frame.empty:
        return frame
    return frame[(frame["scenario"] == scenario) & ((frame["env"] == env) if env is not None else True)]


def fig_timeline(stats: StatsBundle, out: Path, scenario: str, env: str | None = None) -> Figure | None:
    """Who acts when: for each variant and term of ``scenario`` (on ``env``; None: every env of the table, for a
    single-env one), one strip per traced final episode of the first picker seed, coloured by the acting member
    (the report's member colours), with ticks where decisions begin and, on a switching env, the condition above;
    under it, every member's Q-value at each decision of the first episode."""
    segments = _of(stats["timeline"], env, scenario)
    if segments.empty:
        return None
    q_values = _of(stats["timeline_q"], env, scenario)
    where = scenario if env is None else f"{env} / {scenario}"
    # the oracle (switching envs: the member of the current condition at every step) last, with no Q-values
    panels = sorted({(str(v), int(t)) for v, t in zip(segments["variant"], segments["term"])},
                    key=lambda vt: (vt[0] == "oracle", vt[0], vt[1]))
    episodes = sorted(int(e) for e in segments["episode"].unique())
    conditioned = bool((segments["condition"] >= 0).any())
    rows = len(episodes) * (2 if conditioned else 1)
    strip_h, q_h = 0.28 * rows + 0.35, 1.25
    heights = [h for variant, _ in panels for h in (strip_h, 0.01 if variant == "oracle" else q_h)]
    fig = plt.figure(figsize=(WIDTH, sum(heights) + 0.45 * len(panels) + 0.6), layout="constrained")
    gridspec = fig.add_gridspec(2 * len(panels), 1, height_ratios=heights)
    colours = member_colours(stats)
    axes = []
    for index, (variant, term) in enumerate(panels):
        strip, qax = fig.add_subplot(gridspec[2 * index]), fig.add_subplot(gridspec[2 * index + 1])
        axes += [strip, qax]
        panel = segments[(segments["variant"] == variant) & (segments["term"] == term)]
        title = (f"{where} / {variant}" + ("" if variant == "oracle" else f" / k={term}")
                 + f" (seed {int(panel['seed'].min())})")
        _timeline_strip(strip, panel, term, episodes, conditioned, title, colours)
        if variant == "oracle":
            strip.tick_params(axis="x", labelbottom=True)
            qax.set_visible(False)
            continue
        qs = q_values[(q_values["variant"] == variant) & (q_values["term"] == term)
                      & (q_values["episode"] == episodes[0])]
        for member, group in qs.groupby("member", sort=True):
            qax.plot(group["step"], group["q"], color=colours.get(str(member), "grey"), lw=0.9, label=str(member))
        qax.set(xlim=strip.get_xlim(), xlabel="env step of the episode", ylabel=f"Q (ep {episodes[0]})")
    figure_legend(fig, np.array(axes), title="member")
    caption = _timeline_caption(where, conditioned, any(v == "oracle" for v, _ in panels))
    fid = timeline_id(env, scenario)
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, f"Who acts when: {where}", caption, pdf, png)
