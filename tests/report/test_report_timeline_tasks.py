"""The "Who acts when" timeline over several envs (tasks): one figure per (env, scenario), each drawing its own env's
traced episodes only; with one env, one figure per scenario under its old id and title (issue 39).

The traced tables of :func:`report_fixtures.traced_tables` on the fixture's env (terms 1 and 6, seed 0) and again on
a second env with other terms and seed (term 3, seed 5), so that a figure mixing the two shows in its panels."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from picker.report import plotting
from picker.report.data import REQUIRED_COLUMNS, StatsBundle
from picker.report.extension_figures import fig_timeline, timeline_id, timeline_keys
from picker.report.figures import build_figures
from picker.report.plotting import Figure
from picker.report.render import build_sections
from report_fixtures import ENV, make_tables, traced_tables

ENV2 = "HopperBulletEnv-v0"
ROLES = {"differ": "differ", "similar": "similar"}


def _traced(env: str, terms: tuple[int, ...], seed: int) -> dict[str, pd.DataFrame]:
    """The fixture's traced tables of one picker seed ``seed`` at ``terms``, on ``env``."""
    return {name: frame.assign(env=env) for name, frame in
            traced_tables(terms, ("paper",), (seed,), np.random.default_rng(seed)).items()}


def _stats(*envs: dict[str, pd.DataFrame]) -> StatsBundle:
    """The fixture's tables (those it lacks empty, as :func:`load_stats` reads them), its timeline tables those of
    ``envs`` concatenated."""
    empty = {name: pd.DataFrame(columns=list(columns)) for name, columns in REQUIRED_COLUMNS.items()}
    traced = {name: pd.concat([e[name] for e in envs], ignore_index=True) for name in ("timeline", "timeline_q")}
    return StatsBundle(Path("."), {**empty, **make_tables(), **traced}, {"confidence": 0.95})


@pytest.fixture
def panels(monkeypatch) -> dict[str, list[str]]:
    """Each saved figure's strip titles by figure id (the Q-value axes have none); no file is written."""
    titles: dict[str, list[str]] = {}

    def record(fig: plt.Figure, out_dir: Path, fid: str) -> tuple[Path, Path]:
        titles[fid] = [ax.get_title() for ax in fig.axes if ax.get_title()]
        plt.close(fig)
        return out_dir / f"{fid}.pdf", out_dir / f"{fid}.png"

    monkeypatch.setattr(plotting, "save_figure", record)
    return titles


def test_two_envs_give_one_timeline_per_env_and_scenario(tmp_path, panels) -> None:
    stats = _stats(_traced(ENV, (1, 6), 0), _traced(ENV2, (3,), 5))
    figures = build_figures(stats, tmp_path, ROLES)
    timelines = [fid for fid in figures if fid.startswith("timeline_")]
    assert timelines == [f"timeline_{env}_{s}" for env in (ENV, ENV2) for s in ("differ", "similar")]
    assert figures[f"timeline_{ENV2}_similar"].title == f"Who acts when: {ENV2} / similar"
    assert f"Who acts when on {ENV2} / similar:" in figures[f"timeline_{ENV2}_similar"].caption
    # each figure draws its own env's panels only: its terms, its seed, the oracle on "similar"
    for env, terms, seed in ((ENV, (1, 6), 0), (ENV2, (3,), 5)):
        for scenario in ("similar", "differ"):
            where = f"{env} / {scenario}"
            expected = ([f"{where} / paper / k={k} (seed {seed})" for k in terms]
                        + ([f"{where} / oracle (seed {seed})"] if scenario == "similar" else []))
            assert panels[f"timeline_{env}_{scenario}"] == expected


def test_the_report_lists_every_timeline_of_several_envs(tmp_path) -> None:
    stats = _stats(_traced(ENV, (1,), 0), _traced(ENV2, (1,), 1))
    ids = [timeline_id(env, s) for env, s in timeline_keys(stats["timeline"])]
    assert len(ids) == 4 and len(set(ids)) == 4
    figures = {i: Figure(i, i, "", tmp_path / f"{i}.pdf", tmp_path / f"{i}.png") for i in ids}
    extensions = next(s for s in build_sections(stats, figures, {}, ROLES) if s.id == "extensions")
    assert [item.id for item in extensions.items] == ids


def test_one_env_keeps_one_timeline_per_scenario(tmp_path, panels) -> None:
    stats = _stats(_traced(ENV, (1, 6), 0))
    assert timeline_keys(stats["timeline"]) == [(None, "differ"), (None, "similar")]  # the table's order
    figures = build_figures(stats, tmp_path, ROLES)
    assert [fid for fid in figures if fid.startswith("timeline_")] == ["timeline_differ", "timeline_similar"]
    assert figures["timeline_differ"].title == "Who acts when: differ"
    assert panels["timeline_differ"] == [f"differ / paper / k={k} (seed 0)" for k in (1, 6)]
    assert fig_timeline(stats, tmp_path, "similar").id == "timeline_similar"


def test_an_env_id_is_made_safe_for_a_file_name() -> None:
    assert timeline_id("ALE/Pong v5", "differ") == "timeline_ALE-Pong-v5_differ"
    assert timeline_id(ENV2, "similar") == f"timeline_{ENV2}_similar"
