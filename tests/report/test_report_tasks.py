"""The report over several envs (tasks): the per-env figures and tables show each task's rows, not one of them.

The single-env fixture's per-env tables written again with a second env's copy of every row: Figs. 4 and 5 draw a
panel per (task, variant) instead of failing on the repeated (member, term) rows, and the rliable tables' labels
name their env, so that two tasks' rows of one scenario and label stay two rows."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from picker.report.data import TASK_LABELLED, load_stats
from picker.report.figures import build_figures
from report_fixtures import ENV, write_fixture

ENV2 = "HopperBulletEnv-v0"
PER_ENV = ("selection_summary", "figure6") + TASK_LABELLED


def two_task_stats(root: Path):
    fx = write_fixture(root, terms=(1, 6))
    stats_dir = Path(fx["stats_dir"])
    for name in PER_ENV:
        path = stats_dir / f"{name}.csv"
        if path.exists():
            frame = pd.read_csv(path)
            if not frame.empty:
                pd.concat([frame, frame.assign(env=ENV2)]).to_csv(path, index=False)
    return load_stats(stats_dir)


def test_labels_name_their_task_only_with_several(tmp_path):
    one = load_stats(write_fixture(tmp_path / "one", terms=(1, 6))["stats_dir"])
    assert not one["aggregates"]["label"].str.contains(ENV).any()
    two = two_task_stats(tmp_path / "two")
    agg = two["aggregates"]
    assert not agg.empty and (agg["label"].str.split(": ").str[0] == agg["env"]).all()
    assert agg.groupby(["scenario", "label", "metric"]).size().max() == 1  # no two tasks' rows under one label
    imp = two["improvement"]
    assert (imp["baseline"].str.split(": ").str[0] == imp["env"]).all()


def test_the_selection_figures_draw_a_panel_per_task(tmp_path):
    stats = two_task_stats(tmp_path / "two")
    figures = build_figures(stats, tmp_path / "figures", {"differ": "differ", "similar": "similar"})
    selection = [f for f in figures if f.startswith("fig4_selection") or f.startswith("fig5_selection")]
    assert selection and "aggregates" in figures
    for fid in selection:
        assert Path(figures[fid].png).stat().st_size > 0
