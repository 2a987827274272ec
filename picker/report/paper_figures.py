"""The mirrors of the paper's figures but Fig. 3 (:mod:`picker.report.picker_curves`): Fig. 2 (the sub-policies'
learning curves), Figs. 4 and 5 (selection shares per picking term) and Fig. 6 (final reward against picking term),
beside the paper's own numbers (paper.csv) where it gives them; and the reading of those numbers.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.ticker import EngFormatter, PercentFormatter

from picker.report import plotting
from picker.report.data import StatsBundle, confidence_percent, family_scenarios
from picker.report.paper_tables import selection_phase
from picker.report.plotting import (Figure, draw_band, figure_legend, member_colours, panel_grid, runs_label,
                                    seeds_words, several_seeds, share_y, t_band_words, this_run)

#: the grey lines of this run's member sub-policies: (figure6.csv column, line style, name)
MEMBER_LINES = (("threshold_min", ":", "min"), ("threshold_avg", "--", "avg"), ("threshold_max", "-.", "max"))


def paper_rows(stats: StatsBundle, role: str, quantity: str) -> pd.DataFrame:
    """paper.csv's rows of one quantity for the paper's scenario ``role`` (differ, similar), values as numbers."""
    paper = stats.tables.get("paper")
    if paper is None or paper.empty:  # a bundle without the paper's numbers (a test's, or an older stats stage's)
        return pd.DataFrame(columns=["figure", "scenario", "term", "member", "quantity", "value"])
    rows = paper[(paper["scenario"] == role) & (paper["quantity"] == quantity)].copy()
    rows["value"] = pd.to_numeric(rows["value"], errors="coerce")
    return rows


def paper_best(stats: StatsBundle, role: str) -> float:
    """The paper's best member reward in scenario ``role`` (its Fig. 4 or Fig. 6 sub-policy rewards); NaN if none."""
    rewards = paper_rows(stats, role, "subpolicy_reward")
    return float(rewards["value"].max()) if not rewards.empty else float("nan")


def role_of(scenario: str, roles: dict[str, str], stats: StatsBundle | None = None) -> str | None:
    """The paper's name (differ, similar) of a configured scenario, or None if it plays no role of the paper's. With
    ``stats``, a member set (``scenarios.per_seed``) plays its family's role, whichever set ``roles`` names."""
    same = set(family_scenarios(stats, scenario)) if stats is not None else {scenario}
    return next((role for role, name in roles.items() if name in same), None)


def terms_text(terms: list[int]) -> str:
    """"1, 3, 6": picking terms as the captions list them."""
    return ", ".join(str(t) for t in terms)


#: the paper's code's published result files (data/paper-results/README.md): whole curves ``{role}_k{term}.csv``
PAPER_RESULTS = Path(__file__).resolve().parents[2] / "data" / "paper-results"


def paper_curves(role: str, paper_dir: Path | None = None) -> dict[int, list[Any]]:
    """The paper's published reward curves of scenario ``role`` (differ, similar): term -> its curve points (one
    run each, as published: ``index`` = training episode, ``mean`` over its greedy evaluation episodes, as
    data/paper-results/README.md describes them). {} if none."""
    from picker.stats.ingest import read_picker_curve_csv

    folder = PAPER_RESULTS if paper_dir is None else Path(paper_dir)
    found: dict[int, list[Any]] = {}
    for path in sorted(folder.glob(f"{role}_k*.csv")) if folder.is_dir() else []:
        term = path.stem[len(role) + 2:]
        if term.isdigit():
            found[int(term)] = read_picker_curve_csv(path, steps_per_index=1)  # step = the index as published
    return dict(sorted(found.items()))


#: a sub-policy run's curve is smoothed only with at least this many times the moving-average window's points: over
#: fewer, a trailing average drags each point toward the earlier ones (4 checkpoints under a window of 5: the last is
#: drawn at the mean of all four), and the scenarios choose from the evaluations themselves
SMOOTH_FROM_WINDOWS = 3

#: Fig. 2's mark of the checkpoints a scenario chose, by the scenario's rule; a further scenario takes the first free
#: marker of SCENARIO_MARKERS; MARKER_WORDS: how the caption names each
RULE_MARKERS = {"differ": "*", "similar": "D", "fixed": "P"}
SCENARIO_MARKERS = ("*", "D", "P", "X", "^", "v", "s", "p")
MARKER_WORDS = {"*": "star", "D": "diamond", "P": "plus", "X": "cross", "^": "triangle", "v": "inverted triangle",
                "s": "square", "p": "pentagon"}


def random_actions_level(stats: StatsBundle, env: str) -> tuple[float, int] | None:
    """The task's random-actions level: the mean final return of ``env``'s random-actions baseline runs (runs.csv,
    as the stats stage's normalisation takes it) and their number; None without such runs."""
    runs = stats["runs"]
    finals = pd.to_numeric(runs[(runs["kind"] == "random_actions") & (runs["env"] == env)]["final_mean"],
                           errors="coerce").dropna()
    return (float(finals.mean()), len(finals)) if not finals.empty else None


def scenario_markers(stats: StatsBundle) -> dict[str, str]:
    """Scenario name -> its marker in Fig. 2 (:data:`RULE_MARKERS`), over the scenario records of every env; a
    scenario named as its rule first, so that ``differ`` keeps the star beside a second differ-ruled scenario."""
    rules = {name: str(record.get("rule", "")) for (_, name), record in stats.scenarios.items()}
    markers: dict[str, str] = {}
    for name in sorted(rules, key=lambda n: (n != rules[n], n)):
        taken = set(markers.values())
        preferred = RULE_MARKERS.get(rules[name])
        free = [m for m in SCENARIO_MARKERS if m not in taken] or list(SCENARIO_MARKERS)
        markers[name] = preferred if preferred and preferred not in taken else free[0]
    return markers


def _checkpoint_curves(ax: plt.Axes, group: pd.DataFrame, palette: dict[str, Any], window: int) -> bool:
    """One panel's networks: every checkpoint's evaluation return (mean over seeds, with its band), marker and line,
    and the moving average as a bold line over a run with at least :data:`SMOOTH_FROM_WINDOWS` windows of points.
    Whether any was smoothed."""
    smoothed = False
    for arch, g in group.groupby("arch", sort=False):
        draw_band(ax, g, "step", "mean", "ci_low", "ci_high", runs_label(arch, g), palette[arch], points=True)
        if window > 0 and g["step"].nunique() >= SMOOTH_FROM_WINDOWS * window:
            g = g.sort_values("step")
            ax.plot(g["step"], g["mean_ma"], color=palette[arch], lw=3, alpha=0.75,
                    label=f"{arch}: moving average of {window}")
            smoothed = True
    return smoothed


def _chosen_checkpoints(ax: plt.Axes, stats: StatsBundle, env: str, algo: str, markers: dict[str, str],
                        palette: dict[str, Any]) -> None:
    """The checkpoints of ``algo`` the scenarios of ``env`` chose (their records: each member's step and evaluation
    mean), in the scenario's marker filled with the member's network colour; a white one in the legend."""
    for (record_env, name), record in stats.scenarios.items():
        members = [m for m in record["members"] if str(m.get("algo", "")) == algo
                   and pd.notna(pd.to_numeric(m.get("step"), errors="coerce"))
                   and pd.notna(pd.to_numeric(m.get("mean"), errors="coerce"))] if record_env == env else []
        size = 15 if markers[name] == "*" else 9
        for member in members:
            ax.plot([float(member["step"])], [float(member["mean"])], ls="none", marker=markers[name], ms=size,
                    mfc=palette.get(str(member.get("arch", "")), "white"), mec="black", mew=1.0, zorder=5)
        if members:  # the legend's: the shape alone, whatever network it marks
            ax.plot([], [], ls="none", marker=markers[name], ms=size, mfc="white", mec="black", mew=1.0,
                    label=f"{name}: chosen checkpoint")


def _fig2_caption(stats: StatsBundle, curves: pd.DataFrame, window: int, smoothed: bool,
                  randoms: dict[str, tuple[float, int]], markers: dict[str, str]) -> str:
    """What Fig. 2's points, lines, band, random-actions line (and the envs without one) and scenario marks are."""
    n = int(curves["n_seeds"].max())
    at_least = SMOOTH_FROM_WINDOWS * window
    smoothing = (f"bold lines: the moving average over {window} evaluation points, drawn only for runs of at least "
                 f"{at_least} points" if smoothed else
                 f"not smoothed (a moving average is drawn only for runs of at least {at_least} points, "
                 f"{SMOOTH_FROM_WINDOWS} x the window of {window}, and every run here has fewer)" if window > 0
                 else "not smoothed")
    runs = sorted({count for _, count in randoms.values()})
    random_words = (f" Dotted line: random actions, the mean final return of the task's random-actions baseline runs "
                    f"({'/'.join(str(c) for c in runs)} run{'s' if runs != [1] else ''})." if randoms
                    else " No random-actions runs were read, so no random-actions level is drawn.")
    without = [env for env in dict.fromkeys(curves["env"]) if env not in randoms]
    if randoms and without:
        random_words += f" {', '.join(without)}: no random-actions runs, no line."
    marks = "; ".join(f"{MARKER_WORDS[m]}: {name}" for name, m in markers.items())
    marker_words = (f" Large markers: the checkpoint each scenario chose ({marks}), at that member's own evaluation "
                    f"mean (one seed's, from the scenario record), filled in its network's colour." if markers
                    else " No scenario records were found beside the statistics, so no chosen checkpoint is marked.")
    return (f"Deterministic evaluation return of every checkpoint (markers: the evaluations the scenarios choose "
            f"from), mean over {n} seed(s); {smoothing}; {t_band_words(stats, curves['n_seeds'], smoothed=False)}."
            + random_words + marker_words)


def fig2_subpolicy_curves(stats: StatsBundle, out: Path) -> Figure | None:
    """Fig. 2: each algorithm's sub-policy evaluations per checkpoint, one line per network, a panel per (env,
    algorithm), every panel of an env on one return scale, with the env's random-actions level and the checkpoints
    its scenarios chose."""
    curves = stats["curves"]
    curves = curves[curves["kind"].isin(["subpolicy", "external"])]
    if curves.empty:
        return None
    envs = list(dict.fromkeys(curves["env"]))
    panels = [(env, algo) for env in envs for algo in dict.fromkeys(curves[curves["env"] == env]["algo"])]
    fig, axes = panel_grid(len(panels))
    palette = dict(zip(dict.fromkeys(curves["arch"]), sns.color_palette("colorblind")))
    window = int(stats.metadata.get("moving_average") or 0)
    markers = scenario_markers(stats)
    randoms = {env: level for env in envs if (level := random_actions_level(stats, env)) is not None}
    smoothed = False
    for ax, (env, algo) in zip(axes.flat, panels):
        smoothed |= _checkpoint_curves(ax, curves[(curves["env"] == env) & (curves["algo"] == algo)], palette, window)
        if env in randoms:
            ax.axhline(randoms[env][0], color="0.3", ls=":", lw=1.4, label="random actions")
        _chosen_checkpoints(ax, stats, env, algo, markers, palette)
        ax.set(title=algo.upper() if len(envs) == 1 else f"{env}: {algo.upper()}", xlabel="environment steps",
               ylabel="return")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))  # 80k, not 80000: ticks stay apart
    for env in envs:  # an env's panels: returns on the same task, one scale
        share_y([ax for ax, (e, _) in zip(axes.flat, panels) if e == env])
    figure_legend(fig, axes)
    caption = _fig2_caption(stats, curves, window, smoothed, randoms, markers)
    pdf, png = plotting.save_figure(fig, out, "fig2_subpolicy_curves")
    return Figure("fig2_subpolicy_curves", "Fig. 2: sub-policy learning curves", caption, pdf, png)


def _paper_shares(stats: StatsBundle, figure: str) -> pd.DataFrame:
    """The paper's Fig. 4 or 5 selection shares (paper.csv), integer terms; empty where it gives none."""
    role = "differ" if figure == "4" else "similar"
    shares = paper_rows(stats, role, "share")
    if not shares.empty:
        shares = shares[shares["figure"].astype(str) == figure].dropna(subset=["term"])
        shares = shares.assign(term=shares["term"].astype(int))
    return shares


def _selection_panel(ax: plt.Axes, group: pd.DataFrame, members: list[str], terms: list[int], colours: dict[str, Any],
                     paper_shares: pd.DataFrame, finals: pd.DataFrame, figure: str) -> None:
    """One variant's bars: each member's mean share per term with its whiskers, the paper's share as a black mark on
    the bar, and the final reward R above each term."""
    width = 0.8 / max(1, len(members))
    for i, member in enumerate(members):
        m = group[group["member"] == member].set_index("term").reindex(terms)
        x = np.arange(len(terms)) + (i - (len(members) - 1) / 2) * width
        err = np.vstack([m["share_mean"] - m["share_ci_low"], m["share_ci_high"] - m["share_mean"]])
        ax.bar(x, m["share_mean"], width, yerr=np.clip(err, 0, None), capsize=2, label=member,
               color=colours[str(member)])
    for i, member in enumerate(members):  # the paper's share beside ours: a black bar-top mark on our bar
        x = np.arange(len(terms)) + (i - (len(members) - 1) / 2) * width
        mine = paper_shares[paper_shares["member"] == str(member)].set_index("term")["value"]
        at = [j for j, t in enumerate(terms) if t in mine.index]
        if at:
            ax.plot(x[at], [mine[terms[j]] for j in at], ls="none", marker="_", ms=14, mew=2.2, color="black",
                    label=f"published by the paper (Fig. {figure})")
    for j, term in enumerate(terms):
        fr = finals[finals["term"] == term]
        if not fr.empty:
            ax.text(j, 1.02, f"R={float(fr['final_reward'].iloc[0]):.0f}", ha="center", fontsize=8)


def _selection_caption(stats: StatsBundle, summary: pd.DataFrame, phase: str, figure: str, terms: list[int],
                       paper_terms: list[int]) -> str:
    """What the bars, the whiskers and the paper's marks of Fig. 4 or 5 are, and which terms the paper lacks."""
    missing = [t for t in terms if t not in paper_terms]
    if not paper_terms:
        paper_words = f" The paper gives no selection shares for this scenario (its Fig. {figure} has none)."
    else:
        paper_words = (f" Black marks: the paper's Fig. {figure} shares (one run, over its own training), at "
                       f"k = {terms_text(paper_terms)}"
                       + (f"; the paper has no k = {terms_text(missing)}." if missing else "."))
    counts = summary["n_seeds"] if "n_seeds" in summary else pd.Series(dtype=float)  # a bundle without the counts
    ns = several_seeds(counts)
    betting = (f"whiskers: the {confidence_percent(stats.metadata)}% betting confidence interval (Waudby-Smith & "
               f"Ramdas) of the mean share over ")
    whiskers = (betting + f"{seeds_words(ns)}, valid at any n for shares in [0, 1]"
                if ns else betting + "seeds" if counts.empty else "every bar is one run (1 run)")
    return (f"Fraction of environment steps each member controlled during {phase}, mean over seeds ({whiskers}); "
            f"R is the final reward (last evaluation point)." + paper_words)


def fig_selection(stats: StatsBundle, out: Path, scenario: str, figure: str) -> Figure | None:
    """Fig. 4/5: env-step share per member and picking term, with interval whiskers across seeds."""
    summary = stats["selection_summary"]
    phase = selection_phase(stats)
    summary = summary[(summary["scenario"] == scenario) & (summary["phase"] == phase)]
    if summary.empty:
        return None
    # one panel per (task, variant): with several envs (tasks) each has its own members' shares and rewards
    envs = list(dict.fromkeys(summary["env"])) if "env" in summary else [None]
    panels = [(env, variant) for env in envs
              for variant in dict.fromkeys(summary[summary["env"] == env]["variant"] if env else summary["variant"])]
    fig, axes = panel_grid(len(panels), max_cols=2, height=3.2)
    members = sorted(dict.fromkeys(summary["member"]))
    colours = member_colours(stats)
    terms = sorted(int(t) for t in summary["term"].dropna().unique())
    f6 = stats["figure6"]
    paper_shares = _paper_shares(stats, figure)
    paper_terms = sorted(set(paper_shares["term"])) if not paper_shares.empty else []
    for ax, (env, variant) in zip(axes.flat, panels):
        mine = summary[(summary["variant"] == variant) & ((summary["env"] == env) if env else True)]
        finals = f6[(f6["scenario"] == scenario) & (f6["variant"] == variant)
                    & ((f6["env"] == env) if env and "env" in f6 else True)]
        _selection_panel(ax, mine, sorted(dict.fromkeys(mine["member"])), terms, colours,
                         paper_shares if env in (None, envs[0]) else paper_shares.iloc[0:0], finals, figure)
        ax.set_xticks(np.arange(len(terms)), [f"k={t}" for t in terms])
        where = scenario if len(envs) == 1 else f"{env}: {scenario}"
        ax.set(ylim=(0, 1.12), ylabel=f"share of env steps ({phase})", title=f"{where} / {this_run(variant)}")
        ax.yaxis.set_major_formatter(PercentFormatter(1.0))
    figure_legend(fig, axes, title="member")
    caption = _selection_caption(stats, summary, phase, figure, terms, paper_terms)
    fid = f"fig{figure}_selection_{scenario}"
    pdf, png = plotting.save_figure(fig, out, fid)
    return Figure(fid, f"Fig. {figure}: selection shares, {scenario}", caption, pdf, png)


def _fig6_variant(ax: plt.Axes, g: pd.DataFrame, variant: str, scale: float, color: Any) -> None:
    """One variant's final reward against term, / ``scale``: the mean with its seed-bootstrap band and t whiskers, or
    for a source with curves only (no final evaluation) its last curve point, as the paper plotted."""
    g = g.sort_values("term")
    terms = g["term"].astype(float)
    if g["mean"].notna().any():
        ax.plot(terms, g["mean"] / scale, "o-", color=color, label=f"{this_run(variant)}: mean")
        ax.fill_between(terms, g["seed_boot_low"] / scale, g["seed_boot_high"] / scale, color=color,
                        alpha=0.2, lw=0, label=f"{this_run(variant)}: seed bootstrap CI")
        ax.errorbar(terms, g["mean"] / scale,
                    yerr=np.clip(np.vstack([g["mean"] - g["t_ci_low"], g["t_ci_high"] - g["mean"]]) / scale,
                                 0, None),
                    fmt="none", color=color, capsize=3, lw=1)
    else:
        ax.plot(terms, g["final_reward"] / scale, "s-", color=color, label=f"{this_run(variant)}: last curve point")


def _fig6_paper(ax: plt.Axes, stats: StatsBundle, group: pd.DataFrame, role: str | None, scale: float) -> str | None:
    """The paper's single-run final rewards (crosses) on the scale of its own best sub-policy, when this panel is
    normalised and the paper has the scenario; the caption's note on the terms it lacks (None if it lacks none)."""
    finals = paper_rows(stats, role, "final_reward") if role else pd.DataFrame()
    best = paper_best(stats, role) if role else float("nan")
    paper_scale = best if scale != 1.0 and np.isfinite(best) else (1.0 if scale == 1.0 else np.nan)
    scenario = group["scenario"].iloc[0]
    if finals.empty or not np.isfinite(paper_scale):
        return f"the paper has no such configuration for {scenario}"
    finals = finals.sort_values("term")
    ax.plot(finals["term"].astype(float), finals["value"] / paper_scale, "x", color="black", ms=7,
            label="published by the paper (one run)")
    ax.set_xticks(sorted({int(t) for t in group["term"].dropna()} | {int(t) for t in finals["term"].dropna()}))
    missing = sorted({int(t) for t in group["term"].dropna()} - {int(t) for t in finals["term"].dropna()})
    return f"the paper has no k = {terms_text(missing)} on {scenario}" if missing else None


def _fig6_caption(stats: StatsBundle, f6: pd.DataFrame, notes: list[str]) -> str:
    """What Fig. 6's points, whiskers, band and crosses are, and the paper's missing configurations."""
    ci = confidence_percent(stats.metadata)
    ns = several_seeds(f6["n_seeds"])
    band = (f"band: the {ci}% percentile bootstrap interval of the mean over {seeds_words(ns)}' "
            f"final means ({stats.metadata.get('bootstrap_reps', '?')} resamples of seeds)" if ns
            else "no band (1 run per term)")
    return (f"Mean return of the final evaluation over all seeds' episodes (squares: the last curve point, for "
            f"sources without a final evaluation), each source divided by its own best member's return (this "
            f"run's best member here, the paper's best sub-policy reward for the paper), whiskers a "
            f"{ci}% t interval over those episodes, {band}; grey lines the min / avg / max member reward; crosses the "
            f"paper's single-run values (the mean of its last 5-episode evaluation point)."
            + (" " + "; ".join(notes).capitalize() + "." if notes else ""))


def fig6_reward_vs_term(stats: StatsBundle, out: Path, roles: dict[str, str] | None = None) -> Figure | None:
    """Fig. 6: final reward against picking term, each source on the scale of its own best member (this run's
    final returns / its best member's, the paper's / the paper's best sub-policy reward), raw where no best is known."""
    f6 = stats["figure6"]
    if f6.empty:
        return None
    roles = roles or {}
    scenarios = list(dict.fromkeys(f6["scenario"]))
    fig, axes = panel_grid(len(scenarios), max_cols=2, height=3.4)
    notes = []
    for ax, scenario in zip(axes.flat, scenarios):
        group = f6[f6["scenario"] == scenario]
        best = float(group["threshold_max"].iloc[0])
        scale = best if np.isfinite(best) and best > 0 else 1.0
        for (variant, g), color in zip(group.groupby("variant", sort=False), sns.color_palette("colorblind")):
            _fig6_variant(ax, g, variant, scale, color)
        ax.set_xticks(sorted({int(t) for t in group["term"].dropna()}))
        for col, style, name in MEMBER_LINES:
            ax.axhline(float(group[col].iloc[0]) / scale, color="0.3", ls=style, lw=1, label=f"{name} member")
        note = _fig6_paper(ax, stats, group, role_of(scenario, roles, stats), scale)
        if note is not None:
            notes.append(note)
        ax.set(title=scenario, xlabel="picking term k",
               ylabel="final return / best member" if scale != 1.0 else "final return")
    figure_legend(fig, axes)
    caption = _fig6_caption(stats, f6, notes)
    pdf, png = plotting.save_figure(fig, out, "fig6_reward_vs_term")
    return Figure("fig6_reward_vs_term", "Fig. 6: final reward against picking term, beside the paper's", caption,
                  pdf, png)
