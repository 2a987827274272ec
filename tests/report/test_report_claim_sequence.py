"""The claim_sequence figure draws claim_sequence.csv as it is: each n's measurement and interval, its verdict's
colour and the bound, with points that have no interval drawn without a bar."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_hex
from matplotlib.container import ErrorbarContainer

from picker.report.claim_figures import VERDICT_COLOURS, _bound_lines, _sequence_panel, _sequence_title
from report_fixtures import make_claim_sequence


def _panel(claim_id: str, role: str = "claim") -> pd.DataFrame:
    seq = make_claim_sequence()
    return seq[(seq.claim_id == claim_id) & (seq.role == role)]


def _drawn(panel: pd.DataFrame) -> plt.Axes:
    fig, ax = plt.subplots()
    _sequence_panel(ax, panel)
    return ax


def _bars(ax: plt.Axes) -> dict[str, list[tuple[float, float, float, float]]]:
    """(n, measurement, low, high) of every error bar, by colour."""
    out: dict[str, list[tuple[float, float, float, float]]] = {}
    for container in ax.containers:
        if not isinstance(container, ErrorbarContainer):
            continue
        line, _, (bars,) = container.lines
        colour = to_hex(line.get_color())
        for x, y, segment in zip(line.get_xdata(), line.get_ydata(), bars.get_segments()):
            out.setdefault(colour, []).append((float(x), float(y), float(segment[0][1]), float(segment[1][1])))
    return out


def _horizontal_lines(ax: plt.Axes) -> list[float]:
    return sorted(float(line.get_ydata()[0]) for line in ax.get_lines()
                  if len(set(line.get_ydata())) == 1 and list(line.get_xdata()) == [0, 1])


def test_each_n_is_drawn_as_the_table_gives_it() -> None:
    c3 = _panel("C3")
    ax = _drawn(c3)
    expected: dict[str, list[tuple[float, float, float, float]]] = {}
    for _, r in c3.iterrows():
        expected.setdefault(VERDICT_COLOURS[r.verdict], []).append(
            (float(r.n_seeds), r.measurement, r.ci_low, r.ci_high))
    drawn = _bars(ax)
    assert sorted(drawn) == sorted(expected) and len(expected) == 2  # inconclusive at 2, 3; not supported at 4
    for colour, bars in expected.items():
        assert [b for bar in drawn[colour] for b in bar] == pytest.approx([b for bar in bars for b in bar])
    assert _horizontal_lines(ax) == [0.9]  # above 0.9: bound_low
    plt.close(ax.figure)


def test_within_bounds_draw_both_lines_and_below_draws_the_high_one() -> None:
    assert _bound_lines(_panel("C1")) == [0.8, 1.2]
    assert _bound_lines(_panel("C2")) == pytest.approx([1 / 3 + 0.2])
    assert _bound_lines(_panel("C2", "typical")) == [0.5]


def test_a_point_without_an_interval_is_drawn_without_a_bar() -> None:
    c5 = _panel("C5")  # no interval at n = 2
    ax = _drawn(c5)
    barred = [x for bars in _bars(ax).values() for x, *_ in bars]
    assert barred == [3.0, 4.0]
    bare = [line for line in ax.get_lines() if line.get_marker() == "o" and not any(
        line is c.lines[0] for c in ax.containers)]
    assert [(list(line.get_xdata()), list(line.get_ydata())) for line in bare] == [([2.0], [8.0])]
    plt.close(ax.figure)
    no_interval = c5.assign(ci_low=np.nan, ci_high=np.nan)  # no finite interval at any n: points only
    ax = _drawn(no_interval)
    assert _bars(ax) == {} and sum(len(line.get_xdata()) for line in ax.get_lines() if line.get_marker() == "o") == 3
    plt.close(ax.figure)


def test_panel_title_names_claim_scenario_variant_and_quantity() -> None:
    assert _sequence_title(("C3", "AntBulletEnv-v0", "differ", "paper", "claim", "greedy share"), False) == \
        "C3 differ/paper greedy share"
    # every panel is a typical run's (its y label says so): the title leaves the words out, so it fits its panel
    assert _sequence_title(("C3", "Ant", "differ", "paper", "typical", "greedy share, typical run"), True) == \
        "C3 Ant differ/paper greedy share"
