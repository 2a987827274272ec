"""Fig. 3 of the paper, mirrored: the picker's greedy return over training for each picking term, beside the paper's
final rewards and, under each scenario's panels, the paper's whole published curves (data/paper-results/).

Each source is drawn on the scale of its own best member (this run's return / its best member's final return; the
paper's reward / its best sub-policy reward), since the budgets differ; raw returns where no best member is known,
and then without the paper's numbers, which would not be on a comparable scale.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.ticker import EngFormatter

from picker.report import plotting
from picker.report.data import StatsBundle
from picker.report.paper_figures import MEMBER_LINES, paper_best, paper_curves, paper_rows, role_of, terms_text
from picker.report.plotting import (Figure, draw_band, figure_legend, panel_grid, runs_label, share_y, t_band_words,
                                    this_run)

#: scenario -> (its paper role, the paper's best sub-policy reward, the paper's published curves by term)
Published = dict[str, tuple[str, float, dict[int, list[Any]]]]


def _best_member(f6: pd.DataFrame, scenario: str) -> float:
    """The best member's final return on ``scenario`` (figure6.csv's threshold_max); NaN without one."""
    ref = f6[f6["scenario"] == scenario]
    return float(ref["threshold_max"].iloc[0]) if not ref.empty else float("nan")


def _published(stats: StatsBundle, scenarios: list[str], roles: dict[str, str], paper_dir: Path | None) -> Published:
    """The paper's published curves of each scenario that has a paper role, a positive best member here and a best
    sub-policy reward in the paper (so that both can be normalised)."""
    published: Published = {}
    for scenario in scenarios:
        best = _best_member(stats["figure6"], scenario)
        role = role_of(scenario, roles, stats)
        reference = paper_best(stats, role) if role else float("nan")
        comparable = role and np.isfinite(best) and best > 0 and np.isfinite(reference)
        drawn = paper_curves(role, paper_dir) if comparable else {}
        if drawn:
            published[scenario] = (role, reference, drawn)
    return published


def _draw_paper_finals(ax: plt.Axes, group: pd.DataFrame, finals: pd.DataFrame, reference: float,
                       palette: dict[int, Any]) -> list[int]:
    """The paper's final rewards / ``reference`` as open diamonds (colour: k) at this run's last step, side by side so
    that none hides another, for the terms this run also has; the terms drawn."""
    x_end, span = float(group["step"].max()), float(group["step"].max() - group["step"].min()) or 1.0
    ours = {int(t) for t in group["term"].dropna()}
    finals = finals[finals["term"].astype(float).isin(ours)]
    shown = []
    for i, (_, r) in enumerate(finals.sort_values("term").iterrows()):
        term = int(r["term"])
        x = x_end + (i - (len(finals) - 1) / 2) * 0.025 * span
        ax.plot([x], [r["value"] / reference], marker="D", ms=6, ls="none", mfc="white", mew=1.6,
                color=palette.get(term, "black"),
                label="published by the paper: final reward (colour: k)" if not shown else None)
        shown.append(term)
    return shown


def _run_panel(ax: plt.Axes, stats: StatsBundle, group: pd.DataFrame, scenario: str, variant: str,
               roles: dict[str, str], published: Published, palette: dict[int, Any]) -> tuple[bool, str | None]:
    """One (scenario, variant) of this run: a band per term, the member lines and the paper's final rewards, on the
    best member's scale. Whether it is normalised, and the caption's note on the paper's missing terms (or None)."""
    f6 = stats["figure6"]
    ref = f6[f6["scenario"] == scenario]
    best = _best_member(f6, scenario)
    scale = best if np.isfinite(best) and best > 0 else 1.0
    for term, g in group.groupby("term", sort=True):
        g = g.assign(**{c: g[c] / scale for c in ("mean_ma", "ci_low_ma", "ci_high_ma")})
        draw_band(ax, g, "step", "mean_ma", "ci_low_ma", "ci_high_ma", runs_label(f"k={int(term)}", g),
                  palette[int(term)])
    if not ref.empty:
        for col, style, name in MEMBER_LINES:
            ax.axhline(float(ref[col].iloc[0]) / scale, color="0.3", ls=style, lw=1, label=f"{name} member")
    role = role_of(scenario, roles, stats)
    reference = paper_best(stats, role) if role else float("nan")
    finals = paper_rows(stats, role, "final_reward") if role else pd.DataFrame()
    note = None
    if scale != 1.0 and np.isfinite(reference) and not finals.empty:
        shown = _draw_paper_finals(ax, group, finals, reference, palette)
        in_curves = set(published.get(scenario, ("", 0.0, {}))[2])
        missing = [t for t in sorted({int(t) for t in group["term"].dropna()}) if t not in set(shown) | in_curves]
        if missing:
            note = f"the paper has no k = {terms_text(missing)} on {scenario}"
    else:
        note = f"the paper has no such configuration for {scenario}"
    ax.set(title=f"{scenario} / {this_run(variant)}", xlabel="picker training env steps",
           ylabel="return / best member" if scale != 1.0 else "return")
    ax.xaxis.set_major_formatter(EngFormatter(sep=""))  # 200k, not 200000: ticks stay apart
    return scale != 1.0, note


def _published_panel(ax: plt.Axes, stats: StatsBundle, scenario: str, role: str, reference: float,
                     drawn: dict[int, list[Any]], ours_terms: set[int], palette: dict[int, Any]) -> None:
    """The paper's whole published curves of ``scenario`` (every point, unsmoothed) and its member rewards, all /
    its best sub-policy reward ``reference``."""
    for term, points in drawn.items():
        ax.plot([p.step for p in points], [p.mean / reference for p in points], color=palette[term], lw=1.4,
                label=f"k={term}: the paper's only" if term not in ours_terms else None)
    rewards = paper_rows(stats, role, "subpolicy_reward")["value"]
    for level, style in ((rewards.min(), ":"), (rewards.mean(), "--"), (rewards.max(), "-.")):
        ax.axhline(float(level) / reference, color="0.3", ls=style, lw=1)
    ax.set(title=f"{scenario}: published by the paper (1 run)", xlabel="the paper's training episode",
           ylabel="reward / the paper's best member")


def _caption(stats: StatsBundle, curves: pd.DataFrame, published: Published, normalised_any: bool,
             notes: dict[str, str]) -> str:
    """What Fig. 3's lines, bands, diamonds and paper panels are, and the terms the paper lacks."""
    scale_words = ("each source normalised by its own best member (this run: the best member's final return in "
                   "this run; the paper: its best sub-policy reward), since the budgets differ; "
                   if normalised_any else "")
    band_words = t_band_words(stats, curves["n_seeds"])
    paper_words = (f" Under them, the paper's whole published curves ({', '.join(published)}; data/paper-results/, "
                   f"one run per k: no band), each point the mean of its 5 greedy episodes as published, unsmoothed, "
                   f"against the paper's training episode; grey lines there are the paper's member rewards."
                   if published else "")
    return (f"Greedy evaluation return of the picker for each picking term k (this run: lines), {scale_words}"
            f"mean over seeds, moving average {stats.metadata.get('moving_average', '?')}; {band_words}; grey "
            f"lines are the min / avg / max final return of the scenario's member sub-policies. Open diamonds: the "
            f"paper's final reward (one run, at the end of its own, longer training), drawn at this run's last "
            f"step.{paper_words}"
            + (" " + "; ".join(dict.fromkeys(notes.values())).capitalize() + "." if notes else ""))


def fig3_picker_curves(stats: StatsBundle, out: Path, roles: dict[str, str] | None = None,
                       paper_dir: Path | None = None) -> Figure | None:
    """Fig. 3: a panel per (scenario, variant) of this run, then a panel of the paper's published curves per
    scenario that has them; each scenario's panels share one y scale. None without picker curves."""
    curves = stats["curves"]
    curves = curves[curves["kind"] == "picker"]
    if curves.empty:
        return None
    roles = roles or {}
    panels = list(curves.groupby(["scenario", "variant"], sort=False).groups)
    scenarios = list(dict.fromkeys(s for s, _ in panels))
    published = _published(stats, scenarios, roles, paper_dir)
    fig, axes = panel_grid(len(panels) + len(published), max_cols=2, height=3.4)
    ours_terms = {int(t) for t in curves["term"].dropna().unique()}
    terms = sorted(ours_terms | {t for _, _, drawn in published.values() for t in drawn})
    palette = dict(zip(terms, sns.color_palette("viridis", len(terms))))
    notes: dict[str, str] = {}  # scenario -> what the paper lacks of it (the last panel's word stands)
    normalised_any = False
    for ax, (scenario, variant) in zip(axes.flat, panels):
        group = curves[(curves["scenario"] == scenario) & (curves["variant"] == variant)]
        normalised, note = _run_panel(ax, stats, group, scenario, variant, roles, published, palette)
        normalised_any |= normalised
        if note is not None:
            notes[scenario] = note
    paper_axes: dict[str, plt.Axes] = {}
    for ax, (scenario, (role, reference, drawn)) in zip(list(axes.flat)[len(panels):], published.items()):
        paper_axes[scenario] = ax
        _published_panel(ax, stats, scenario, role, reference, drawn, ours_terms, palette)
        missing = [t for t in sorted({int(t) for t in curves[curves["scenario"] == scenario]["term"].dropna()})
                   if t not in drawn]
        if missing:
            notes[scenario] = f"the paper has no k = {terms_text(missing)} on {scenario}"
    for scenario in scenarios:  # a scenario's variants and the paper's panel of it: one normalised scale
        share_y([ax for ax, (s, _) in zip(axes.flat, panels) if s == scenario]
                + ([paper_axes[scenario]] if scenario in paper_axes else []))
    figure_legend(fig, axes)
    caption = _caption(stats, curves, published, normalised_any, notes)
    pdf, png = plotting.save_figure(fig, out, "fig3_picker_curves")
    return Figure("fig3_picker_curves", "Fig. 3: picker reward over training, beside the paper's", caption, pdf, png)
