"""What every figure of the report shares: the style, the page width, the member colours, the figure's record, the
helpers that draw a band or lay out panels, the words that say what a band is over, and the writing of the files.

Each figure is written twice: ``figures/<id>.pdf`` (vector, for LaTeX) and ``figures/<id>.png`` (embedded in the
HTML and shown by ``snakemake --report``). Files are written atomically, with fixed metadata.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only, no display; before pyplot picks a backend

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402

from picker.io import atomic_path  # noqa: E402
from picker.report.data import StatsBundle, confidence_percent  # noqa: E402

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


def set_style() -> None:
    """The look of every figure: seaborn's paper context, colour-blind palette, TrueType fonts in the PDFs."""
    sns.set_theme(context="paper", style="whitegrid", palette="colorblind", font_scale=1.15)
    plt.rcParams.update({"pdf.fonttype": 42, "svg.hashsalt": "picker", "axes.titleweight": "bold"})


def save_figure(fig: plt.Figure, out_dir: Path, fid: str) -> tuple[Path, Path]:
    """Write ``fig`` to ``out_dir/<fid>.pdf`` and ``.png`` atomically and close it; the two paths.

    Every figure module calls it as ``plotting.save_figure``, so that a test can wrap it in this one place."""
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


def draw_band(ax: plt.Axes, frame: pd.DataFrame, x: str, y: str, lo: str, hi: str, label: str, color: Any,
              points: bool = False) -> None:
    """A line of ``frame[y]`` against ``frame[x]`` and its band from ``frame[lo]`` to ``frame[hi]``, as given;
    ``points``: a marker on every point (each one an evaluation a reader may look up), else only on a few."""
    frame = frame.sort_values(x)
    # Few points (a tiny budget, an imported single evaluation): mark them, a line alone may not show.
    ax.plot(frame[x], frame[y], color=color, label=label, lw=1.8, marker="o" if points or len(frame) <= 5 else None,
            ms=4)
    ax.fill_between(frame[x], frame[lo], frame[hi], color=color, alpha=0.2, lw=0)


def panel_grid(n: int, max_cols: int = 3, height: float = 3.0, sharey: bool = False) -> tuple[plt.Figure, np.ndarray]:
    """``n`` panels in rows of ``max_cols``; ``sharey`` where every panel shows the same quantity on the same
    scale (like with like), so that a reader compares heights across panels directly."""
    cols = min(n, max_cols)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH, height * rows), squeeze=False, sharey=sharey,
                             layout="constrained")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes


def this_run(variant: str) -> str:
    """"this run (variant paper)": how a figure names this run's pickers of ``variant``, never by the variant's name
    alone, which (``paper`` in the default config) a reader would take for the paper's own published numbers."""
    return f"this run (variant {variant})"


def runs_label(label: str, group: pd.DataFrame) -> str:
    """A curve's legend label, saying "1 run" when the curve is a single seed (no band across seeds to draw)."""
    column = next((c for c in ("n_seeds", "n_runs") if c in group), None)
    n = pd.to_numeric(group[column], errors="coerce").max() if column else np.nan
    return f"{label} (1 run)" if n == 1 else label


def share_y(axes: list[plt.Axes]) -> None:
    """One y range over ``axes`` (panels of one scenario: the same returns), the union of their own."""
    if len(axes) < 2:
        return
    low = min(ax.get_ylim()[0] for ax in axes)
    high = max(ax.get_ylim()[1] for ax in axes)
    for ax in axes:
        ax.set_ylim(low, high)


def figure_legend(fig: plt.Figure, axes: np.ndarray, title: str | None = None) -> None:
    """One legend below all panels (collected from every panel, duplicates dropped), so none hides data."""
    seen: dict[str, Any] = {}
    for ax in np.ravel(axes):
        handles, labels = ax.get_legend_handles_labels()
        for handle, label in zip(handles, labels):
            seen.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    for ncol in range(min(6, len(seen)), 0, -1):  # as many columns as fit the figure's width (long labels: fewer)
        legend = fig.legend(list(seen.values()), list(seen), loc="outside lower center", ncol=ncol, fontsize=8,
                            title=title, frameon=False)
        if ncol == 1 or legend.get_window_extent(fig.canvas.get_renderer()).width <= fig.bbox.width:
            break
        legend.remove()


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


def seeds_words(ns: list[int]) -> str:
    """'3 seeds' or '2-5 seeds' over the band's seed counts ``ns`` (each > 1)."""
    low, high = min(ns), max(ns)
    return f"{low} seeds" if low == high else f"{low}-{high} seeds"


def several_seeds(column: pd.Series) -> list[int]:
    """The seed counts above 1 in ``column`` (n_seeds), sorted: the groups a band or whisker is drawn over."""
    return sorted({int(n) for n in pd.to_numeric(column, errors="coerce").dropna() if n > 1})


def t_band_words(stats: StatsBundle, column: pd.Series, smoothed: bool = True) -> str:
    """What a curve figure's band is (the curves table's interval across seeds), or that there is none;
    ``smoothed``: its bounds are under the curves' moving average (else each evaluation point's own)."""
    ns = several_seeds(column)
    if not ns:
        return "every curve is one run (1 run: no band)"
    return (f"band: the {confidence_percent(stats.metadata)}% Student-t interval of the mean over {seeds_words(ns)} at "
            f"each evaluation point{', its bounds under the same moving average' if smoothed else ''} (the paper's "
            f"normal-theory band: it assumes normal seeds and under-covers when a minority collapse, "
            f"tests/stats/test_coverage.py, so it decides no claim); curves marked '(1 run)' have no band")
