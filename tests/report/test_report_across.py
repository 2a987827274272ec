"""The report across tasks (envs): for a config whose claims run on two envs, the verdict board's lines across
tasks and the "Across tasks" section (claims, rliable's aggregates, profiles and probability of improvement, their
captions saying they are descriptive), in HTML and LaTeX; for a single-env config, none of it.

The two-env fixture's across-task tables are the stats stage's own (tests/report/across_fixtures.py). Only the
across figures are drawn (the others are the single-env tests' business), to keep these tests short."""

from __future__ import annotations

import html as html_lib
import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from picker import layout
from picker.report import render as render_mod
from picker.report.across_figures import fig_aggregates_across, fig_profiles_across
from picker.report.across_tables import ACROSS_TABLES, SET_VIEW, TASK_VIEW, across_anchor
from picker.report.data import load_stats
from picker.report.plotting import set_style
from picker.report.provenance import collect
from picker.report.render import render
from picker.report.tables import build_tables
from across_fixtures import ENV2, write_two_env_fixture
from report_fixtures import ENV, write_fixture
from test_report_render import TableParser, compile_report

ACROSS_WORDS = ("Across tasks", "across_tasks", "across tasks", "on every task", "on at least one task")


def across_figures_only(stats, out, roles, jobs: int = 1) -> dict:
    """build_figures with only the across figures drawn: across tasks and across member sets."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    set_style()
    figures = [draw(stats, out, view) for view in (TASK_VIEW, SET_VIEW)
               for draw in (fig_aggregates_across, fig_profiles_across)]
    return {f.id: f for f in figures if f is not None}


def _render(fx: dict, out: Path, pdf: bool = False, figures: bool = False) -> dict:
    """``fx`` rendered into ``out``; ``figures``: every figure drawn, else only the across ones (tasks, member
    sets)."""
    stats = load_stats(fx["stats_dir"])
    with pytest.MonkeyPatch.context() as mp:
        if not figures:
            mp.setattr(render_mod, "build_figures", across_figures_only)
        paths = render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=fx["root"]), out,
                       pdf=pdf)
    parser = TableParser()
    parser.feed(paths["html"].read_text())
    return {**fx, "stats": stats, "paths": paths, "html": paths["html"].read_text(),
            "tex": paths["tex"].read_text(), "parsed": parser, "out": out}


@pytest.fixture(scope="module")
def two_env(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("across")
    return _render(write_two_env_fixture(root, terms=(1, 6)), root / "out")


def _rows(parsed: TableParser, table: str) -> list[list[tuple[str, dict[str, str]]]]:
    return [r for r in parsed.tables[table] if r]


def _caption(html: str, kind: str, item: str) -> str:
    """The caption of the table (``kind`` "table") or figure ("figure") ``item``, HTML unescaped."""
    if kind == "table":
        text = html.split(f'data-table="{item}"', 1)[1].split('<p class="caption">', 1)[1].split("</p>", 1)[0]
    else:
        text = html.split(f'data-figure="{item}"', 1)[1].split("<figcaption>", 1)[1].split("</figcaption>", 1)[0]
    return html_lib.unescape(text)


# ---------------- a single env: nothing across tasks ----------------
def test_a_single_env_run_has_no_across_task_tables_and_loads_them_empty(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    for name in ACROSS_TABLES:
        assert layout.TABLES[name].across_tasks and not (fx["stats_dir"] / f"{name}.csv").exists()
    stats = load_stats(fx["stats_dir"])
    for name in ACROSS_TABLES:
        assert stats[name].empty and list(stats[name].columns) == list(layout.TABLES[name].columns)
    assert not {"board_across", *ACROSS_TABLES} & set(build_tables(stats, {"differ": "differ", "similar": "similar"}))
    assert fig_aggregates_across(stats, tmp_path) is None and fig_profiles_across(stats, tmp_path) is None


def test_a_single_env_report_shows_nothing_across_tasks(tmp_path: Path) -> None:
    """No board line, no section, no word of it, in the HTML or the LaTeX; and header-only across-task files (a
    stats stage that wrote them empty) render byte for byte as no files."""
    fx = write_fixture(tmp_path / "run", terms=(1, 6))
    single = _render(fx, tmp_path / "out")
    for word in ACROSS_WORDS:
        assert word not in single["html"] and word not in single["tex"], word
    assert "board_across" not in single["parsed"].tables
    assert "(AntBulletEnv-v0)" not in single["html"]  # one env: the claims rows do not name it
    for name in ACROSS_TABLES:
        pd.DataFrame(columns=list(layout.TABLES[name].columns)).to_csv(fx["stats_dir"] / f"{name}.csv", index=False)
    again = _render(fx, tmp_path / "again")
    assert len(again["stats"].files) == len(single["stats"].files) + len(ACROSS_TABLES)  # inputs, hashed
    assert _without_inputs(again["html"]) == _without_inputs(single["html"])
    assert _without_inputs(again["tex"]) == _without_inputs(single["tex"])


def _without_inputs(text: str) -> str:
    """A report without its list of input files and their sha256 (header-only files are inputs too)."""
    text = re.sub(r"<details><summary>Input artifacts.*?</details>", "", text, flags=re.S)
    return re.sub(r"\\subsection\*\{Input artifacts.*?\n}\n", "", text, flags=re.S)


# ---------------- two envs ----------------
def test_the_board_has_a_line_per_claim_across_tasks(two_env: dict) -> None:
    across = two_env["tables"]["claims_across_tasks"]
    assert len(across) == 5 and set(across["n_tasks"]) == {2}
    rows = _rows(two_env["parsed"], "board_across")
    assert [r[0][0] for r in rows] == list(across["headline"])
    assert "C3 differ/paper: supported on 1 of 2 tasks, inconclusive on 1" in [r[0][0] for r in rows]
    assert [r[2][0].lstrip("✓✗? ") for r in rows] == list(across["every_task"])
    assert [r[3][0].lstrip("✓✗? ") for r in rows] == list(across["at_least_one_task"])
    assert all(r[1][0] == "2 tasks" for r in rows)
    board = two_env["html"].split('<section id="verdicts"', 1)[1].split("</section>", 1)[0]
    assert 'data-table="board_across"' in board  # on page 1, in the board
    for r, (_, a) in zip(rows, across.iterrows()):  # each line links to its row of the section's table
        assert f'href="#{across_anchor(a)}"' in board and f'id="{across_anchor(a)}"' in two_env["html"]
    caption = _caption(two_env["html"], "table", "board_across")
    for column in ("method", "assumes"):  # what each verdict is over and how multiplicity is handled: the table's
        for text in set(across[column]):
            assert text in caption, column
    tex = two_env["tex"]
    assert tex.index("\\section*{Verdicts at a glance}") < tex.index("\\textbf{Across tasks}") < tex.index(
        "\\tableofcontents")
    assert "C3 differ/paper: supported on 1 of 2 tasks, inconclusive on 1" in tex


def test_the_across_tasks_section_holds_the_claims_and_rliable_across_tasks(two_env: dict) -> None:
    html, tex = two_env["html"], two_env["tex"]
    section = html.split('<section id="across_tasks">', 1)[1].split("</section>", 1)[0]
    for table in ("claims_across_tasks", "aggregates_across_tasks", "improvement_across_tasks"):
        assert f'data-table="{table}"' in section, table
    for figure in ("aggregates_across_tasks", "profiles_across_tasks"):
        assert f'data-figure="{figure}"' in section, figure
        assert (two_env["out"] / "figures" / f"{figure}.pdf").read_bytes()[:5] == b"%PDF-"
    assert html.index('<section id="claim_details">') < html.index('<section id="across_tasks">')
    assert "\\section{Across tasks}" in tex and "\\label{sec:across_tasks}" in tex
    assert "\\input{tables/claims_across_tasks.tex}" in tex and "figures/profiles_across_tasks.pdf" in tex
    claims = _rows(two_env["parsed"], "claims_across_tasks")
    across = two_env["tables"]["claims_across_tasks"]
    assert [r[2][0] for r in claims] == list(across["tasks"])
    assert f"{ENV}: inconclusive; {ENV2}: supported" in [r[2][0] for r in claims]
    agg = two_env["tables"]["aggregates_across_tasks"]
    rows = _rows(two_env["parsed"], "aggregates_across_tasks")
    assert len(rows) == len(agg.drop_duplicates(["scenario", "label"]))
    iqm = agg[agg["metric"] == "iqm"].iloc[0]
    cell = rows[0][2][1]
    assert (float(cell["data-value"]), float(cell["data-low"]), float(cell["data-high"])) == (
        iqm["estimate"], iqm["ci_low"], iqm["ci_high"])
    imp = _rows(two_env["parsed"], "improvement_across_tasks")
    assert len(imp) == len(two_env["tables"]["improvement_across_tasks"])


def test_every_rliable_caption_says_it_is_descriptive(two_env: dict) -> None:
    tables = two_env["tables"]
    for kind, item, source in [("table", "aggregates_across_tasks", "aggregates_across_tasks"),
                               ("table", "improvement_across_tasks", "improvement_across_tasks"),
                               ("figure", "aggregates_across_tasks", "aggregates_across_tasks"),
                               ("figure", "profiles_across_tasks", "profiles_across_tasks")]:
        caption = _caption(two_env["html"], kind, item)
        statuses = set(tables[source]["status"])
        assert statuses and all(s in caption for s in statuses), (kind, item)
        assert "coverage untested" in caption and "decides nothing" in caption
    assert two_env["tex"].count("decides nothing") >= 4


def test_the_claims_tables_name_each_rows_env(two_env: dict) -> None:
    claims = _rows(two_env["parsed"], "claims")
    assert len(claims) == 10
    assert [r[1][0].rsplit(" (", 1)[1] for r in claims] == [f"{env})" for env in
                                                            two_env["tables"]["claims"].query("headline")["env"]]
    levels = _rows(two_env["parsed"], "claims_levels")
    assert {r[1][0].rsplit(" (", 1)[1] for r in levels} == {f"{ENV})", f"{ENV2})"}
    board = _rows(two_env["parsed"], "board")  # the board names tasks short, for its narrow first PDF column
    assert {r[0][0].rsplit(" (", 1)[1] for r in board} == {"Ant)", "Hopper)"}


@pytest.mark.latex
def test_the_two_env_report_compiles_with_the_across_tasks_on_page_one(two_env: dict) -> None:
    pdf = two_env["out"] / "report.pdf"
    assert compile_report(two_env["paths"]["tex"], pdf) >= 2
    if shutil.which("pdftotext"):
        page1 = subprocess.run(["pdftotext", "-f", "1", "-l", "1", str(pdf), "-"], capture_output=True, text=True,
                               check=True).stdout
        assert "Verdicts at a glance" in page1 and "Across tasks" in page1
