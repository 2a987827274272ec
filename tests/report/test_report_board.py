"""The verdict board: the report's first lines say what the run found, one short line per headline claim."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest

from picker.report.board import BOARD_DECIDE_CHARS, BOARD_QUESTION_CHARS, board_summary, board_table, decide_text
from picker.report.data import load_stats
from picker.report.provenance import collect
from picker.report.render import interval_svg, render
from report_fixtures import write_fixture


@pytest.fixture(scope="module")
def rendered(tmp_path_factory: pytest.TempPathFactory, no_figures_in_module: None) -> dict:
    root = tmp_path_factory.mktemp("board")
    fx = write_fixture(root, terms=(1, 6))
    stats = load_stats(fx["stats_dir"])
    paths = render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root), root / "out",
                   pdf=False)
    return {**fx, "stats": stats, "html": paths["html"].read_text(), "tex": paths["tex"].read_text()}


def _board_html(html: str) -> str:
    return html.split('<section id="verdicts"', 1)[1].split("</section>", 1)[0]


def test_board_opens_the_report_before_the_budget_and_facts(rendered: dict) -> None:
    html, tex = rendered["html"], rendered["tex"]
    main = html.split("<main>", 1)[1]
    assert main.lstrip().startswith('<section id="verdicts"')
    assert main.index('id="verdicts"') < main.index('id="budget"') < main.index('class="facts"')
    assert tex.index("\\section*{Verdicts at a glance}") < tex.index("Small budget.") < tex.index("\\tableofcontents")


def test_board_has_one_line_per_headline_claim_with_its_numbers(rendered: dict) -> None:
    claims = rendered["tables"]["claims"]
    head = claims[claims["headline"]]
    board = _board_html(rendered["html"])
    rows = re.findall(r"<tr class=\"board-(\w+)\">(.*?)</tr>", board, re.S)
    assert len(rows) == len(head) == 5
    for (css, row), (_, c) in zip(rows, head.iterrows()):
        assert css == {"supported": "ok", "not supported": "bad", "inconclusive": "warn"}[c["verdict"]]
        assert f">{c['claim_id']} {c['scenario']}</a>" in row  # the claim, linked to its full row
        assert f'data-low="{c["ci_low"]}" data-high="{c["ci_high"]}"' in row  # the interval as the stats give it
        assert "<svg class=\"bar\"" in row
        assert f"> {c['verdict']}</td>" in row  # the verdict in words, beside its colour and mark
        assert f"{round(c['measurement'] * c['n'])} of {c['n']} seeds" in row
    # every board link lands on the claim's subsection of the per-claim section, as does the claims table's id cell
    anchors = re.findall(r'<a href="#(claim-[^"]+)"', board)
    assert len(anchors) == len(head)
    details = rendered["html"].split('<section id="claim_details">', 1)[1].split("</section>", 1)[0]
    table = rendered["html"].split('data-table="claims"', 1)[1].split("</table>", 1)[0]
    for anchor in anchors:
        assert f'<article id="{anchor}" class="claim-detail"' in details
        assert f'<a href="#{anchor}">' in table
    assert "\\hyperref[sec:" + anchors[0] + "]" in rendered["tex"] and "\\label{sec:" + anchors[0] + "}" in rendered["tex"]


def test_what_would_decide_it_is_short_and_priced(rendered: dict) -> None:
    table = board_table(rendered["stats"], rendered["stats"].metadata)
    decide = {row[0].text: row[6].text for row in table.rows}
    assert decide["C1 similar"] == decide["C2 differ"] == decide["C5 similar"] == "–"  # decided
    assert decide["C3 differ"] == "+4 agreeing seeds (≈\u00a010 CPU-min)"  # 16 - 12 seeds at 150 s a seed
    assert decide["C4 similar"] == "seeds split; no affordable number decides it"
    for row in table.rows:  # three lines of their PDF columns at most
        assert len(row[1].text) <= BOARD_QUESTION_CHARS and len(row[6].text) <= BOARD_DECIDE_CHARS
    assert len(table.caption) <= 4 * 95  # four lines of the PDF's footnotesize text width
    r = pd.Series(dict(verdict="inconclusive", needed="+3 seeds not beyond the bound (k6) would decide it: not "
                       "supported at 8", n_needed=8.0, n=5, unit="seeds", seed_cost_seconds=7200.0))
    assert decide_text(r) == "+3 seeds not beyond the bound (≈\u00a06.0 CPU-h)"
    assert decide_text(r.drop("seed_cost_seconds")) == "+3 seeds not beyond the bound"  # no cost recorded
    rising = r.copy()
    rising["needed"], rising["n_needed"] = "train longer (the curve still rises: k1 +120)", float("nan")
    assert decide_text(rising) == "train longer"


def test_summary_says_what_is_decided_and_what_the_rest_need(rendered: dict) -> None:
    summary = board_summary(rendered["stats"])
    assert 2 <= len(summary) <= 4
    assert summary[0] == ("3 of 5 headline claims decided at this budget: supported C1 similar, C2 differ; "
                          "not supported C5 similar.")
    assert summary[1].startswith("The rest: C3 differ needs +4 agreeing seeds")
    assert "C4 similar: the runs so far split" in summary[1]
    assert " ".join(summary) in rendered["html"].replace("&#39;", "'")
    stats = rendered["stats"]
    claims = stats.tables["claims"]
    stats.tables["claims"] = claims.assign(verdict="inconclusive")
    try:
        assert board_summary(stats)[0] == "Nothing is decided at this budget: all 5 headline claims are open."
    finally:
        stats.tables["claims"] = claims


def test_interval_drawing_marks_the_bound_and_the_interval() -> None:
    svg = str(interval_svg({"value": 0.75, "low": 0.43, "high": 0.94}, width=106))
    assert 'x1="53.0" y1="0" x2="53.0"' in svg  # the bound 0.5 at the middle of [3, 103]
    assert 'x1="46.0" y1="7.0" x2="97.0"' in svg and 'cx="78.0"' in svg
    assert "no interval" in str(interval_svg({"value": 0.5, "low": float("nan"), "high": float("nan")}))


@pytest.mark.latex
def test_pdf_board_is_on_page_one_with_short_cells(tmp_path: Path, no_figures: None) -> None:
    """Page 1 of the PDF holds the board; no cell runs over three lines and the caption over four, even for
    the longest question and what-would-decide-it words (the board shortens them; the claims table has them whole).
    The figures are not drawn: they come after page 1 and hold no table cell."""
    import shutil
    import subprocess

    if not (shutil.which("latexmk") and shutil.which("pdflatex") and shutil.which("pdftotext")):
        pytest.skip("latexmk, pdflatex or pdftotext (poppler-utils) not installed")
    fx = write_fixture(tmp_path, terms=(1, 6))
    path = fx["stats_dir"] / "claims.csv"
    claims = pd.read_csv(path)
    long_question = ("most runs beat every member alone on the same episodes and reach 90% of the oracle's return, "
                     "at every picking term from one to fifteen, on the healthy and on the lame ant alike")
    claims.loc[claims["claim_id"] == "C1", "question"] = long_question
    claims.loc[claims["claim_id"] == "C4", "needed"] = (
        "train longer (the curve still rises: k3 +120.5 over the last 20% of training); the seeds so far split")
    claims.to_csv(path, index=False)
    stats = load_stats(fx["stats_dir"])
    pdf = render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=tmp_path), tmp_path / "out",
                 pdf=True)["pdf"]
    page1 = subprocess.run(["pdftotext", "-layout", "-f", "1", "-l", "1", str(pdf), "-"], capture_output=True,
                           text=True, check=True).stdout
    assert "Verdicts at a glance" in page1 and "headline claims decided at this budget" in page1
    lines = page1.splitlines()
    first = next(i for i, line in enumerate(lines) if re.match(r"\s*C1 similar\s", line))
    caption = next(i for i, line in enumerate(lines) if line.startswith("One line per headline claim"))
    starts = [i for i in range(first, caption) if re.match(r"\s*C\d+ \w+\s", lines[i])]
    assert [lines[i].split()[0] for i in starts] == ["C1", "C2", "C3", "C4", "C5"]  # every claim on page 1
    ends = [*starts[1:], caption]
    heights = [len([line for line in lines[a:b] if line.strip()]) for a, b in zip(starts, ends)]
    assert max(heights) <= 3, f"board rows of {heights} lines"
    blank = next(i for i in range(caption, len(lines)) if not lines[i].strip())
    assert blank - caption <= 4, lines[caption:blank]
    # the headline claims table, wherever it falls: no cell over three lines (the long question and the long
    # what-would-decide-it words included: the per-claim section has them whole), its caption at most four
    text = subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True,
                          check=True).stdout.splitlines()
    top = next(i for i, line in enumerate(text) if re.match(r"Table \d+: Claims audit\.", line))
    header = next(i for i in range(top, len(text)) if re.match(r"\s*id\s+scenario\s+question\s", text[i]))
    assert header - top <= 4, text[top:header]
    end = next(i for i in range(header, len(text)) if not text[i].strip())
    starts = [i for i in range(header, end) if re.match(r"\s*C\d+\s+\w+ / ", text[i])]
    assert len(starts) == 5 and starts[0] - header <= 3, text[header:end]  # every row; the header in <= 3 lines
    heights = [b - a for a, b in zip(starts, [*starts[1:], end])]
    assert max(heights) <= 3, f"claims table rows of {heights} lines: {text[header:end]}"
    assert "most runs beat every" in text[starts[0]]  # C1's question: shortened, not gone
    details = " ".join(" ".join(text[end:]).split())
    assert "on the healthy and on the lame ant alike" in details  # the whole question, in the per-claim section


def test_summary_names_a_scenario_that_was_not_built(rendered: dict) -> None:
    # scenario_checks.csv as the stats stage writes it: one scenario built, one not; the summary names the one not
    stats = rendered["stats"]
    assert not any(s.startswith("Not built") for s in board_summary(stats))  # the fixture's table is empty
    reason = "members not different: trpo returns 900.0, 0.10 x |1000.0| from the lead's return (differ needs >= 0.25)"
    stats.tables["scenario_checks"] = pd.DataFrame([
        {"env": "AntBulletEnv-v0", "scenario": "similar", "rule": "similar", "target": 900.0, "built": True,
         "distance": 0.05, "threshold": 0.25, "reason": ""},
        {"env": "AntBulletEnv-v0", "scenario": "differ", "rule": "differ", "target": 1000.0, "built": False,
         "distance": 0.1, "threshold": 0.25, "reason": reason}])
    try:
        summary = board_summary(stats)
        assert summary[-2] == f"Not built, so no claim is decided on it (its runs are shown): differ ({reason})."
        assert len(summary) <= 5
        # and what its checkpoints say would build it, when the stats stage says (scenario_checks.csv's reach)
        reach = "checkpoints at or above the floor 512.0: sac not by its last checkpoint at 8,000 steps (best 355.1 at 8,000)"
        stats.tables["scenario_checks"]["reach"] = ["", reach]
        assert board_summary(stats)[-2].endswith(f"differ ({reason}; {reach}).")
    finally:
        del stats.tables["scenario_checks"]


def test_board_labels_name_tasks_by_short_names() -> None:
    # with several tasks the label carries the task, short enough for the PDF board's first column
    from picker.report.board import claim_label, short_env

    head = pd.DataFrame({"claim_id": ["C1", "C1"], "scenario": ["similar", "similar"], "variant": ["paper", "paper"],
                         "env": ["HopperBulletEnv-v0", "Walker2DBulletEnv-v0"]})
    assert [claim_label(r, head) for _, r in head.iterrows()] == ["C1 similar (Hopper)", "C1 similar (Walker2D)"]
    assert short_env("Pendulum-v1", ["Pendulum-v1", "AntBulletEnv-v0"]) == "Pendulum"
    # two ids with one short name keep their whole ids
    assert short_env("AntBulletEnv-v0", ["AntBulletEnv-v0", "Ant-v4"]) == "AntBulletEnv-v0"
    assert claim_label(head.iloc[0], head.iloc[:1]) == "C1 similar"  # one task: no task in the label
