"""The report with member sets (config ``scenarios.per_seed``): the board's lines across member sets, the section
"Across member sets" (each set's members beside its verdicts, the claims across sets, rliable across sets, the
variance split), the per-set selection figures and tables, and both HTML and LaTeX rendering; without member sets
none of it shows."""

from __future__ import annotations

import html as html_lib
from pathlib import Path

import pytest

from picker.report.data import family_of, family_scenarios, with_member_sets
from picker.report.member_sets import members_text
from report_fixtures import write_fixture
from sets_fixtures import FAMILIES, write_sets_fixture
from test_report_across import _caption, _render
from test_report_render import TableParser, compile_report


@pytest.fixture(scope="module")
def sets(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("sets")
    return _render(write_sets_fixture(root, terms=(1, 6)), root / "out")


def _texts(parsed: TableParser, table: str) -> list[list[str]]:
    return [[text for text, _ in row] for row in parsed.tables[table] if row]  # the header row is empty


def test_the_board_has_a_line_per_headline_across_member_sets(sets: dict) -> None:
    across = sets["tables"]["claims_across_sets"]
    rows = _texts(sets["parsed"], "board_sets")
    assert len(rows) == len(across) > 0
    assert [r[0] for r in rows] == list(across["headline"])
    assert [r[2].split(" ", 1)[1] for r in rows] == list(across["every_set"])  # the verdict's mark, then its word
    html = sets["html"]
    assert html.index('id="verdicts-across-sets"') < html.index('id="across_sets"')  # on page 1, above the section
    c1 = across[(across["claim_id"] == "C1") & (across["scenario"] == "similar")].iloc[0]
    assert c1["n_sets"] == 2 and c1["sets"].startswith("similar-s0: ")  # both similar sets counted
    assert "Across member sets" in sets["tex"] and r"\hyperref[sec:across_sets]" in sets["tex"]
    assert 'data-table="board_tasks_sets"' not in html  # one env: no lines across tasks and member sets


def test_with_tasks_too_the_board_has_the_nested_lines(tmp_path: Path) -> None:
    # the fixture's claims on a second env too, and claims_across_tasks_sets.csv as the stats stage computes it:
    # one board line per row, below the lines across member sets, linking to their section
    import pandas as pd

    from picker.stats.claims.across import across_tasks_sets_table
    from picker.stats.settings import Settings
    from sets_fixtures import UNBUILT

    fx = write_sets_fixture(tmp_path / "fx", terms=(1, 6))
    claims = fx["tables"]["claims"]
    env = claims["env"].iloc[0]
    both = pd.concat([claims, claims.assign(env="HopperBulletEnv-v0")], ignore_index=True)
    nested = across_tasks_sets_table(both, Settings(confidence=0.95), (env, "HopperBulletEnv-v0"), FAMILIES, UNBUILT)
    nested.to_csv(fx["stats_dir"] / "claims_across_tasks_sets.csv", index=False)
    out = _render(fx, tmp_path / "out")
    rows = _texts(out["parsed"], "board_tasks_sets")
    assert len(rows) == len(nested) > 0 and [r[0] for r in rows] == list(nested["headline"])
    assert [r[2].split(" ", 1)[1] for r in rows] == list(nested["every_task_set"])
    html = out["html"]
    assert html.index('id="verdicts-across-sets"') < html.index('id="verdicts-across-tasks-sets"') < html.index(
        'id="across_sets"')
    assert 'href="#across_sets"' in html and "Across tasks and member sets" in out["tex"]


def test_an_unbuilt_set_is_absent_and_named(sets: dict) -> None:
    rows = {r[0]: r for r in _texts(sets["parsed"], "board_sets")}
    differ = [r for h, r in rows.items() if "differ" in h]
    assert differ and all(r[1] == "1 of 2 member sets (1 absent)" for r in differ)
    members = _texts(sets["parsed"], "member_sets")
    unbuilt = [r for r in members if r[2] == "differ-s1"][0]
    assert unbuilt[5].startswith("not built: distance 0.01") and unbuilt[6] == "no headline claim"


def test_the_section_shows_each_sets_members_beside_its_verdicts(sets: dict) -> None:
    rows = _texts(sets["parsed"], "member_sets")
    assert [r[2] for r in rows] == [n for names in FAMILIES.values() for n in names]
    for r in rows:
        record = sets["stats"].scenarios[(r[0], r[2])]
        assert r[4] == members_text(record) and r[3] == r[2][-1]  # the record's members, its training seed
        assert all(f"{m['algo']} {m['arch']} @ " in r[4] for m in record["members"])
    s1 = [r for r in rows if r[2] == "similar-s1"][0]
    assert "C1 paper: not supported" in s1[6]


def test_the_variance_split_is_shown_as_computed_with_its_caption(sets: dict) -> None:
    split = sets["tables"]["variance_split"].iloc[0]
    assert split["between"] == pytest.approx(575 / 3) and split["within"] == pytest.approx(25.0)
    row = [r for r in sets["parsed"].tables["variance_split"] if r][0]
    between, icc = dict(row[4][1]), dict(row[6][1])
    assert float(between["data-value"]) == pytest.approx(split["between"])
    assert float(icc["data-low"]) == pytest.approx(split["icc_low"])
    assert float(icc["data-high"]) == pytest.approx(split["icc_high"])
    assert row[9][0] == split["advice"]
    caption = html_lib.unescape(sets["html"])
    for words in ("one value per picker seed", "95% interval", "one-way random-effects ANOVA",
                  "normal effects and errors", "Cochran"):
        assert words in caption


def test_rliable_across_member_sets_is_shown_as_computed_and_says_it_is_descriptive(sets: dict) -> None:
    html, tex, tables = sets["html"], sets["tex"], sets["tables"]
    section = html.split('<section id="across_sets">', 1)[1].split("</section>", 1)[0]
    order = ['data-table="claims_across_sets"', 'data-figure="aggregates_across_sets"',
             'data-table="aggregates_across_sets"', 'data-figure="profiles_across_sets"',
             'data-table="improvement_across_sets"', 'data-table="variance_split"']
    assert [section.index(item) for item in order] == sorted(section.index(item) for item in order)
    for figure in ("aggregates_across_sets", "profiles_across_sets"):
        assert (sets["out"] / "figures" / f"{figure}.pdf").read_bytes()[:5] == b"%PDF-"
        assert f"figures/{figure}.pdf" in tex
    assert "\\input{tables/aggregates_across_sets.tex}" in tex and "\\input{tables/improvement_across_sets.tex}" in tex
    agg = tables["aggregates_across_sets"]
    assert set(agg["scenario"]) == {"similar"} and set(agg["sets"]) == {"similar-s0 similar-s1"}  # differ: one set
    rows = [r for r in sets["parsed"].tables["aggregates_across_sets"] if r]
    assert [(r[0][0], r[1][0]) for r in rows] == list(agg[["scenario", "label"]].drop_duplicates().itertuples(
        index=False, name=None))
    iqm = agg[agg["metric"] == "iqm"].iloc[0]
    cell = dict(rows[0][2][1])
    assert (float(cell["data-value"]), float(cell["data-low"]), float(cell["data-high"])) == (
        iqm["estimate"], iqm["ci_low"], iqm["ci_high"])
    assert rows[0][-1][0] == "similar-s0 similar-s1" and rows[0][-2][0] == "4"
    imp = [r for r in sets["parsed"].tables["improvement_across_sets"] if r]
    assert len(imp) == len(tables["improvement_across_sets"]) > 0
    for kind, item, source in [("table", "aggregates_across_sets", "aggregates_across_sets"),
                               ("table", "improvement_across_sets", "improvement_across_sets"),
                               ("figure", "aggregates_across_sets", "aggregates_across_sets"),
                               ("figure", "profiles_across_sets", "profiles_across_sets")]:
        caption = _caption(html, kind, item)
        statuses = set(tables[source]["status"])
        assert statuses == {"descriptive: percentile bootstrap, coverage untested at 4 picker seeds x 2 member sets; "
                            "decides nothing"}
        assert all(s in caption for s in statuses), (kind, item)
        assert "member set" in caption and "task" not in caption, (kind, item)
    caption = _caption(html, "table", "aggregates_across_sets")
    assert "Normalised per member set, each by its own best member and the env's random actions, as" in caption
    assert "best member sac" in caption and "best member ppo" in caption  # each set its own


def test_selection_tables_and_paper_numbers_work_per_member_set(tmp_path: Path) -> None:
    fx = _render(write_sets_fixture(tmp_path / "fx", terms=(1, 6)), tmp_path / "out", figures=True)
    for name in ("differ-s0",):
        assert f'id="fig4_selection_{name}"' in fx["html"]
    for name in ("similar-s0", "similar-s1"):
        assert f'id="fig5_selection_{name}"' in fx["html"]
    stats = with_member_sets(fx["stats"], FAMILIES)
    assert family_of(stats, "similar-s1") == "similar" and family_scenarios(stats, "differ-s0") == FAMILIES["differ"]
    assert family_of(fx["stats"], "similar") == "similar"  # no member sets: a scenario is its own family


def test_without_member_sets_nothing_of_them_shows(tmp_path: Path) -> None:
    fx = _render(write_fixture(tmp_path / "fx", terms=(1, 6)), tmp_path / "out")
    for words in ("Across member sets", 'id="across_sets"', "verdicts-across-sets", 'data-table="member_sets"',
                  'data-table="variance_split"', 'data-table="board_sets"', "across_sets", "across member sets"):
        assert words not in fx["html"]
    assert "Across member sets" not in fx["tex"] and "sec:across_sets" not in fx["tex"]


@pytest.mark.latex
def test_the_member_set_report_compiles(sets: dict, tmp_path: Path) -> None:
    assert compile_report(sets["paths"]["tex"], tmp_path / "report.pdf") >= 2
