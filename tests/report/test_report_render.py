"""The report rendered from fixture tables: contents, numbers, LaTeX fragments, bad input, determinism."""

from __future__ import annotations

import math

import base64
import hashlib
import re
import shutil
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest

from picker.report import cli as report_cli
from picker.report.board import decide_text
from picker.report.claim_tables import CLAIMS_QUESTION_CHARS
from picker.report.data import ReportError, load_stats
from picker.report.provenance import collect, git_state, stage_times
from picker.config import Config
from picker.report.latex import latex_escape
from picker.report.render import budget_statement, render
from report_fixtures import write_fixture, write_videos

FIGURES = ["claim_sequence", "fig2_subpolicy_curves", "fig3_picker_curves", "fig4_selection_differ", "fig5_selection_similar",
           "fig6_reward_vs_term", "aggregates", "improvement", "profiles", "efficiency", "selection_time",
           "timeline_similar", "timeline_differ"]
TABLES = ["fig4_selection_differ", "fig5_selection_similar", "fig6_similar", "fig6_sound_similar", "fig6_differ",
          "fig6_sound_differ", "claims", "claims_levels", "aggregates", "improvement", "tests", "subpolicy_runs", "baseline_runs"]


class TableParser(HTMLParser):
    """Collect every <table data-table=...> as rows of (text, attrs) cells, the class of each of its rows, and
    every <img>."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[tuple[str, dict[str, str]]]]] = {}
        self.row_classes: dict[str, list[str]] = {}
        self.images: list[dict[str, str]] = []
        self._table: str | None = None
        self._cell: dict[str, str] | None = None
        self._text = ""

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        if tag == "table":
            self._table = a.get("data-table")
            self.tables[self._table] = []
            self.row_classes[self._table] = []
        elif tag == "tr" and self._table is not None:
            self.tables[self._table].append([])
            self.row_classes[self._table].append(a.get("class", ""))
        elif tag == "td" and self._table is not None:
            self._cell, self._text = a, ""
        elif tag == "img":
            self.images.append(a)

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._cell is not None:
            self.tables[self._table][-1].append((self._text.strip(), self._cell))
            self._cell = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._text += data


@pytest.fixture(scope="module")
def rendered(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("report")
    fx = write_fixture(root, terms=(1, 3, 6), variants=("paper", "smdp"))
    stats = load_stats(fx["stats_dir"])
    prov = collect(fx["config_json"], fx["benchmarks"], stats.files, repo=root, logs=fx["logs"])
    videos = write_videos(root)
    paths = render(stats, prov, root / "out", pdf=False, videos=videos)
    parser = TableParser()
    parser.feed(paths["html"].read_text())
    return {**fx, "paths": paths, "html": paths["html"].read_text(), "parsed": parser, "out": root / "out",
            "videos": videos, "stats": stats, "prov": prov}


def _rows(parsed: TableParser, table: str) -> list[list[tuple[str, dict[str, str]]]]:
    return [r for r in parsed.tables[table] if r]


def _row_classes(parsed: TableParser, table: str) -> list[str]:
    """The class of each body row of ``table``, in the order of :func:`_rows`."""
    return [css for r, css in zip(parsed.tables[table], parsed.row_classes[table]) if r]


def test_every_figure_and_table_present(rendered: dict) -> None:
    parsed = rendered["parsed"]
    shown = {img.get("data-figure") for img in parsed.images}
    assert set(FIGURES) <= shown
    for img in parsed.images:
        assert img["src"].startswith("data:image/png;base64,"), "figures must be embedded (no network)"
        assert base64.b64decode(img["src"].split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(TABLES) <= set(parsed.tables)
    for fid in FIGURES:
        assert (rendered["out"] / "figures" / f"{fid}.pdf").read_bytes()[:5] == b"%PDF-"
    for tid in TABLES:
        assert (rendered["out"] / "tables" / f"{tid}.tex").exists()
    assert "http://" not in rendered["html"].replace("http://www.w3.org", "")  # nothing fetched from a network


def test_provenance_shows_where_the_picker_time_went(rendered: dict) -> None:
    provenance = rendered["html"].split('<section id="provenance">', 1)[1]
    assert 'data-table="picker_cost"' in provenance
    rows = _rows(rendered["parsed"], "picker_cost")
    assert [r[1][0] for r in rows] == ["1", "3", "6"]
    k1 = rows[0]
    assert [k1[3][0], k1[4][0], k1[5][0], k1[6][0]] == ["120", "40", "10", "24%"]  # 40 / (120 + 40 + 10)


def test_beyond_the_paper_shows_whether_picks_follow_the_condition(rendered: dict) -> None:
    extensions = rendered["html"].split('<section id="extensions">', 1)[1].split("</section>", 1)[0]
    assert 'data-table="condition_match"' in extensions
    assert [c[0] for c in _rows(rendered["parsed"], "condition_match")[0]] == ["similar", "similar/oracle",
                                                                               "100.0% [100.0%, 100.0%]", "2"]


def test_figure6_numbers_equal_the_table(rendered: dict) -> None:
    f6 = rendered["tables"]["figure6"]
    rows = [r for r in _rows(rendered["parsed"], "fig6_similar") if r[1][0] != "paper (Fig. 6)"]
    ours = f6[f6["scenario"] == "similar"].sort_values(["term", "variant"])
    assert len(rows) == len(ours)
    for row, (_, expected) in zip(rows, ours.iterrows()):
        assert row[0][0] == str(expected["term"]) and row[1][0] == expected["variant"]
        assert float(row[2][1]["data-value"]) == expected["final_reward"]
        assert row[2][0] == f"{expected['final_reward']:.1f}"
        assert float(row[3][1]["data-value"]) == expected["std"]
        assert row[4][0] == f"{100 * expected['conf_min']:.0f}%"
    sound = _rows(rendered["parsed"], "fig6_sound_similar")
    for row, (_, expected) in zip(sound, ours.iterrows()):
        cell = row[3][1]
        assert (float(cell["data-value"]), float(cell["data-low"]), float(cell["data-high"])) == (
            expected["mean"], expected["seed_boot_low"], expected["seed_boot_high"])


def test_paper_rows_sit_beside_ours(rendered: dict) -> None:
    rows = _rows(rendered["parsed"], "fig6_similar")
    paper_rows = [r for r in rows if r[1][0] == "paper (Fig. 6)"]
    # The fixture's terms 1, 3, 6 are all in the paper's Figure 6: one paper row each, after our rows of that term.
    assert [r[0][0] for r in paper_rows] == ["1", "3", "6"]
    term1 = [r for r in rows if r[0][0] == "1"]
    assert [r[1][0] for r in term1] == ["paper", "smdp", "paper (Fig. 6)"]
    assert term1[-1][2][0] == "962.8" and term1[-1][4][0] == "50%"
    sel = _rows(rendered["parsed"], "fig4_selection_differ")
    paper4 = [r for r in sel if r[1][0] == "paper (Fig. 4)"]
    assert [r[0][0] for r in paper4] == ["1", "6"]
    assert paper4[0][2][0] == "45% · 223,000"


def test_selection_and_claims_numbers(rendered: dict) -> None:
    summary = rendered["tables"]["selection_summary"]
    want = summary[(summary["scenario"] == "differ") & (summary["phase"] == "train") & (summary["term"] == 6)
                   & (summary["variant"] == "paper") & (summary["member"] == "ppo")].iloc[0]
    row = next(r for r in _rows(rendered["parsed"], "fig4_selection_differ") if r[0][0] == "6" and r[1][0] == "paper")
    cell = row[2][1]
    assert float(cell["data-value"]) == want["share_mean"]
    assert float(cell["data-env_steps"]) == want["env_steps_mean"]
    claims = rendered["tables"]["claims"]
    head = claims[claims["headline"].astype(str) == "True"]
    rows = _rows(rendered["parsed"], "claims")  # the headline table: one short row per claim
    assert len(rows) == len(head) < len(claims)
    assert [r[5][0] for r in rows] == list(head["verdict"])
    details = _claim_details(rendered["html"])
    assert len(details) == len(head)
    for row, (_, c), detail in zip(rows, head.iterrows(), details):
        assert float(row[3][1]["data-value"]) == c["measurement"]  # the fraction of runs beyond the bound
        assert float(row[4][1]["data-value"]) == pytest.approx(c["mean"]) or math.isnan(c["mean"])  # the estimate
        assert "verdict" in row[5][1]["class"]
        assert c["question"].startswith(row[2][0].rstrip("…")) and len(row[2][0]) <= CLAIMS_QUESTION_CHARS
        assert row[6][0] == decide_text(pd.Series({**c, "seed_cost_seconds": rendered["tables"]["claim_cost"]
                                                   .set_index("claim_id").loc[c["claim_id"], "seed_cost_seconds"]}))
        # the long words, whole, in the claim's subsection of the per-claim section
        needed = c["needed"] if isinstance(c["needed"], str) and c["needed"] else "–"
        if c["verdict"] == "inconclusive" and c["level"] == "across runs":  # and what one more seed costs
            cost = rendered["tables"]["claim_cost"].set_index("claim_id").loc[c["claim_id"]]
            needed += (f" (one more seed: {cost['seed_cost_seconds'] / 60:.1f} CPU-min over "
                       f"{cost['configurations']} configurations)")
        assert detail["what would decide it"] == needed and detail["question"] == c["question"]
        assert detail["evidence"].startswith(c["level"]) and detail["claim"] == c["claim"]
    levels = _rows(rendered["parsed"], "claims_levels")  # every row, both levels
    assert [(r[0][0], r[2][0], r[3][0]) for r in levels] == list(zip(claims.claim_id, claims.level, claims.quantity))


def _claim_details(html: str) -> list[dict[str, str]]:
    """The per-claim section's subsections in order, each as {label: text} of its fields (HTML unescaped)."""
    import html as html_lib

    section = html.split('<section id="claim_details">', 1)[1].split("</section>", 1)[0]
    out = []
    for article in section.split('<article id="')[1:]:
        fields = re.findall(r"<dt>(.*?)</dt><dd[^>]*>(.*?)</dd>", article, re.S)
        out.append({html_lib.unescape(k): html_lib.unescape(v) for k, v in fields})
    return out


def test_every_headline_claim_shows_its_method_and_what_it_assumes(rendered: dict) -> None:
    """The per-claim section: one subsection per headline claim, with its method, how it was measured and what the
    method assumes (claims.csv's words whole), the evidence naming the part whose interval is shown."""
    claims = rendered["tables"]["claims"]
    head = claims[claims["headline"]]
    details = _claim_details(rendered["html"])
    assert [d["method"] for d in details] == list(head["method"])
    assert all(d["method"] and d["method"] != "–" for d in details)
    assert [d["how it was measured"] for d in details] == list(head["detail"])
    assert [d["what its method assumes"] for d in details] == list(head["assumes"])
    assert details[0]["what its method assumes"].startswith("sign test (exact): independent runs; counts the runs")
    for detail, (_, c) in zip(details, head.iterrows()):  # the evidence names the part whose interval is shown
        assert f"deciding part {c['part']}" in detail["evidence"]
    c1 = next(d for d, (_, c) in zip(details, head.iterrows()) if c["claim_id"] == "C1")
    assert c1["evidence"].endswith("deciding part k6 (of 2 parts)")  # C1 across runs has part rows k1 and k6
    tex = rendered["paths"]["tex"].read_text()
    assert tex.count("\\subsection{") >= len(head) and "\\item[what its method assumes]" in tex
    caption = rendered["html"].split('data-table="claims"', 1)[1].split('<p class="caption">', 1)[1].split("</p>")[0]
    assert "per-claim section" in caption and len(caption) <= 4 * 95
    intro = rendered["html"].split('<section id="claim_details">', 1)[1].split('<p class="intro">', 1)[1].split("</p>")[0]
    assert "valid at every n" in intro and "Waudby-Smith &amp; Ramdas 2024" in intro
    assert "exact sign test" in intro and "covers 0.64 for a promised 0.95" in intro
    claims_section = rendered["html"].split('<section id="claims">', 1)[1].split("</section>", 1)[0]
    assert "t interval over seeds" not in claims_section


def test_claims_levels_lists_parts_and_typical_runs(rendered: dict) -> None:
    claims = rendered["tables"]["claims"]
    rows = _rows(rendered["parsed"], "claims_levels")
    assert [(r[4][0], r[5][0]) for r in rows] == [(role, part or "–") for role, part in zip(claims.role, claims.part)]
    assert {"part", "typical"} <= {r[4][0] for r in rows}
    typical = [r for r in rows if r[4][0] == "typical"]
    assert [(r[0][0], r[2][0], r[8][0]) for r in typical] == [
        ("C1", "across runs", "sign test (exact)"), ("C1", "within run", "sign test (exact)"),
        ("C2", "across runs", "sign test (exact)"), ("C3", "across runs", "sign test (exact)"),
        ("C4", "across runs", "sign test (exact)"), ("C5", "across runs", "sign test (exact)"),
        ("C5", "within run", "sign test (exact)")]
    assert [r[8][0] for r in rows] == [m or "–" for m in claims.method]
    # the headline marking: exactly the headline rows, each a typical-run row (the runs' question), none a part
    marked = [css == "headline" for css in _row_classes(rendered["parsed"], "claims_levels")]
    assert marked == list(claims.headline) and sum(marked) == 5
    assert {r[4][0] for r, m in zip(rows, marked) if m} == {"typical"}


def _figure_in_tex(tex: str, fid: str) -> bool:
    return f"\\includegraphics[width=\\linewidth,height=0.62\\textheight,keepaspectratio]{{figures/{fid}.pdf}}" in tex


def test_claim_sequence_figure_follows_the_claims(rendered: dict) -> None:
    html, tex = rendered["html"], rendered["paths"]["tex"].read_text()
    after_claims = html.split('<section id="claims">', 1)[1].split("</section>", 1)[1]
    reached = after_claims.split('<section id="claims_reached">', 1)
    assert reached[0].strip() == "", "the section right after the claims audit says how each verdict was reached"
    assert 'data-figure="claim_sequence"' in reached[1].split("</section>", 1)[0]
    assert "not a sequential test" in html and "taken in order, never chosen" in html
    assert _figure_in_tex(tex, "claim_sequence") and "\\label{sec:claims_reached}" in tex
    assert tex.index("\\label{sec:claims}") < tex.index("\\label{sec:claims_reached}") < tex.index(
        "figures/claim_sequence.pdf")
    assert (rendered["out"] / "figures" / "claim_sequence.pdf").read_bytes()[:5] == b"%PDF-"


@pytest.mark.slow
def test_no_claim_sequence_no_figure(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    path = fx["stats_dir"] / "claim_sequence.csv"
    pd.read_csv(path).iloc[:0].to_csv(path, index=False)  # a source with one picker seed: header only
    stats = load_stats(fx["stats_dir"])
    assert stats["claim_sequence"].empty
    paths = render(stats, collect(fx["config_json"], fx["benchmarks"], stats.files, repo=tmp_path), tmp_path / "out",
                   pdf=False)
    html, tex = paths["html"].read_text(), paths["tex"].read_text()
    assert 'data-figure="claim_sequence"' not in html and 'id="claims_reached"' not in html
    assert "figures/claim_sequence.pdf" not in tex and "claims_reached" not in tex
    assert not (tmp_path / "out" / "figures" / "claim_sequence.png").exists()
    assert 'data-figure="fig6_reward_vs_term"' in html  # the rest of the report is still drawn


def test_budget_statement_names_the_budget(rendered: dict, tmp_path: Path) -> None:
    assert "Small budget." in rendered["html"] and "“quick” budget" in rendered["html"]
    # the statement quotes the env spec's own budgets (ours, then the paper's)
    from picker.envspec import load_spec

    spec = load_spec(rendered["config"]["envs"][0])
    ppo_quick = spec.budget("quick")["subpolicy"]["ppo"]["timesteps"]
    ppo_paper = spec.budget("paper")["subpolicy"]["ppo"]["timesteps"]
    assert f"{ppo_quick:,}" in rendered["html"] and f"{ppo_paper:,}" in rendered["html"]
    config = dict(rendered["config"], budget="paper")
    resolved = Config.from_dict(config).resolved()
    assert budget_statement(Config.from_dict(config), resolved) is None
    assert "“smoke” budget" in budget_statement(Config.from_dict(dict(config, budget="smoke")), resolved)
    # the step counts are the ones the run recorded (config.json "resolved"), not the specs' at render time
    resolved["budgets"][config["envs"][0]]["picker"]["timesteps"] = 123_456
    assert "pickers for 123,456 steps" in budget_statement(Config.from_dict(dict(config, budget="smoke")), resolved)


def test_latex_tables_parse(rendered: dict) -> None:
    for path in sorted((rendered["out"] / "tables").glob("*.tex")):
        text = path.read_text()
        spec = re.search(r"\\begin\{tabular\}\{(.*)\}\n", text).group(1)
        ncols = len(re.findall(r"[lrc]|p\{[^}]*\}", re.sub(r"p\{[^}]*\}", "p{}", spec)))
        assert r"\toprule" in text and r"\midrule" in text and r"\bottomrule" in text and r"\end{tabular}" in text
        body = text.split(r"\midrule", 1)[1].split(r"\bottomrule", 1)[0]
        for line in filter(None, (x.strip() for x in body.splitlines())):
            assert line.endswith(r"\\"), f"{path.name}: row does not end with \\\\: {line}"
            assert len(re.findall(r"(?<!\\)&", line)) == ncols - 1, f"{path.name}: wrong cell count in {line}"
        unescaped = re.sub(r"\\[{}]", "", text)
        assert unescaped.count("{") == unescaped.count("}"), f"{path.name}: unbalanced braces"
        assert not re.search(r"(?<!\\)[%#_]", text.split("\n", 1)[1]), f"{path.name}: unescaped special character"


def test_latex_escape() -> None:
    assert latex_escape("a_b & 50% #1 {x} ~ ^") == r"a\_b \& 50\% \#1 \{x\} \textasciitilde{} \textasciicircum{}"
    assert latex_escape("k=1 ± 2 – “x”") == r"k=1 $\pm$ 2 -- ``x''"


@pytest.mark.slow
def test_rendering_is_deterministic(rendered: dict) -> None:
    stats = load_stats(rendered["stats_dir"])
    prov = collect(rendered["config_json"], rendered["benchmarks"], stats.files, repo=rendered["root"],
                   logs=rendered["logs"])
    # again, with the figures drawn in two processes (the report rule's threads): the same bytes, figure by figure
    again = render(stats, prov, rendered["root"] / "again", pdf=False, videos=rendered["videos"], jobs=2)
    assert again["html"].read_bytes() == rendered["paths"]["html"].read_bytes()
    assert again["tex"].read_bytes() == rendered["paths"]["tex"].read_bytes()
    first = sorted(p.name for p in rendered["paths"]["figures"].iterdir())
    assert first and first == sorted(p.name for p in again["figures"].iterdir())
    for name in first:
        assert (again["figures"] / name).read_bytes() == (rendered["paths"]["figures"] / name).read_bytes(), name


def test_missing_column_names_file_and_column(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    path = fx["stats_dir"] / "figure6.csv"
    pd.read_csv(path).drop(columns=["conf_avg"]).to_csv(path, index=False)
    with pytest.raises(ReportError, match=r"figure6\.csv: missing columns \['conf_avg'\]"):
        load_stats(fx["stats_dir"])


def test_missing_table_and_bad_verdict(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    claims = fx["stats_dir"] / "claims.csv"
    frame = pd.read_csv(claims)
    frame.loc[0, "verdict"] = "probably"
    frame.to_csv(claims, index=False)
    with pytest.raises(ReportError, match=r"verdict values \['probably'\] unknown; accepted"):
        load_stats(fx["stats_dir"])
    claims.unlink()
    with pytest.raises(ReportError, match=r"claims\.csv is missing"):
        load_stats(fx["stats_dir"])


def test_claim_sequence_with_an_unknown_verdict_is_refused(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    path = fx["stats_dir"] / "claim_sequence.csv"
    frame = pd.read_csv(path)
    frame.loc[2, "verdict"] = "likely"
    frame.to_csv(path, index=False)
    with pytest.raises(ReportError, match=r"claim_sequence\.csv: verdict values \['likely'\] unknown"):
        load_stats(fx["stats_dir"])


def test_cli_reports_bad_input_without_traceback(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    code = report_cli.main(["--stats-dir", str(tmp_path / "nope"), "--config-json", str(tmp_path / "c.json"),
                            "--out-dir", str(tmp_path / "out"), "--benchmarks"])
    assert code == 1
    assert "nope does not exist" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_stage_times_sum_benchmarks(tmp_path: Path) -> None:
    fx = write_fixture(tmp_path)
    times = {s.rule: s for s in stage_times(fx["benchmarks"])}  # no logs: every job's CPU is its benchmark's
    assert times["subpolicies"].jobs == 2
    assert times["subpolicies"].wall_s == pytest.approx(120.5 + 600.0)
    assert times["subpolicies"].bench_cpu_s == pytest.approx(118.0 + 590.0)
    assert times["subpolicies"].cpu_s == pytest.approx(118.0 + 590.0) and times["subpolicies"].from_benchmark == 2
    assert times["subpolicies"].startup_cpu_s is None
    bad = tmp_path / "benchmarks" / "x" / "bad.tsv"
    bad.parent.mkdir(parents=True)
    bad.write_text("seconds\n1\n")
    with pytest.raises(ReportError, match=r"bad\.tsv: benchmark file lacks columns \['s', 'cpu_time'\]"):
        stage_times([bad])


def test_stage_times_take_each_jobs_own_cpu_from_its_log(tmp_path: Path) -> None:
    """The ``picker cpu:`` line a job's log ends with gives its own CPU and start-up; a log without one (an older
    run's) falls back to the benchmark's cpu_time and is counted as such."""
    fx = write_fixture(tmp_path)
    times = {s.rule: s for s in stage_times(fx["benchmarks"], fx["logs"])}
    sub = times["subpolicies"]
    assert (sub.jobs, sub.from_benchmark) == (2, 0)
    assert sub.cpu_s == pytest.approx(119.5 + 640.0) and sub.startup_cpu_s == pytest.approx(2.0 + 2.5)
    assert sub.bench_cpu_s == pytest.approx(118.0 + 590.0)  # Snakemake's sampled figure, kept beside it
    assert sub.cpu_per_wall == pytest.approx((119.5 + 640.0) / (120.5 + 600.0))
    picker = times["pickers"]
    assert (picker.cpu_s, picker.from_benchmark, picker.startup_cpu_s) == (58.5, 1, None)
    assert times["stats"].cpu_s == pytest.approx(9.8) and times["stats"].startup_cpu_s == pytest.approx(1.5)
    stray = tmp_path / "logs" / "nothing" / "else.log"
    stray.parent.mkdir(parents=True)
    stray.write_text("x\n")
    with pytest.raises(ReportError, match=r"else\.log is no benchmarked job's log"):
        stage_times(fx["benchmarks"], [*fx["logs"], stray])


def test_the_time_per_stage_table_shows_own_cpu_beside_the_benchmark(rendered: dict) -> None:
    rows = {r[0][0]: [cell for cell, _ in r] for r in _rows(rendered["parsed"], "stages")}
    # rule, jobs, wall, own CPU, start-up, CPU per wall, benchmark cpu_time, max RSS
    assert rows["subpolicies"] == ["subpolicies", "2", "720.5", "759.5", "4.5", "1.05", "708.0", "100"]
    assert rows["pickers"] == ["pickers", "1", "60.0", "58.5 (1 of 1 from benchmark)", "–", "0.97", "58.5", "100"]
    assert rows["total"] == ["total", "4", "790.5", "827.8 (1 of 4 from benchmark)", "6.0", "1.05", "775.5", ""]
    caption = rendered["html"].split('data-table="stages"', 1)[1].split('<p class="caption">', 1)[1].split("</p>", 1)[0]
    assert "every 0.5 s for its first 15 s and every 30 s after" in caption and "under-reads" in caption
    tex = rendered["paths"]["tex"].read_text().split("Time per stage", 1)[1]
    assert "pickers & 1 & 60.0 & 58.5 (1 of 1 from benchmark) & -- & 0.97 & 58.5 & 100" in tex
    assert "benchmark cpu\\_time (s)" in tex and "every 0.5 s for its first 15 s" in tex


@pytest.mark.slow
def test_cli_reads_the_logs_beside_the_benchmarks(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    fx = write_fixture(tmp_path)
    args = ["--stats-dir", str(fx["stats_dir"]), "--config-json", str(fx["config_json"]), "--out-dir",
            str(tmp_path / "out"), "--no-pdf", "--repo", str(tmp_path), "--benchmarks", *map(str, fx["benchmarks"])]
    assert report_cli.main([*args, "--logs", str(tmp_path / "logs" / "gone.log")]) == 1
    assert "--logs: files not found" in capsys.readouterr().err
    assert report_cli.main([*args, "--jobs", "0"]) == 1  # refused before anything is read or drawn
    assert "--jobs 0: the processes that draw the figures must be 1 or more" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    assert report_cli.main(args) == 0  # without --logs: the log of each benchmark, where there is one
    html = (tmp_path / "out" / "report.html").read_text()
    assert "759.5" in html and "58.5 (1 of 1 from benchmark)" in html


def test_git_state_outside_a_repository(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))
    assert git_state(tmp_path) == ("unknown", None)
    monkeypatch.setenv("PATH", str(tmp_path))  # no git binary at all
    assert git_state(tmp_path) == ("unknown", None)


def test_input_hashes_cover_every_input(rendered: dict) -> None:
    """The report's input table lists every file it read with the sha256 of its bytes, computed here with hashlib."""
    stats_dir = rendered["stats_dir"]
    # every file the fixture wrote but the per-episode tables, which only the stats stage reads
    read = [rendered["config_json"], *sorted(p for p in stats_dir.iterdir()
                                             if p.name not in ("episodes.csv", "evaluations.csv")),
            *rendered["scenario_records"], *rendered["benchmarks"], *rendered["logs"]]
    expected = {str(p): hashlib.sha256(p.read_bytes()).hexdigest() for p in read}
    shown = {path: digest for (path, _), (digest, _) in _rows(rendered["parsed"], "inputs")}
    # config.json, stats.json + 19 tables, the 2 scenario records stats.json lists (Fig. 2's chosen checkpoints),
    # 4 benchmark TSVs, their 4 logs
    assert len(expected) == 1 + 20 + 2 + 4 + 4
    assert shown == expected
    assert f"<dd>{'0' * 64}</dd>" in rendered["html"]  # the config sha256 the fixture's config.json states


def compile_report(tex: Path, pdf: Path) -> int:
    """Compile a rendered report.tex into ``pdf`` (skipping without latexmk/pdflatex); its page count."""
    if shutil.which("latexmk") is None or shutil.which("pdflatex") is None:
        pytest.skip("latexmk/pdflatex not installed (apt-get install texlive-latex-recommended "
                    "texlive-latex-extra latexmk lmodern)")
    from picker.report.latex import compile_pdf

    compile_pdf(tex, pdf)
    data = pdf.read_bytes()
    assert data[:5] == b"%PDF-"
    pages = len(re.findall(rb"/Type\s*/Page(?!s)", data))
    if shutil.which("pdfinfo"):
        import subprocess

        info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True, check=True).stdout
        pages = int(re.search(r"Pages:\s+(\d+)", info).group(1))
    return pages


@pytest.mark.latex
def test_latex_report_compiles(rendered: dict) -> None:
    pages = compile_report(rendered["paths"]["tex"], rendered["out"] / "report.pdf")
    assert 5 <= pages <= 40, f"unexpected page count {pages}"


def test_timeline_figures_in_both_formats_under_beyond_the_paper(rendered: dict) -> None:
    html, tex = rendered["html"], rendered["paths"]["tex"].read_text()
    extensions = html.split('<section id="extensions">', 1)[1].split("</section>", 1)[0]
    for scenario in ("similar", "differ"):
        assert f'data-figure="timeline_{scenario}"' in extensions
        assert _figure_in_tex(tex, f"timeline_{scenario}")
    assert "Who acts when" in html and "Who acts when" in tex
    assert "not a statistic" in html  # one seed, no averaging: the caption says so
    # the switching-like scenario's caption names the condition strips; the other has none
    captions = {s: extensions.split(f'data-figure="timeline_{s}"', 1)[1].split("</figure>", 1)[0] for s in ("similar", "differ")}
    assert "the condition it ran under" in captions["similar"] and "condition" not in captions["differ"]
    assert "the oracle&#39;s strip" in captions["similar"] and "oracle" not in captions["differ"]


def test_videos_play_in_the_html_and_show_their_stills_in_the_latex(rendered: dict) -> None:
    html, tex, out = rendered["html"], rendered["paths"]["tex"].read_text(), rendered["out"]
    section = html.split('<section id="videos">', 1)[1].split("</section>", 1)[0]
    ids = ["video_AntBulletEnv-v0_similar_paper_k1_seed0", "video_AntBulletEnv-v0_similar_oracle_seed0"]
    for vid, source in zip(ids, rendered["videos"]):
        block = section.split(f'<figure id="{vid}">', 1)[1].split("</figure>", 1)[0]
        poster = re.search(r'poster="data:image/png;base64,([^"]+)"', block).group(1)
        assert base64.b64decode(poster) == source.with_suffix(".poster.png").read_bytes()  # embedded, no network
        assert f'<source src="videos/{vid}.mp4" type="video/mp4">' in block
        assert (out / "videos" / f"{vid}.mp4").read_bytes() == source.read_bytes()  # beside report.html
        assert f"\\includegraphics[width=\\linewidth]{{figures/{vid}-stills.png}}" in tex
        assert (out / "figures" / f"{vid}-stills.png").read_bytes() == source.with_suffix(".stills.png").read_bytes()
    assert "Watch: similar / paper / k=1" in section and "Watch: similar / oracle" in section
    assert "\\section{Watch the runs}" in tex


def test_a_video_outside_the_layout_or_without_its_stills_is_refused_naming_it(rendered: dict, tmp_path) -> None:
    stray = tmp_path / "clip.mp4"
    stray.write_bytes(b"")
    with pytest.raises(ReportError, match=r"--videos .*clip.mp4: not a video of the layout; accepted: results/"):
        render(rendered["stats"], rendered["prov"], tmp_path / "out", pdf=False, videos=[stray])
    lacking = write_videos(tmp_path)[0]
    lacking.with_suffix(".stills.png").unlink()
    with pytest.raises(ReportError, match=r"--videos: files not found: .*episode0.stills.png \(run the videos target\)"):
        render(rendered["stats"], rendered["prov"], tmp_path / "out", pdf=False, videos=[lacking])

