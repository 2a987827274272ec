"""One colour per member name in every figure (issue 22: Fig. 4 had SAC orange and TRPO green, the
selection-over-time figure TRPO orange and SAC green)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pandas as pd

from picker.report import figures
from picker.report.data import StatsBundle

matplotlib.use("Agg")


def _bundle(order: list[str]) -> StatsBundle:
    """Selection tables listing the members in ``order`` (the order a run's tables happen to list them)."""
    summary = pd.DataFrame([{"env": "Ant", "scenario": "differ", "variant": "paper", "term": term, "phase": "train",
                             "member": m, "env_steps_mean": 100.0, "share_mean": 1 / 3, "share_ci_low": 0.2,
                             "share_ci_high": 0.5} for term in (1, 6) for m in order])
    selections = pd.DataFrame([{"env": "Ant", "scenario": "differ", "variant": "paper", "term": 6, "seed": 0,
                                "phase": "train", "step": step, "member": m, "decisions": 10.0, "env_steps": 60.0,
                                "share": 1 / 3} for step in (1000, 2000) for m in reversed(order)])
    figure6 = pd.DataFrame(columns=["scenario", "variant", "term", "final_reward"])
    return StatsBundle(Path("."), {"selection_summary": summary, "selections": selections, "figure6": figure6},
                       {"confidence": 0.95})


def test_member_colours_follow_the_name_not_the_table_order() -> None:
    a, b = figures.member_colours(_bundle(["trpo", "sac", "ppo"])), figures.member_colours(_bundle(["sac", "ppo", "trpo"]))
    assert a == b and len(set(map(tuple, a.values()))) == 3


def test_selection_figures_draw_each_member_in_its_colour(tmp_path, monkeypatch) -> None:
    drawn: dict[str, set] = {}
    for name in ("bar", "plot"):
        original = getattr(matplotlib.axes.Axes, name)

        def record(self, *args, _original=original, **kwargs):
            if kwargs.get("label"):
                drawn.setdefault(str(kwargs["label"]), set()).add(tuple(kwargs["color"]))
            return _original(self, *args, **kwargs)

        monkeypatch.setattr(matplotlib.axes.Axes, name, record)
    stats = _bundle(["trpo", "sac", "ppo"])
    figures.fig_selection(stats, tmp_path, "differ", "4")
    figures.fig_selection_time(stats, tmp_path)
    colours = figures.member_colours(stats)
    assert set(drawn) == {"ppo", "sac", "trpo"}
    for member, seen in drawn.items():
        assert seen == {tuple(colours[member])}, f"{member} drawn in {seen}"


def test_the_timeline_draws_each_member_in_its_colour(tmp_path, monkeypatch) -> None:
    drawn: dict[str, set] = {}
    original = matplotlib.axes.Axes.broken_barh

    def record(self, *args, **kwargs):
        if kwargs.get("label"):
            drawn.setdefault(str(kwargs["label"]), set()).add(tuple(kwargs["facecolors"]))
        return original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "broken_barh", record)
    stats = _bundle(["trpo", "sac", "ppo"])
    stats.tables["timeline"] = pd.DataFrame([
        {"env": "Ant", "scenario": "differ", "variant": "paper", "term": 6, "seed": 0, "episode": e, "start": lo,
         "end": hi, "member": m, "condition": -1, "decisions": 1, "reward": 1.0}
        for e in (0, 1) for lo, hi, m in ((0, 18, "ppo"), (18, 600, "trpo"), (600, 1000, "sac"))])
    stats.tables["timeline_q"] = pd.DataFrame(columns=["env", "scenario", "variant", "term", "seed", "episode", "step",
                                                       "member", "q"])
    assert figures.fig_timeline(stats, tmp_path, "differ") is not None
    colours = figures.member_colours(stats)
    assert set(drawn) == {"ppo", "sac", "trpo"}
    assert all(seen == {tuple(colours[m])} for m, seen in drawn.items())
