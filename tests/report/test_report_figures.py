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


def draw_all(stats, out: Path, monkeypatch: pytest.MonkeyPatch, build=None) -> dict[str, list[tuple[str, str]]]:
    """Build every figure of the report (or the one ``build(stats, out)`` draws); return, per figure id, its
    overlapping text pairs."""
    found: dict[str, list[tuple[str, str]]] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = overlapping(drawn_texts(fig))
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    if build is not None:
        build(stats, out)
    else:
        figures.build_figures(stats, out, {"differ": "differ", "similar": "similar"})
    return found


@pytest.fixture(scope="module")
def stats(tmp_path_factory: pytest.TempPathFactory):
    root = tmp_path_factory.mktemp("figures")
    fx = write_fixture(root, terms=(1, 3, 6), variants=("paper", "smdp"), headlines=8)
    return load_stats(fx["stats_dir"])


def legend_texts(fig) -> list[str]:
    """The texts of a figure's legends: the figure legend (collected below the panels) and any panel's own."""
    return ([t.get_text() for legend in fig.legends for t in legend.get_texts()]
            + [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()])


@pytest.fixture(scope="module")
def built(stats, tmp_path_factory: pytest.TempPathFactory) -> dict:
    """Every figure of the report built once on the module's fixture, as the report builds it (roles differ and
    similar), for the tests that read it: per figure id its overlapping text pairs, legend texts, visible panels'
    (title, y limits) and the figure itself (its artists stay readable after it is closed); ``figures``: what
    build_figures returned. One build instead of one per test: each takes about a minute on a slow machine."""
    record: dict = {"overlaps": {}, "legends": {}, "ylims": {}, "figs": {}}
    save = plotting.save_figure

    def keep(fig, out_dir, fid):  # noqa: ANN001
        record["overlaps"][fid] = overlapping(drawn_texts(fig))
        record["legends"][fid] = legend_texts(fig)
        record["ylims"][fid] = [(ax.get_title(), ax.get_ylim()) for ax in fig.axes if ax.get_visible()]
        record["figs"][fid] = fig
        return save(fig, out_dir, fid)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(plotting, "save_figure", keep)
        record["figures"] = figures.build_figures(stats, tmp_path_factory.mktemp("built"),
                                                  {"differ": "differ", "similar": "similar"})
    return record


def test_no_text_overlaps_another_in_any_figure(built: dict) -> None:
    found = built["overlaps"]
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
    found = draw_all(stats, tmp_path, monkeypatch, figures.fig_claim_sequence)
    assert not found["claim_sequence"], found["claim_sequence"][:4]


def legends(stats, out: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, list[str]]:
    """Figs. 2 and 3: per figure id, the texts of its legends (the report collects each figure's legend below its panels)."""
    found: dict[str, list[str]] = {}
    save = plotting.save_figure

    def check(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = legend_texts(fig)
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", check)
    roles = {"differ": "differ", "similar": "similar"}
    figures.fig2_subpolicy_curves(stats, out)
    figures.fig3_picker_curves(stats, out, roles)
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


def test_panels_of_a_scenario_share_their_scale(built: dict) -> None:
    ylims = built["ylims"]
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


def test_mirrors_show_the_papers_results_and_say_where_it_has_none(stats, built: dict, tmp_path: Path) -> None:
    """Figs. 3-6 draw the paper's published numbers (paper.csv) beside this run's, each normalised by its own best
    member, labelled as the paper's; the captions name the configurations the paper does not have."""
    found = built["legends"]
    assert "published by the paper: final reward (colour: k)" in found["fig3_picker_curves"]
    assert "published by the paper (Fig. 4)" in found["fig4_selection_differ"]
    assert "published by the paper (Fig. 5)" in found["fig5_selection_similar"]
    assert "published by the paper (one run)" in found["fig6_reward_vs_term"]
    figs = built["figures"]
    assert "normalised by its own best member" in figs["fig3_picker_curves"].caption
    assert "the paper has no k = 3 on differ" in figs["fig3_picker_curves"].caption.lower()
    assert "the paper has no k = 3." in figs["fig4_selection_differ"].caption  # Fig. 4 gives k = 1 and 6
    assert "the paper has no k = 3, 6." in figs["fig5_selection_similar"].caption  # Fig. 5 gives k = 1 only
    assert "the paper has no k = 3 on differ" in figs["fig6_reward_vs_term"].caption.lower()
    # a run whose scenario plays no role of the paper's: the figures say the paper has no such configuration
    alone = figures.fig3_picker_curves(stats, tmp_path / "alone", {})
    assert "the paper has no such configuration for differ" in alone.caption.lower()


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
    several = figures.fig3_picker_curves(stats_of(tmp_path / "two", seeds=(0, 1)), tmp_path / "f2", roles)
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
    caption = several.caption
    assert "band: the 95% Student-t interval of the mean over 2 seeds at each evaluation point" in caption
    assert "one run per k: no band" in caption
    one = figures.fig3_picker_curves(stats_of(tmp_path / "one", seeds=(0,)), tmp_path / "f1", roles)
    assert "every curve is one run (1 run: no band)" in one.caption
    assert "Student-t" not in one.caption
    alone = figures.fig3_picker_curves(stats_of(tmp_path / "alone", seeds=(0,)), tmp_path / "f0", {})
    assert not any("published by the paper" in t for t in drawn["fig3_picker_curves"])  # no role: no paper panel
    assert "the paper has no such configuration for differ" in alone.caption.lower()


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


def drawn_figure(monkeypatch: pytest.MonkeyPatch) -> dict:
    """fid -> the matplotlib figure as it was handed to save_figure (its artists stay readable after it is closed)."""
    found: dict = {}
    save = plotting.save_figure

    def keep(fig, out_dir, fid):  # noqa: ANN001
        found[fid] = fig
        return save(fig, out_dir, fid)

    monkeypatch.setattr(plotting, "save_figure", keep)
    return found


def panel_lines(fig) -> dict[str, list]:
    """Panel title -> its lines (Line2D) of a drawn figure's visible panels."""
    return {ax.get_title(): ax.get_lines() for ax in fig.axes if ax.get_visible()}


def figure_labels(fig) -> list[str]:
    return [t.get_text() for legend in fig.legends for t in legend.get_texts()]


def test_fig2_draws_every_checkpoint_the_random_level_and_the_scenarios_choices(stats, tmp_path: Path,
                                                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """Fig. 2 draws each checkpoint's evaluation mean itself (not its trailing moving average, which over the default's
    4 checkpoints drew PPO's last evaluation far below it), the task's random-actions level and, in each scenario's
    marker, the checkpoints its record chose; over 4 points nothing is smoothed, and the caption says so."""
    from report_fixtures import CHOSEN, RANDOM_ACTIONS

    found = drawn_figure(monkeypatch)
    fig2 = figures.fig2_subpolicy_curves(stats, tmp_path)
    panels = panel_lines(found["fig2_subpolicy_curves"])
    assert set(panels) == {"PPO", "TRPO", "SAC"}
    curves = stats["curves"]
    ppo_mlp = curves[(curves["kind"] == "subpolicy") & (curves["algo"] == "ppo") & (curves["arch"] == "mlp")]
    last = ppo_mlp.sort_values("step").iloc[-1]
    assert last["mean"] != last["mean_ma"]  # the fixture's moving average is 5 below: the check can tell them apart
    ys = [y for line in panels["PPO"] for y in line.get_ydata()]
    assert float(last["mean"]) in ys and float(last["mean_ma"]) not in ys  # the last evaluation, exactly
    raw = [line for line in panels["PPO"] if list(line.get_xdata()) == list(ppo_mlp.sort_values("step")["step"])]
    assert raw and raw[0].get_marker() == "o"  # one marker per checkpoint
    # the random-actions level: the mean final return of the random-actions runs (seeds 0 and 1), in every panel
    level = RANDOM_ACTIONS + 20.0 * 0.5
    for title, lines in panels.items():
        assert any(list(line.get_ydata()) == [level, level] and line.get_linestyle() == ":" for line in lines), title
    # each scenario's chosen checkpoints, at (step, mean) of its record, in its own marker
    for scenario, marker in (("differ", "*"), ("similar", "D")):
        record = stats.scenarios[("AntBulletEnv-v0", scenario)]
        for (algo, arch, step), member in zip(CHOSEN[scenario], record["members"]):
            assert (member["algo"], member["arch"], member["step"]) == (algo, arch, step)
            marks = [line for line in panels[algo.upper()] if line.get_marker() == marker and len(line.get_xdata())]
            assert [(step, member["mean"])] in [[tuple(xy) for xy in line.get_xydata()] for line in marks]
    labels = figure_labels(found["fig2_subpolicy_curves"])
    assert {"random actions", "differ: chosen checkpoint", "similar: chosen checkpoint", "mlp", "leaky"} <= set(labels)
    assert not any("moving average" in label for label in labels)  # 4 points a run: not smoothed
    assert "not smoothed" in fig2.caption and "at least 15 points" in fig2.caption
    assert "random actions, the mean final return of the task's random-actions baseline runs (2 runs)" in fig2.caption
    assert "star: differ; diamond: similar" in fig2.caption


def test_fig2_smooths_only_long_runs_and_draws_nothing_it_lacks(stats, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """A run of at least 3 windows of points (15 at the fixture's window of 5) gets its moving average as a line
    beside its points; without random-actions runs or scenario records Fig. 2 draws neither and says so; with two
    envs it has a panel per (env, algorithm), each env's panels on their own scale."""
    curves = stats["curves"]
    sub = curves[curves["kind"] == "subpolicy"]
    long = pd.concat([sub.assign(step=sub["step"] + 20000 * i) for i in range(4)], ignore_index=True)  # 16 points
    runs = stats["runs"]
    monkeypatch.setitem(stats.tables, "curves", long)
    monkeypatch.setitem(stats.tables, "runs", runs[runs["kind"] != "random_actions"])
    monkeypatch.setattr(stats, "scenarios", {})
    found = drawn_figure(monkeypatch)
    fig2 = figures.fig2_subpolicy_curves(stats, tmp_path / "long")
    ppo_mlp = long[(long["algo"] == "ppo") & (long["arch"] == "mlp")].sort_values("step")
    smooth = [line for line in panel_lines(found["fig2_subpolicy_curves"])["PPO"]
              if line.get_label() == "mlp: moving average of 5"]
    assert len(smooth) == 1 and list(smooth[0].get_ydata()) == list(ppo_mlp["mean_ma"])
    assert "bold lines: the moving average over 5 evaluation points" in fig2.caption
    labels = figure_labels(found["fig2_subpolicy_curves"])
    assert "random actions" not in labels and not any("chosen checkpoint" in label for label in labels)
    assert "no random-actions level is drawn" in fig2.caption and "no chosen checkpoint is marked" in fig2.caption
    two = pd.concat([sub, sub.assign(env="HopperBulletEnv-v0", mean=sub["mean"] / 10, ci_low=sub["ci_low"] / 10,
                                     ci_high=sub["ci_high"] / 10)], ignore_index=True)
    monkeypatch.setitem(stats.tables, "curves", two)
    figures.fig2_subpolicy_curves(stats, tmp_path / "two")
    axes = [ax for ax in found["fig2_subpolicy_curves"].axes if ax.get_visible()]
    assert [ax.get_title() for ax in axes] == [f"{env}: {algo}" for env in ("AntBulletEnv-v0", "HopperBulletEnv-v0")
                                               for algo in ("PPO", "TRPO", "SAC")]
    assert len({ax.get_ylim() for ax in axes[:3]}) == 1 and len({ax.get_ylim() for ax in axes[3:]}) == 1
    assert axes[0].get_ylim() != axes[3].get_ylim()  # Hopper's returns are not drawn on Ant's scale


def test_this_runs_pickers_are_not_named_as_the_papers(built: dict) -> None:
    """The default config's variant is called "paper": Fig. 6's legend and the panel titles of Figs. 3-5 name this
    run's curves as this run's ("this run (variant paper)"), never "paper: mean" beside the paper's own numbers,
    which keep their "published by the paper" label."""
    found = built["figs"]
    fig6 = figure_labels(found["fig6_reward_vs_term"])
    ours = [label for label in fig6 if "member" not in label and "published by the paper" not in label]
    assert {"this run (variant paper): mean", "this run (variant smdp): mean",
            "this run (variant paper): seed bootstrap CI"} <= set(ours)
    assert all(label.startswith("this run (variant ") for label in ours), ours
    assert "published by the paper (one run)" in fig6
    for fid in ("fig3_picker_curves", "fig4_selection_differ", "fig5_selection_similar"):
        titles = [t for t in panel_lines(found[fid]) if "published by the paper" not in t]
        assert titles and all(t.endswith(("/ this run (variant paper)", "/ this run (variant smdp)")) for t in titles), \
            (fid, titles)
