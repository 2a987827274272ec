"""The report's figures read: no text of a figure overlaps another, whatever the claim names.

Each figure is drawn from the fixture as the report draws it; every text matplotlib actually draws (titles,
labels, tick labels, legend entries, annotations) is recorded with its window extent at draw time, and no two
visible texts' boxes may intersect.
"""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import matplotlib.text
import pandas as pd
import pytest

from picker.report import figures, plotting
from picker.report.data import load_stats
from report_fixtures import write_fixture

#: intersections smaller than this many pixels in either direction are a touch, not an overlap
TOUCH_PX = 1.0


def drawn_texts(fig) -> list[tuple[str, tuple[float, float, float, float]]]:
    """Every non-empty text the figure draws, with its window extent (x0, y0, x1, y1) in pixels."""
    seen: list[tuple[str, tuple[float, float, float, float]]] = []
    original = matplotlib.text.Text.draw

    def draw(self, renderer):  # noqa: ANN001
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            box = self.get_window_extent(renderer)
            seen.append((self.get_text(), (box.x0, box.y0, box.x1, box.y1)))

    matplotlib.text.Text.draw = draw
    try:
        fig.canvas.draw()
    finally:
        matplotlib.text.Text.draw = original
    return seen


def overlapping(texts: list[tuple[str, tuple[float, float, float, float]]]) -> list[tuple[str, str]]:
    """The pairs of texts whose boxes intersect by more than :data:`TOUCH_PX` both ways."""
    pairs = []
    for (a, (ax0, ay0, ax1, ay1)), (b, (bx0, by0, bx1, by1)) in combinations(texts, 2):
        if min(ax1, bx1) - max(ax0, bx0) > TOUCH_PX and min(ay1, by1) - max(ay0, by0) > TOUCH_PX:
            pairs.append((a, b))
    return pairs


def draw_all(stats, out: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, list[tuple[str, str]]]:
    """Build every figure of the report; return, per figure id, its overlapping text pairs."""
    found: dict[str, list[tuple[str, str]]] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = overlapping(drawn_texts(fig))
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    figures.build_figures(stats, out, {"differ": "differ", "similar": "similar"})
    return found


@pytest.fixture(scope="module")
def stats(tmp_path_factory: pytest.TempPathFactory):
    root = tmp_path_factory.mktemp("figures")
    fx = write_fixture(root, terms=(1, 3, 6), variants=("paper", "smdp"), headlines=8)
    return load_stats(fx["stats_dir"])


def test_no_text_overlaps_another_in_any_figure(stats, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    found = draw_all(stats, tmp_path, monkeypatch)
    assert len(found) >= 12
    bad = {fid: pairs[:4] for fid, pairs in found.items() if pairs}
    assert not bad, f"texts overlap: {bad}"


def test_long_claim_names_do_not_overlap(stats, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The claim-sequence figure with 11 typical-run panels (the default run's count) under long scenario,
    variant and method names, as a config may name them."""
    seq = stats.tables["claim_sequence"]
    typical = seq[seq["role"] == "typical"]
    panels = [typical.assign(claim_id=f"C{1 + i % 8}", scenario=f"{('similar', 'differ')[i % 2]}-switching-{i}",
                             variant="paper-observe-current",
                             method="sign test (exact, group-sequential over looks)")
              for i in range(11)]
    monkeypatch.setitem(stats.tables, "claim_sequence", pd.concat(panels, ignore_index=True))
    found = draw_all(stats, tmp_path, monkeypatch)
    assert not found["claim_sequence"], found["claim_sequence"][:4]


def legends(stats, out: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, list[str]]:
    """Per figure id, the texts of its figure legend (the report collects each figure's legend below its panels)."""
    found: dict[str, list[str]] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
        found[fid] += [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    figures.build_figures(stats, out, {"differ": "differ", "similar": "similar"})
    return found


def test_curves_of_one_run_say_so(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fx = write_fixture(tmp_path, terms=(1, 6), seeds=(0,))
    found = legends(load_stats(fx["stats_dir"]), tmp_path / "figures", monkeypatch)
    assert {"k=1 (1 run)", "k=6 (1 run)"} <= set(found["fig3_picker_curves"])
    assert {"mlp (1 run)", "leaky (1 run)"} <= set(found["fig2_subpolicy_curves"])
    several = legends(stats_of(tmp_path / "two", seeds=(0, 1)), tmp_path / "figures2", monkeypatch)
    assert "k=1" in several["fig3_picker_curves"] and not any("1 run" in t for t in several["fig3_picker_curves"])


def stats_of(root: Path, **kwargs):
    return load_stats(write_fixture(root, **kwargs)["stats_dir"])


def test_panels_of_a_scenario_share_their_scale(stats, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ylims: dict[str, list[tuple[str, tuple[float, float]]]] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        ylims[fid] = [(ax.get_title(), ax.get_ylim()) for ax in fig.axes if ax.get_visible()]
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    figures.build_figures(stats, tmp_path, {"differ": "differ", "similar": "similar"})
    for scenario in ("similar", "differ"):  # Fig. 3: the paper and smdp variants of a scenario on one scale
        assert len({lim for title, lim in ylims["fig3_picker_curves"] if title.startswith(scenario)}) == 1
    assert len({lim for _, lim in ylims["fig2_subpolicy_curves"]}) == 1
    assert len({lim for _, lim in ylims["claim_sequence"]}) == 1


def test_overlap_check_can_fail() -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    ax.text(0.5, 0.5, "one long label", transform=ax.transAxes)
    ax.text(0.52, 0.52, "another long label", transform=ax.transAxes)
    assert ("one long label", "another long label") in overlapping(drawn_texts(fig))
    plt.close(fig)


def test_mirrors_show_the_papers_results_and_say_where_it_has_none(stats, tmp_path: Path,
                                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """Figs. 3-6 draw the paper's published numbers (paper.csv) beside this run's, each normalised by its own best
    member, labelled as the paper's; the captions name the configurations the paper does not have."""
    found = legends(stats, tmp_path / "legends", monkeypatch)
    assert "published by the paper: final reward (colour: k)" in found["fig3_picker_curves"]
    assert "published by the paper (Fig. 4)" in found["fig4_selection_differ"]
    assert "published by the paper (Fig. 5)" in found["fig5_selection_similar"]
    assert "published by the paper (one run)" in found["fig6_reward_vs_term"]
    figs = figures.build_figures(stats, tmp_path / "captions", {"differ": "differ", "similar": "similar"})
    assert "normalised by its own best member" in figs["fig3_picker_curves"].caption
    assert "the paper has no k = 3 on differ" in figs["fig3_picker_curves"].caption.lower()
    assert "the paper has no k = 3." in figs["fig4_selection_differ"].caption  # Fig. 4 gives k = 1 and 6
    assert "the paper has no k = 3, 6." in figs["fig5_selection_similar"].caption  # Fig. 5 gives k = 1 only
    assert "the paper has no k = 3 on differ" in figs["fig6_reward_vs_term"].caption.lower()
    # a run whose scenario plays no role of the paper's: the figures say the paper has no such configuration
    alone = figures.build_figures(stats, tmp_path / "alone", {})
    assert "the paper has no such configuration for differ" in alone["fig3_picker_curves"].caption.lower()


def test_fig3_draws_the_papers_whole_curves_under_ours_and_names_its_band(tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Under this run's panels, one panel per scenario of the paper's: every point of every published curve of it
    (data/paper-results/, read as the claims audit reads them), on the paper's own best-member scale, titled as the
    paper's single run; the caption names the band's method and the seeds it is over, or says there is none."""
    drawn: dict[str, dict] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        drawn[fid] = {ax.get_title(): [line.get_xydata() for line in ax.get_lines() if len(line.get_xydata()) > 2]
                      for ax in fig.axes if ax.get_visible()}
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    roles = {"differ": "differ", "similar": "similar"}
    several = figures.build_figures(stats_of(tmp_path / "two", seeds=(0, 1)), tmp_path / "f2", roles)
    panels = drawn["fig3_picker_curves"]
    paper = {title: lines for title, lines in panels.items() if "published by the paper (1 run)" in title}
    assert set(paper) == {"differ: published by the paper (1 run)", "similar: published by the paper (1 run)"}
    for role, title in (("differ", "differ: published by the paper (1 run)"),
                        ("similar", "similar: published by the paper (1 run)")):
        published = figures.paper_curves(role)
        assert len(paper[title]) == len(published) >= 2  # one line per published term, and nothing else curved
        best = 2024.0 if role == "differ" else 996.0  # the paper's best sub-policy reward in that scenario
        for (term, points), line in zip(published.items(), paper[title]):
            assert len(line) == len(points) and line[-1][1] == pytest.approx(points[-1].mean / best)
    assert len(paper["differ: published by the paper (1 run)"][0]) == 100  # the whole curve: index 2..200
    caption = several["fig3_picker_curves"].caption
    assert "band: the 95% Student-t interval of the mean over 2 seeds at each evaluation point" in caption
    assert "one run per k: no band" in caption
    one = figures.build_figures(stats_of(tmp_path / "one", seeds=(0,)), tmp_path / "f1", roles)
    assert "every curve is one run (1 run: no band)" in one["fig3_picker_curves"].caption
    assert "Student-t" not in one["fig3_picker_curves"].caption
    alone = figures.build_figures(stats_of(tmp_path / "alone", seeds=(0,)), tmp_path / "f0", {})
    assert not any("published by the paper" in t for t in drawn["fig3_picker_curves"])  # no role: no paper panel
    assert "the paper has no such configuration for differ" in alone["fig3_picker_curves"].caption.lower()


def test_fig3_step_ticks_stay_apart_at_long_training(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The paper's own runs train to 200,000 env steps (config/paper-results.yaml): six-digit step ticks drawn in
    full ran into each other; the axis writes them short (200k)."""
    stats = stats_of(tmp_path / "long", seeds=(0,))
    curves = stats.tables["curves"]
    monkeypatch.setitem(stats.tables, "curves", curves.assign(step=curves["step"] * 200_000 / curves["step"].max()))
    found: dict[str, list] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = overlapping(drawn_texts(fig))
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    figures.fig3_picker_curves(stats, tmp_path / "figures", {"differ": "differ", "similar": "similar"})
    assert found["fig3_picker_curves"] == []
