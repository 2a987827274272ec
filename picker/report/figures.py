"""The report's figures, drawn from the statistics tables (curves and bands as given, nothing re-estimated).

Each figure is written twice: ``figures/<id>.pdf`` (vector, for LaTeX) and ``figures/<id>.png``
(embedded in the HTML and shown by ``snakemake --report``). Files are written atomically.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from picker.io import atomic_path  # noqa: E402
from picker.report.data import StatsBundle, confidence  # noqa: E402
from picker.report.formatting import METRIC_NAMES, selection_phase  # noqa: E402

PNG_DPI = 130
WIDTH = 9.0  # inches: full text width in the HTML at 130 dpi, shrunk to \linewidth in LaTeX


@dataclass
class Figure:
    """A written figure: ``id`` names ``figures/<id>.{pdf,png}``; the caption says what it is computed over."""

    id: str
    title: str
    caption: str
    pdf: Path
    png: Path


def _style() -> None:
    sns.set_theme(context="paper", style="whitegrid", palette="colorblind", font_scale=1.15)
    plt.rcParams.update({"pdf.fonttype": 42, "svg.hashsalt": "picker", "axes.titleweight": "bold"})


def _save(fig: plt.Figure, out_dir: Path, fid: str) -> tuple[Path, Path]:
    paths = []
    for ext in ("pdf", "png"):
        path = out_dir / f"{fid}.{ext}"
        with atomic_path(path) as tmp:
            # Fixed metadata: the same tables give byte-identical PDFs (no creation date).
            meta = {"CreationDate": None} if ext == "pdf" else {"Software": None}
            fig.savefig(tmp, format=ext, dpi=PNG_DPI, bbox_inches="tight", metadata=meta)
        paths.append(path)
    plt.close(fig)
    return paths[0], paths[1]


def _band(ax: plt.Axes, frame: pd.DataFrame, x: str, y: str, lo: str, hi: str, label: str, color: Any) -> None:
    frame = frame.sort_values(x)
    # Few points (a tiny budget, an imported single evaluation): mark them, a line alone may not show.
    ax.plot(frame[x], frame[y], color=color, label=label, lw=1.8, marker="o" if len(frame) <= 5 else None, ms=4)
    ax.fill_between(frame[x], frame[lo], frame[hi], color=color, alpha=0.2, lw=0)


def _grid(n: int, max_cols: int = 3, height: float = 3.0, sharey: bool = False) -> tuple[plt.Figure, np.ndarray]:
    """``n`` panels in rows of ``max_cols``; ``sharey`` where every panel shows the same quantity on the same
    scale (like with like), so that a reader compares heights across panels directly."""
    cols = min(n, max_cols)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH, height * rows), squeeze=False, sharey=sharey,
                             layout="constrained")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes


def _runs_label(label: str, group: pd.DataFrame) -> str:
    """A curve's legend label, saying "1 run" when the curve is a single seed (no band across seeds to draw)."""
    column = next((c for c in ("n_seeds", "n_runs") if c in group), None)
    n = pd.to_numeric(group[column], errors="coerce").max() if column else np.nan
    return f"{label} (1 run)" if n == 1 else label


def _share_y(axes: list[plt.Axes]) -> None:
    """One y range over ``axes`` (panels of one scenario: the same returns), the union of their own."""
    if len(axes) < 2:
        return
    low = min(ax.get_ylim()[0] for ax in axes)
    high = max(ax.get_ylim()[1] for ax in axes)
    for ax in axes:
        ax.set_ylim(low, high)


def _figure_legend(fig: plt.Figure, axes: np.ndarray, title: str | None = None) -> None:
    """One legend below all panels (collected from every panel, duplicates dropped), so none hides data."""
    seen: dict[str, Any] = {}
    for ax in np.ravel(axes):
        handles, labels = ax.get_legend_handles_labels()
        for handle, label in zip(handles, labels):
            seen.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    if seen:
        fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncol=min(6, len(seen)),
                   fontsize=8, title=title, frameon=False)


def _wrap(text: str, ax: plt.Axes, fontsize: float) -> str:
    """``text`` wrapped to the width of ``ax`` at ``fontsize`` points (about 0.6 em a character), so a panel's
    title never runs into its neighbour's, whatever the claim, scenario or method is called."""
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72
    chars = max(12, int(width_pt / (0.6 * fontsize)))
    return "\n".join(textwrap.fill(line, chars) for line in text.split("\n"))


def _ci(meta: dict[str, Any]) -> int:
    return int(round(100 * confidence(meta)))


def _paper_rows(stats: StatsBundle, role: str, quantity: str) -> pd.DataFrame:
    """paper.csv's rows of one quantity for the paper's scenario ``role`` (differ, similar), values as numbers."""
    paper = stats.tables.get("paper")
    if paper is None or paper.empty:  # a bundle without the paper's numbers (a test's, or an older stats stage's)
        return pd.DataFrame(columns=["figure", "scenario", "term", "member", "quantity", "value"])
    rows = paper[(paper["scenario"] == role) & (paper["quantity"] == quantity)].copy()
    rows["value"] = pd.to_numeric(rows["value"], errors="coerce")
    return rows


def _paper_best(stats: StatsBundle, role: str) -> float:
    """The paper's best member reward in scenario ``role`` (its Fig. 4 or Fig. 6 sub-policy rewards); NaN if none."""
    rewards = _paper_rows(stats, role, "subpolicy_reward")
    return float(rewards["value"].max()) if not rewards.empty else float("nan")


def _role_of(scenario: str, roles: dict[str, str]) -> str | None:
    """The paper's name (differ, similar) of a configured scenario, or None if it plays no role of the paper's."""
    return next((role for role, name in roles.items() if name == scenario), None)


def _terms_text(terms: list[int]) -> str:
    return ", ".join(str(t) for t in terms)


def fig2_subpolicy_curves(stats: StatsBundle, out: Path) -> Figure | None:
    curves = stats["curves"]
    curves = curves[curves["kind"].isin(["subpolicy", "external"])]
    if curves.empty:
        return None
    algos = list(dict.fromkeys(curves["algo"]))
    fig, axes = _grid(len(algos), sharey=True)  # every panel: returns on the same env
    palette = dict(zip(dict.fromkeys(curves["arch"]), sns.color_palette("colorblind")))
    for ax, algo in zip(axes.flat, algos):
        for arch, group in curves[curves["algo"] == algo].groupby("arch", sort=False):
            _band(ax, group, "step", "mean_ma", "ci_low_ma", "ci_high_ma", _runs_label(arch, group), palette[arch])
        ax.set(title=algo.upper(), xlabel="environment steps", ylabel="return")
        ax.legend(title="network", fontsize=8)
    w = stats.metadata.get("moving_average", "?")
    n = int(curves["n_seeds"].max())
    caption = (f"Deterministic evaluation return, mean over {n} seed(s), moving average over {w} evaluation points; "
               f"{_t_band_words(stats, curves['n_seeds'])}.")
    pdf, png = _save(fig, out, "fig2_subpolicy_curves")
    return Figure("fig2_subpolicy_curves", "Fig. 2: sub-policy learning curves", caption, pdf, png)


#: the paper's code's published result files (data/paper-results/README.md): whole curves ``{role}_k{term}.csv``
PAPER_RESULTS = Path(__file__).resolve().parents[2] / "data" / "paper-results"


def paper_curves(role: str, paper_dir: Path | None = None) -> dict[int, list[Any]]:
    """The paper's published reward curves of scenario ``role`` (differ, similar): term -> its curve points (one
    run each, as published: ``index`` = training episode, ``mean`` over 5 greedy episodes). {} if none."""
    from picker.stats.ingest import read_picker_curve_csv

    folder = PAPER_RESULTS if paper_dir is None else Path(paper_dir)
    found: dict[int, list[Any]] = {}
    for path in sorted(folder.glob(f"{role}_k*.csv")) if folder.is_dir() else []:
        term = path.stem[len(role) + 2:]
        if term.isdigit():
            found[int(term)] = read_picker_curve_csv(path, steps_per_index=1)  # step = the index as published
    return dict(sorted(found.items()))


def _seeds_words(ns: list[int]) -> str:
    """'3 seeds' or '2-5 seeds' over the band's seed counts ``ns`` (each > 1)."""
    low, high = min(ns), max(ns)
    return f"{low} seeds" if low == high else f"{low}-{high} seeds"


def _several(column: pd.Series) -> list[int]:
    """The seed counts above 1 in ``column`` (n_seeds), sorted: the groups a band or whisker is drawn over."""
    return sorted({int(n) for n in pd.to_numeric(column, errors="coerce").dropna() if n > 1})


def _t_band_words(stats: StatsBundle, column: pd.Series) -> str:
    """What a curve figure's band is (the curves table's interval across seeds), or that there is none."""
    ns = _several(column)
    if not ns:
        return "every curve is one run (1 run: no band)"
    return (f"band: the {_ci(stats.metadata)}% Student-t interval of the mean over {_seeds_words(ns)} at each "
            f"evaluation point, its bounds under the same moving average (the paper's normal-theory band: it assumes normal "
            f"seeds and under-covers when a minority collapse, tests/stats/test_coverage.py, so it decides no claim); "
            f"curves marked '(1 run)' have no band")


def fig3_picker_curves(stats: StatsBundle, out: Path, roles: dict[str, str] | None = None,
                       paper_dir: Path | None = None) -> Figure | None:
    """Fig. 3: the picker's greedy return over training, each scenario on the scale of its best member (this run's
    return / its best member's), and under each scenario's panels the paper's whole published curves on the paper's
    own scale (its reward / its best sub-policy reward), one run per term; raw returns where no best member is known
    (and then no paper panel: the two would not be on comparable scales)."""
    curves = stats["curves"]
    curves = curves[curves["kind"] == "picker"]
    if curves.empty:
        return None
    roles = roles or {}
    panels = list(curves.groupby(["scenario", "variant"], sort=False).groups)
    scenarios = list(dict.fromkeys(s for s, _ in panels))
    f6 = stats["figure6"]
    published: dict[str, tuple[str, float, dict[int, list[Any]]]] = {}  # scenario -> (role, paper's best, curves)
    for scenario in scenarios:
        ref = f6[f6["scenario"] == scenario]
        best = float(ref["threshold_max"].iloc[0]) if not ref.empty else float("nan")
        role = _role_of(scenario, roles)
        paper_best = _paper_best(stats, role) if role else float("nan")
        drawn = paper_curves(role, paper_dir) if role and np.isfinite(best) and best > 0 and np.isfinite(paper_best) else {}
        if drawn:
            published[scenario] = (role, paper_best, drawn)
    fig, axes = _grid(len(panels) + len(published), max_cols=2, height=3.4)
    ours_terms = {int(t) for t in curves["term"].dropna().unique()}
    terms = sorted(ours_terms | {t for _, _, drawn in published.values() for t in drawn})
    palette = dict(zip(terms, sns.color_palette("viridis", len(terms))))
    notes: dict[str, str] = {}
    normalised_any = False
    for ax, (scenario, variant) in zip(axes.flat, panels):
        group = curves[(curves["scenario"] == scenario) & (curves["variant"] == variant)]
        ref = f6[f6["scenario"] == scenario]
        best = float(ref["threshold_max"].iloc[0]) if not ref.empty else float("nan")
        scale = best if np.isfinite(best) and best > 0 else 1.0
        normalised_any |= scale != 1.0
        for term, g in group.groupby("term", sort=True):
            g = g.assign(**{c: g[c] / scale for c in ("mean_ma", "ci_low_ma", "ci_high_ma")})
            _band(ax, g, "step", "mean_ma", "ci_low_ma", "ci_high_ma", _runs_label(f"k={int(term)}", g),
                  palette[int(term)])
        if not ref.empty:
            for col, style, name in [("threshold_min", ":", "min"), ("threshold_avg", "--", "avg"),
                                     ("threshold_max", "-.", "max")]:
                ax.axhline(float(ref[col].iloc[0]) / scale, color="0.3", ls=style, lw=1, label=f"{name} member")
        role = _role_of(scenario, roles)
        paper_best = _paper_best(stats, role) if role else float("nan")
        finals = _paper_rows(stats, role, "final_reward") if role else pd.DataFrame()
        if scale != 1.0 and np.isfinite(paper_best) and not finals.empty:
            x_end, span = float(group["step"].max()), float(group["step"].max() - group["step"].min()) or 1.0
            ours = {int(t) for t in group["term"].dropna()}
            finals = finals[finals["term"].astype(float).isin(ours)]  # the paper's terms this run also has
            shown = []
            for i, (_, r) in enumerate(finals.sort_values("term").iterrows()):
                term = int(r["term"])  # side by side at the right end, so that no diamond hides another
                x = x_end + (i - (len(finals) - 1) / 2) * 0.025 * span
                ax.plot([x], [r["value"] / paper_best], marker="D", ms=6, ls="none", mfc="white", mew=1.6,
                        color=palette.get(term, "black"),
                        label="published by the paper: final reward (colour: k)" if not shown else None)
                shown.append(term)
            in_curves = set(published.get(scenario, ("", 0.0, {}))[2])
            missing = [t for t in sorted(ours) if t not in set(shown) | in_curves]
            if missing:
                notes[scenario] = f"the paper has no k = {_terms_text(missing)} on {scenario}"
        else:
            notes[scenario] = f"the paper has no such configuration for {scenario}"
        ax.set(title=f"{scenario} / {variant}", xlabel="picker training env steps",
               ylabel="return / best member" if scale != 1.0 else "return")
        ax.xaxis.set_major_formatter(matplotlib.ticker.EngFormatter(sep=""))  # 200k, not 200000: ticks stay apart
    paper_axes: dict[str, plt.Axes] = {}
    for ax, (scenario, (role, paper_best, drawn)) in zip(list(axes.flat)[len(panels):], published.items()):
        paper_axes[scenario] = ax
        for term, points in drawn.items():  # the whole curve as published: every point, unsmoothed
            ax.plot([p.step for p in points], [p.mean / paper_best for p in points], color=palette[term], lw=1.4,
                    label=f"k={term}: the paper's only" if term not in ours_terms else None)
        rewards = _paper_rows(stats, role, "subpolicy_reward")["value"]
        for level, style in ((rewards.min(), ":"), (rewards.mean(), "--"), (rewards.max(), "-.")):
            ax.axhline(float(level) / paper_best, color="0.3", ls=style, lw=1)
        ax.set(title=f"{scenario}: published by the paper (1 run)", xlabel="the paper's training episode",
               ylabel="reward / the paper's best member")
        missing = [t for t in sorted({int(t) for t in curves[curves["scenario"] == scenario]["term"].dropna()})
                   if t not in drawn]
        if missing:
            notes[scenario] = f"the paper has no k = {_terms_text(missing)} on {scenario}"
    for scenario in scenarios:  # a scenario's variants and the paper's panel of it: one normalised scale
        _share_y([ax for ax, (s, _) in zip(axes.flat, panels) if s == scenario]
                 + ([paper_axes[scenario]] if scenario in paper_axes else []))
    _figure_legend(fig, axes)
    scale_words = ("each source normalised by its own best member (this run: the best member's final return in "
                   "this run; the paper: its best sub-policy reward), since the budgets differ; "
                   if normalised_any else "")
    band_words = _t_band_words(stats, curves["n_seeds"])
    paper_words = (f" Under them, the paper's whole published curves ({', '.join(published)}; data/paper-results/, "
                   f"one run per k: no band), each point the mean of its 5 greedy episodes as published, unsmoothed, "
                   f"against the paper's training episode; grey lines there are the paper's member rewards."
                   if published else "")
    caption = (f"Greedy evaluation return of the picker for each picking term k (this run: lines), {scale_words}"
               f"mean over seeds, moving average {stats.metadata.get('moving_average', '?')}; {band_words}; grey "
               f"lines are the min / avg / max final return of the scenario's member sub-policies. Open diamonds: the "
               f"paper's final reward (one run, at the end of its own, longer training), drawn at this run's last "
               f"step.{paper_words}"
               + (" " + "; ".join(dict.fromkeys(notes.values())).capitalize() + "." if notes else ""))
    pdf, png = _save(fig, out, "fig3_picker_curves")
    return Figure("fig3_picker_curves", "Fig. 3: picker reward over training, beside the paper's", caption, pdf, png)


def member_colours(stats: StatsBundle) -> dict[str, Any]:
    """One colour per member name for every figure of the report: the colorblind palette in sorted name order
    over every member of the run (selection tables), so a member has the same colour in Fig. 4, Fig. 5 and the
    selection-over-time figure whatever order each table lists members in (cycling past 10 members)."""
    names = set()
    for table in ("selection_summary", "selections", "timeline"):
        frame = stats.tables.get(table)
        if frame is not None and not frame.empty:
            names |= {str(m) for m in frame["member"].dropna()}
    palette = sns.color_palette("colorblind")
    return {name: palette[i % len(palette)] for i, name in enumerate(sorted(names))}


def fig_selection(stats: StatsBundle, out: Path, scenario: str, figure: str) -> Figure | None:
    """Fig. 4/5: env-step share per member and picking term, with interval whiskers across seeds."""
    summary = stats["selection_summary"]
    phase = selection_phase(stats)
    summary = summary[(summary["scenario"] == scenario) & (summary["phase"] == phase)]
    if summary.empty:
        return None
    variants = list(dict.fromkeys(summary["variant"]))
    fig, axes = _grid(len(variants), max_cols=2, height=3.2)
    members = sorted(dict.fromkeys(summary["member"]))
    colours = member_colours(stats)
    terms = sorted(int(t) for t in summary["term"].dropna().unique())
    width = 0.8 / max(1, len(members))
    f6 = stats["figure6"]
    role = "differ" if figure == "4" else "similar"
    paper_shares = _paper_rows(stats, role, "share")
    if not paper_shares.empty:
        paper_shares = paper_shares[paper_shares["figure"].astype(str) == figure].dropna(subset=["term"])
        paper_shares = paper_shares.assign(term=paper_shares["term"].astype(int))
    paper_terms = sorted(set(paper_shares["term"])) if not paper_shares.empty else []
    for ax, variant in zip(axes.flat, variants):
        group = summary[summary["variant"] == variant]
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
            fr = f6[(f6["scenario"] == scenario) & (f6["variant"] == variant) & (f6["term"] == term)]
            if not fr.empty:
                ax.text(j, 1.02, f"R={float(fr['final_reward'].iloc[0]):.0f}", ha="center", fontsize=8)
        ax.set_xticks(np.arange(len(terms)), [f"k={t}" for t in terms])
        ax.set(ylim=(0, 1.12), ylabel=f"share of env steps ({phase})", title=f"{scenario} / {variant}")
        ax.yaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
    _figure_legend(fig, axes, title="member")
    missing = [t for t in terms if t not in paper_terms]
    if not paper_terms:
        paper_words = f" The paper gives no selection shares for this scenario (its Fig. {figure} has none)."
    else:
        paper_words = (f" Black marks: the paper's Fig. {figure} shares (one run, over its own training), at "
                       f"k = {_terms_text(paper_terms)}"
                       + (f"; the paper has no k = {_terms_text(missing)}." if missing else "."))
    counts = summary["n_seeds"] if "n_seeds" in summary else pd.Series(dtype=float)  # a bundle without the counts
    ns = _several(counts)
    betting = (f"whiskers: the {_ci(stats.metadata)}% betting confidence interval (Waudby-Smith & Ramdas) of the "
               f"mean share over ")
    whiskers = (betting + f"{_seeds_words(ns)}, valid at any n for shares in [0, 1]"
                if ns else betting + "seeds" if counts.empty else "every bar is one run (1 run)")
    caption = (f"Fraction of environment steps each member controlled during {phase}, mean over seeds ({whiskers}); "
               f"R is the final reward (last evaluation point)." + paper_words)
    fid = f"fig{figure}_selection_{scenario}"
    pdf, png = _save(fig, out, fid)
    return Figure(fid, f"Fig. {figure}: selection shares, {scenario}", caption, pdf, png)


def fig6_reward_vs_term(stats: StatsBundle, out: Path, roles: dict[str, str] | None = None) -> Figure | None:
    """Fig. 6: final reward against picking term, each source on the scale of its own best member (this run's
    final returns / its best member's, the paper's / the paper's best sub-policy reward), raw where no best is known."""
    f6 = stats["figure6"]
    if f6.empty:
        return None
    roles = roles or {}
    scenarios = list(dict.fromkeys(f6["scenario"]))
    fig, axes = _grid(len(scenarios), max_cols=2, height=3.4)
    notes = []
    for ax, scenario in zip(axes.flat, scenarios):
        group = f6[f6["scenario"] == scenario]
        best = float(group["threshold_max"].iloc[0])
        scale = best if np.isfinite(best) and best > 0 else 1.0
        for (variant, g), color in zip(group.groupby("variant", sort=False), sns.color_palette("colorblind")):
            g = g.sort_values("term")
            terms = g["term"].astype(float)
            if g["mean"].notna().any():
                ax.plot(terms, g["mean"] / scale, "o-", color=color, label=f"{variant}: mean")
                ax.fill_between(terms, g["seed_boot_low"] / scale, g["seed_boot_high"] / scale, color=color,
                                alpha=0.2, lw=0, label=f"{variant}: seed bootstrap CI")
                ax.errorbar(terms, g["mean"] / scale,
                            yerr=np.clip(np.vstack([g["mean"] - g["t_ci_low"], g["t_ci_high"] - g["mean"]]) / scale,
                                         0, None),
                            fmt="none", color=color, capsize=3, lw=1)
            else:  # a source with curves only (no final evaluation): its last curve point, as the paper plotted
                ax.plot(terms, g["final_reward"] / scale, "s-", color=color, label=f"{variant}: last curve point")
        ax.set_xticks(sorted({int(t) for t in group["term"].dropna()}))
        for col, style, name in [("threshold_min", ":", "min"), ("threshold_avg", "--", "avg"),
                                 ("threshold_max", "-.", "max")]:
            ax.axhline(float(group[col].iloc[0]) / scale, color="0.3", ls=style, lw=1, label=f"{name} member")
        role = _role_of(scenario, roles)
        finals = _paper_rows(stats, role, "final_reward") if role else pd.DataFrame()
        paper_best = _paper_best(stats, role) if role else float("nan")
        paper_scale = paper_best if scale != 1.0 and np.isfinite(paper_best) else (1.0 if scale == 1.0 else np.nan)
        if not finals.empty and np.isfinite(paper_scale):
            finals = finals.sort_values("term")
            ax.plot(finals["term"].astype(float), finals["value"] / paper_scale, "x", color="black", ms=7,
                    label="published by the paper (one run)")
            ax.set_xticks(sorted({int(t) for t in group["term"].dropna()} | {int(t) for t in finals["term"].dropna()}))
            missing = sorted({int(t) for t in group["term"].dropna()} - {int(t) for t in finals["term"].dropna()})
            if missing:
                notes.append(f"the paper has no k = {_terms_text(missing)} on {scenario}")
        else:
            notes.append(f"the paper has no such configuration for {scenario}")
        ax.set(title=scenario, xlabel="picking term k",
               ylabel="final return / best member" if scale != 1.0 else "final return")
    _figure_legend(fig, axes)
    ns = _several(f6["n_seeds"])
    band = (f"band: the {_ci(stats.metadata)}% percentile bootstrap interval of the mean over {_seeds_words(ns)}' "
            f"final means ({stats.metadata.get('bootstrap_reps', '?')} resamples of seeds)" if ns
            else "no band (1 run per term)")
    caption = (f"Mean return of the final evaluation over all seeds' episodes (squares: the last curve point, for "
               f"sources without a final evaluation), each source divided by its own best member's return (this "
               f"run's best member here, the paper's best sub-policy reward for the paper), whiskers a "
               f"{_ci(stats.metadata)}% t interval over those episodes, {band}; grey lines the min / avg / max member reward; crosses the paper's single-run "
               f"values (the mean of its last 5-episode evaluation point)."
               + (" " + "; ".join(notes).capitalize() + "." if notes else ""))
    pdf, png = _save(fig, out, "fig6_reward_vs_term")
    return Figure("fig6_reward_vs_term", "Fig. 6: final reward against picking term, beside the paper's", caption,
                  pdf, png)


def fig_aggregates(stats: StatsBundle, out: Path) -> Figure | None:
    agg = stats["aggregates"]
    if agg.empty:
        return None
    metrics = [m for m in METRIC_NAMES if m in set(agg["metric"])]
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
    caption = (f"rliable aggregate estimates (tick) with {_ci(stats.metadata)}% stratified bootstrap intervals (bar) "
               f"over runs, by label; colour is the scenario. Optimality gap: lower is better.")
    pdf, png = _save(fig, out, "aggregates")
    return Figure("aggregates", "Aggregate intervals (IQM, median, mean, optimality gap)", caption, pdf, png)


def fig_improvement(stats: StatsBundle, out: Path) -> Figure | None:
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
    caption = (f"Probability of improvement of each picker over its baseline, with {_ci(stats.metadata)}% bootstrap "
               f"intervals over runs; 0.5 means no difference.")
    pdf, png = _save(fig, out, "improvement")
    return Figure("improvement", "Probability of improvement", caption, pdf, png)


def fig_profiles(stats: StatsBundle, out: Path) -> Figure | None:
    prof = stats["profiles"]
    if prof.empty:
        return None
    scenarios = list(dict.fromkeys(prof["scenario"]))
    fig, axes = _grid(len(scenarios), max_cols=2, height=3.2)
    for ax, scenario in zip(axes.flat, scenarios):
        group = prof[prof["scenario"] == scenario]
        for (label, g), color in zip(group.groupby("label", sort=False), sns.color_palette("husl", group["label"].nunique())):
            _band(ax, g, "tau", "fraction", "ci_low", "ci_high", label, color)
        ax.set(title=scenario, xlabel="normalised score τ", ylabel="fraction of runs > τ", ylim=(0, 1.02))
    _figure_legend(fig, axes)
    caption = (f"Performance profiles: fraction of runs scoring above τ, with {_ci(stats.metadata)}% bootstrap bands "
               f"over runs (rliable).")
    pdf, png = _save(fig, out, "profiles")
    return Figure("profiles", "Performance profiles", caption, pdf, png)


def fig_efficiency(stats: StatsBundle, out: Path) -> Figure | None:
    eff = stats["efficiency"]
    if eff.empty:
        return None
    panels = list(eff.groupby(["scenario", "variant"], sort=False).groups)
    fig, axes = _grid(len(panels), max_cols=2, height=3.2, sharey=True)  # normalised scores: one scale
    terms = sorted(int(t) for t in eff["term"].dropna().unique())
    palette = dict(zip(terms, sns.color_palette("viridis", len(terms))))
    for ax, (scenario, variant) in zip(axes.flat, panels):
        group = eff[(eff["scenario"] == scenario) & (eff["variant"] == variant)]
        for term, g in group.groupby("term", sort=True):
            _band(ax, g, "step", "iqm", "ci_low", "ci_high", _runs_label(f"k={int(term)}", g), palette[int(term)])
        ax.set(title=f"{scenario} / {variant}", xlabel="picker training env steps", ylabel="IQM normalised score")
    _figure_legend(fig, axes)
    caption = (f"Sample efficiency: IQM of normalised evaluation scores over runs at each training step, with "
               f"{_ci(stats.metadata)}% bootstrap bands over runs.")
    pdf, png = _save(fig, out, "efficiency")
    return Figure("efficiency", "Sample-efficiency curves", caption, pdf, png)


def fig_selection_time(stats: StatsBundle, out: Path) -> Figure | None:
    sel = stats["selections"]
    sel = sel[sel["phase"] == "train"] if not sel.empty else sel
    if sel.empty:
        return None
    panels = list(sel.groupby(["scenario", "variant", "term"], sort=True).groups)
    fig, axes = _grid(len(panels), max_cols=3, height=2.6)
    palette = member_colours(stats)
    for ax, (scenario, variant, term) in zip(axes.flat, panels):
        group = sel[(sel["scenario"] == scenario) & (sel["variant"] == variant) & (sel["term"] == term)]
        for (member, seed), g in group.groupby(["member", "seed"], sort=False):
            first = seed == group["seed"].iloc[0]
            ax.plot(g["step"], g["share"], color=palette[str(member)], lw=1.2, alpha=0.8, label=member if first else None)
        ax.set(title=f"{scenario}/{variant}/k={int(term)}", xlabel="env steps", ylabel="share", ylim=(0, 1))
    _figure_legend(fig, axes, title="member")
    caption = ("Selection shares over training time: cumulative share of environment steps per member, "
               "one line per seed (no averaging).")
    pdf, png = _save(fig, out, "selection_time")
    return Figure("selection_time", "Selection shares over training", caption, pdf, png)


def fig_timeline(stats: StatsBundle, out: Path, scenario: str) -> Figure | None:
    """Who acts when: for each variant and term of ``scenario``, one strip per traced final episode of the first
    picker seed, coloured by the acting member (the report's member colours), with ticks where decisions begin and,
    on a switching env, the condition above; under it, every member's Q-value at each decision of the first
    episode."""
    segments = stats["timeline"]
    segments = segments[segments["scenario"] == scenario] if not segments.empty else segments
    if segments.empty:
        return None
    q_values = stats["timeline_q"]
    q_values = q_values[q_values["scenario"] == scenario] if not q_values.empty else q_values
    # the oracle (switching envs: the member of the current condition at every step) last, with no Q-values
    panels = sorted({(str(v), int(t)) for v, t in zip(segments["variant"], segments["term"])},
                    key=lambda vt: (vt[0] == "oracle", vt[0], vt[1]))
    episodes = sorted(int(e) for e in segments["episode"].unique())
    conditioned = bool((segments["condition"] >= 0).any())
    rows = len(episodes) * (2 if conditioned else 1)
    strip_h, q_h = 0.28 * rows + 0.35, 1.25
    heights = [h for variant, _ in panels for h in (strip_h, 0.01 if variant == "oracle" else q_h)]
    fig = plt.figure(figsize=(WIDTH, sum(heights) + 0.45 * len(panels) + 0.6), layout="constrained")
    grid = fig.add_gridspec(2 * len(panels), 1, height_ratios=heights)
    colours = member_colours(stats)
    greys = sns.color_palette("Greys", 6)
    axes = []
    for index, (variant, term) in enumerate(panels):
        strip, qax = fig.add_subplot(grid[2 * index]), fig.add_subplot(grid[2 * index + 1])
        axes += [strip, qax]
        panel = segments[(segments["variant"] == variant) & (segments["term"] == term)]
        seed = int(panel["seed"].min())
        labels = []
        for row, episode in enumerate(episodes):
            ep = panel[panel["episode"] == episode]
            y = (len(episodes) - 1 - row) * (2 if conditioned else 1)  # its condition, if any, on the row above
            for member, group in ep.groupby("member", sort=True):
                strip.broken_barh(list(zip(group["start"], group["end"] - group["start"])), (y - 0.4, 0.8),
                                  facecolors=colours.get(str(member), "grey"), edgecolors="none", lw=0,
                                  label=str(member))
            if term > 1:  # where each decision began (every step at k = 1: the colour changes say it all)
                starts = np.arange(0, int(ep["end"].max()) if len(ep) else 0, term)
                strip.vlines(starts, y - 0.4, y - 0.25, colors="black", lw=0.3)
            labels.append((y, f"ep {episode}"))
            if conditioned:
                for _, seg in ep.iterrows():
                    strip.broken_barh([(seg["start"], seg["end"] - seg["start"])], (y + 0.6, 0.8),
                                      facecolors=greys[1 + int(seg["condition"]) % 5] if seg["condition"] >= 0 else "white",
                                      edgecolors="none", lw=0)
                labels.append((y + 1, f"ep {episode} condition"))
        strip.set_yticks([y for y, _ in labels], [text for _, text in labels], fontsize=7)
        strip.set(xlim=(0, float(panel["end"].max())), ylim=(-0.6, rows - 0.4),
                  title=f"{scenario} / {variant}" + ("" if variant == "oracle" else f" / k={term}") + f" (seed {seed})")
        strip.tick_params(axis="x", labelbottom=False)
        strip.grid(False)
        if variant == "oracle":
            strip.tick_params(axis="x", labelbottom=True)
            qax.set_visible(False)
            continue
        qs = q_values[(q_values["variant"] == variant) & (q_values["term"] == term) & (q_values["episode"] == episodes[0])]
        for member, group in qs.groupby("member", sort=True):
            qax.plot(group["step"], group["q"], color=colours.get(str(member), "grey"), lw=0.9, label=str(member))
        qax.set(xlim=strip.get_xlim(), xlabel="env step of the episode", ylabel=f"Q (ep {episodes[0]})")
    _figure_legend(fig, np.array(axes), title="member")
    caption = (f"Who acts when on {scenario}: each strip is one traced final-evaluation episode of the first picker "
               "seed (the first evaluation.trace_episodes episodes), coloured by the member acting at each env step; "
               "ticks mark where decisions begin (k > 1)"
               + ("; above each episode, the condition it ran under (one grey shade per condition)" if conditioned else "")
               + ("; the oracle's strip (the member of the current condition at every step) last, on the same episodes"
                  if any(v == "oracle" for v, _ in panels) else "")
               + ". Below, each member's Q-value at every decision of the first traced episode. One seed, no "
               "averaging: a picture of what a run did, not a statistic.")
    fid = f"timeline_{scenario}"
    pdf, png = _save(fig, out, fid)
    return Figure(fid, f"Who acts when: {scenario}", caption, pdf, png)


#: verdict colours, shared with the HTML report's --ok / --bad / --warn (render passes them to the template)
VERDICT_COLOURS = {"supported": "#1e7b3a", "not supported": "#b3261e", "inconclusive": "#a86400"}
#: the columns that name one panel of the claim sequence: a claim (or its typical-run question) on one quantity
SEQUENCE_PANEL = ("claim_id", "env", "scenario", "variant", "role", "quantity")


def _sequence_title(key: tuple[str, ...], several_envs: bool) -> str:
    """"C3 differ/paper greedy share" (the env in front only when the table has several)."""
    claim_id, env, scenario, variant, _, quantity = key
    where = f"{scenario}/{variant}" if variant else scenario
    quantity = quantity.removesuffix(", typical run")  # every panel is the typical run's (the y label says so)
    return f"{claim_id} {env + ' ' if several_envs else ''}{where} {quantity}"


def _bound_lines(panel: pd.DataFrame) -> list[float]:
    """The bound values a panel's rows are judged against: bound_low for above, bound_high for below, both for within."""
    values: list[float] = []
    for _, r in panel.iterrows():
        if r["bound_kind"] in ("above", "within"):
            values.append(float(r["bound_low"]))
        if r["bound_kind"] in ("below", "within"):
            values.append(float(r["bound_high"]))
    return sorted({v for v in values if np.isfinite(v)})


def _sequence_panel(ax: plt.Axes, panel: pd.DataFrame) -> None:
    """One claim against n: each n's measurement with its interval, coloured by that n's verdict, and the bound.

    Points whose interval is missing (no valid spread at that n) are drawn without a bar, so no n disappears."""
    panel = panel.sort_values("n_seeds")
    for verdict, colour in VERDICT_COLOURS.items():
        rows = panel[(panel["verdict"] == verdict) & np.isfinite(panel["measurement"].astype(float))]
        if rows.empty:
            continue
        x, y = rows["n_seeds"].astype(float), rows["measurement"].astype(float)
        lo, hi = rows["ci_low"].astype(float), rows["ci_high"].astype(float)
        barred = np.isfinite(lo) & np.isfinite(hi)
        if barred.any():
            err = np.clip(np.vstack([y[barred] - lo[barred], hi[barred] - y[barred]]), 0, None)
            ax.errorbar(x[barred], y[barred], yerr=err, fmt="o", color=colour, ms=4, capsize=2, lw=1.2,
                        label=verdict)
        if (~barred).any():
            ax.plot(x[~barred], y[~barred], "o", color=colour, ms=4, mfc="white", label=verdict)
    for i, value in enumerate(_bound_lines(panel)):
        ax.axhline(value, color="0.3", ls="--", lw=1, label="bound" if i == 0 else None)
    # seed counts are integers: one tick per n (a single n would otherwise get fractional ticks)
    ns = sorted(int(n) for n in panel["n_seeds"].dropna().unique())
    if ns:
        ax.set_xlim(ns[0] - 0.5, ns[-1] + 0.5)
        ax.set_xticks(ns if len(ns) <= 12 else ns[:: -(-len(ns) // 12)])


def fig_claim_sequence(stats: StatsBundle, out: Path) -> Figure | None:
    """How each across-runs verdict was reached: the claim recomputed on the first n picker seeds, against n.

    Drawn from claim_sequence.csv only: every point is a row's measurement and interval as the stats stage wrote
    them. One panel per claim's typical-run question (role typical: the fraction of runs beyond the bound, which
    every headline verdict rests on), all on the same [0, 1] scale; None if the table is empty."""
    seq = stats["claim_sequence"]
    if seq.empty:
        return None
    seq = seq[seq["role"] == "typical"]  # the rows verdicts rest on: what most runs do
    # the headline quantity of a selection claim is its greedy share; the training share's rows stay in the tables
    if seq["quantity"].str.startswith("greedy share").any():
        seq = seq[~seq["quantity"].str.startswith("training share")]
    # a panel without a measurement at any n has nothing to show (claim_sequence.csv keeps such rows: no data)
    panels = [(key, panel) for key, panel in seq.groupby(list(SEQUENCE_PANEL), sort=False)
              if np.isfinite(panel["measurement"].astype(float)).any()]
    if not panels:
        return None
    several_envs = seq["env"].nunique() > 1
    # three columns at most: a panel's title (claim, scenario, method) needs about a third of the width
    fig, axes = _grid(len(panels), max_cols=3, height=2.4)
    for index, (ax, (key, panel)) in enumerate(zip(axes.flat, panels)):
        _sequence_panel(ax, panel)
        methods = " / ".join(dict.fromkeys(m for m in panel["method"] if m)) or "no interval"
        ax.set_title(_wrap(f"{_sequence_title(key, several_envs)}\n{methods}", ax, 8), fontsize=8)
        ax.set_xlabel("first n picker seeds", fontsize=8)
        if index % axes.shape[1] == 0:  # one shared [0, 1] scale: its label on the first panel of each row
            ax.set_ylabel("fraction of runs beyond", fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=7)
    _figure_legend(fig, axes, title="verdict at that n")
    caption = ("Each claim's question, what most runs do, recomputed on the first n picker seeds (taken in order, "
               "never chosen), against n: the fraction of runs beyond the claim's bound with the sign test's interval, "
               "coloured by the verdict at that n, the dashed line at one half (most runs). The interval's lower end "
               "lies above one half exactly when the sign test at that n says supported, its upper end below exactly "
               "when it says not supported. In a sequential audit each point is the group-sequential test at that "
               "look, whose boundary holds over every look at once; claims.csv's verdict is the one at the look "
               "that closed the claim.")
    pdf, png = _save(fig, out, "claim_sequence")
    return Figure("claim_sequence", "The claims across runs on the first n picker seeds", caption, pdf, png)


def build_figures(stats: StatsBundle, out_dir: str | Path, scenarios: dict[str, str]) -> dict[str, Figure]:
    """Draw every figure the tables allow into ``out_dir``; return them by id in report order."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _style()
    figures: list[Figure | None] = [fig_claim_sequence(stats, out), fig2_subpolicy_curves(stats, out),
                                    fig3_picker_curves(stats, out, scenarios)]
    if scenarios.get("differ"):
        figures.append(fig_selection(stats, out, scenarios["differ"], "4"))
    if scenarios.get("similar"):
        figures.append(fig_selection(stats, out, scenarios["similar"], "5"))
    figures += [fig6_reward_vs_term(stats, out, scenarios), fig_aggregates(stats, out), fig_improvement(stats, out),
                fig_profiles(stats, out), fig_efficiency(stats, out), fig_selection_time(stats, out)]
    traced = stats["timeline"]["scenario"] if not stats["timeline"].empty else []
    figures += [fig_timeline(stats, out, str(name)) for name in dict.fromkeys(traced)]
    return {f.id: f for f in figures if f is not None}
