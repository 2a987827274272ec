"""How each verdict was reached, drawn: every claim's typical-run question recomputed on the first n picker seeds,
against n, from claim_sequence.csv as the stats stage wrote it; and the verdict colours the HTML shares.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from picker.report import plotting
from picker.report.data import StatsBundle
from picker.report.plotting import Figure, figure_legend, panel_grid


#: verdict colours, shared with the HTML report's --ok / --bad / --warn (render passes them to the template)
VERDICT_COLOURS = {"supported": "#1e7b3a", "not supported": "#b3261e", "inconclusive": "#a86400"}
#: the columns that name one panel of the claim sequence: a claim (or its typical-run question) on one quantity
SEQUENCE_PANEL = ("claim_id", "env", "scenario", "variant", "role", "quantity")


def _wrap(text: str, ax: plt.Axes, fontsize: float) -> str:
    """``text`` wrapped to the width of ``ax`` at ``fontsize`` points (about 0.6 em a character), so a panel's
    title never runs into its neighbour's, whatever the claim, scenario or method is called."""
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72
    chars = max(12, int(width_pt / (0.6 * fontsize)))
    return "\n".join(textwrap.fill(line, chars) for line in text.split("\n"))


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


#: what the claim-sequence figure shows, and how its intervals relate to the verdicts
SEQUENCE_CAPTION = ("Each claim's question, what most runs do, recomputed on the first n picker seeds (taken in order, "
                    "never chosen), against n: the fraction of runs beyond the claim's bound with the sign test's "
                    "interval, coloured by the verdict at that n, the dashed line at one half (most runs). The "
                    "interval's lower end lies above one half exactly when the sign test at that n says supported, its "
                    "upper end below exactly when it says not supported. In a sequential audit each point is the "
                    "group-sequential test at that look, whose boundary holds over every look at once; claims.csv's "
                    "verdict is the one at the look that closed the claim.")


def _typical_rows(seq: pd.DataFrame) -> pd.DataFrame:
    """The rows every headline verdict rests on (role typical: what most runs do), for a selection claim only its
    greedy share (the training share's rows stay in the tables)."""
    seq = seq[seq["role"] == "typical"]
    if seq["quantity"].str.startswith("greedy share").any():
        seq = seq[~seq["quantity"].str.startswith("training share")]
    return seq


def fig_claim_sequence(stats: StatsBundle, out: Path) -> Figure | None:
    """How each across-runs verdict was reached: the claim recomputed on the first n picker seeds, against n.

    Drawn from claim_sequence.csv only: every point is a row's measurement and interval as the stats stage wrote
    them. One panel per claim's typical-run question (role typical: the fraction of runs beyond the bound, which
    every headline verdict rests on), all on the same [0, 1] scale; None if the table is empty."""
    seq = stats["claim_sequence"]
    if seq.empty:
        return None
    seq = _typical_rows(seq)
    # a panel without a measurement at any n has nothing to show (claim_sequence.csv keeps such rows: no data)
    panels = [(key, panel) for key, panel in seq.groupby(list(SEQUENCE_PANEL), sort=False)
              if np.isfinite(panel["measurement"].astype(float)).any()]
    if not panels:
        return None
    several_envs = seq["env"].nunique() > 1
    # three columns at most: a panel's title (claim, scenario, method) needs about a third of the width
    fig, axes = panel_grid(len(panels), max_cols=3, height=2.4)
    for index, (ax, (key, panel)) in enumerate(zip(axes.flat, panels)):
        _sequence_panel(ax, panel)
        methods = " / ".join(dict.fromkeys(m for m in panel["method"] if m)) or "no interval"
        ax.set_title(_wrap(f"{_sequence_title(key, several_envs)}\n{methods}", ax, 8), fontsize=8)
        ax.set_xlabel("first n picker seeds", fontsize=8)
        if index % axes.shape[1] == 0:  # one shared [0, 1] scale: its label on the first panel of each row
            ax.set_ylabel("fraction of runs beyond", fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=7)
    figure_legend(fig, axes, title="verdict at that n")
    pdf, png = plotting.save_figure(fig, out, "claim_sequence")
    return Figure("claim_sequence", "The claims across runs on the first n picker seeds", SEQUENCE_CAPTION, pdf, png)
